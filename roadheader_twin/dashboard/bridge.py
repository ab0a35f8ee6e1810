"""The dashboard process: twin topics from DDS to a Foxglove WebSocket server (foxglove-sdk), CDR as is.

Every topic of the twin found on the graph (its namespace, /roadheader by default, and /diagnostics; RotorState
only when asked: ~280 kB per message) whose type the twin's typestore knows becomes a channel with encoding
`cdr` and its `ros2msg` schema; messages are forwarded byte for byte (raw subscriptions, no decode), logged at
their sim-time stamp. /clock becomes the server time (`broadcast_time`). The monitor node's parameters are
Foxglove parameters (`/roadheader/monitor.alert_mm_s`, ...; a set is forwarded atomically to the node) and
its `~/reset_alarms` a Foxglove service. A JSON channel `<ns>/dashboard/status` reports once a second: sim
time, real-time factor, samples lost before the dashboard, clients and their overflows.

Never stalls the twin: every subscription is best effort (a reliable publisher is not held back by it), and
the SDK queues at most `backlog` messages per client, dropping the oldest for a client that does not keep up
(counted per client from the SDK's "outbox full" reports; the page counts its own lost samples exactly).
"""

from __future__ import annotations

import logging
import math
import re
import threading
import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import foxglove
from foxglove import Channel, Schema
from foxglove.websocket import (
    Capability,
    ChannelView,
    Client,
    MessageSchema,
    Parameter,
    ParameterType,
    ServerListener,
    Service,
    ServiceSchema,
)
from rcl_interfaces.msg import ParameterEvent  # type: ignore[import-untyped]
from rclpy.node import Node
from rclpy.parameter import Parameter as RosParameter
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from std_srvs.srv import Trigger

from roadheader_twin import topics
from roadheader_twin.dashboard.schemas import known_type, ros2msg_schema
from roadheader_twin.io.wire.typestore import twin_typestore
from roadheader_twin.ros.bag_qos import cdr_stamp_ns, message_class
from roadheader_twin.ros.monitor import MONITOR_PARAMS

CLOCK = topics.CLOCK
STATUS = "dashboard/status"
OVERFLOW_LOGGER = "foxglove.websocket.connected_client.send_lossy"
_OUTBOX_FULL = re.compile(r"outbox for client (\S+) full")
TRIGGER_RESPONSE = "bool success\nstring message\n"


@dataclass(frozen=True)
class DashboardOptions:
    """What `roadheader-twin dashboard` serves. Ports: 0 picks a free one (tests)."""

    namespace: str = "/roadheader"
    host: str = "127.0.0.1"
    port: int = 8765
    http_port: int = 8080
    topics: tuple[str, ...] = ()  # explicit topics (relative names resolve in the namespace); () = all twin topics
    rotor_state: bool = False
    machine_namespace: str = "/machine"  # the machine's topics (telemetry, accelerations, its monitor), side by side
    backlog: int = 1024
    discovery_period_s: float = 0.5

    def resolve(self, name: str) -> str:
        """A topic name as given on the command line -> its full name."""
        return name if name.startswith("/") else f"{self.namespace.rstrip('/')}/{name}"

    def wants(self, topic: str) -> bool:
        """True for a topic to forward (besides /clock, which is the server time)."""
        if self.topics:
            return topic in {self.resolve(t) for t in self.topics}
        rotor_state = topics.ROTOR_STATE.rsplit("/", 1)[1]
        machine = self.machine_namespace.rstrip("/") + "/"
        if topic in (self.resolve(rotor_state), machine + rotor_state):
            return self.rotor_state
        return (topic.startswith(self.namespace.rstrip("/") + "/") or topic == topics.DIAGNOSTICS
                or (bool(self.machine_namespace) and topic.startswith(machine)))


def best_effort(depth: int = 10) -> QoSProfile:
    """Best effort, keep last `depth`, volatile: matches every publisher and never back-pressures one."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.VOLATILE,
    )


class OverflowCounter(logging.Handler):
    """Counts the SDK's 'outbox for client ADDR full' reports per client address."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.by_client: dict[str, int] = defaultdict(int)

    def emit(self, record: logging.LogRecord) -> None:
        match = _OUTBOX_FULL.search(record.getMessage())
        if match:
            self.by_client[match.group(1)] += 1


class DashboardNode(Node):
    """The ROS side: discovery, raw subscriptions, parameter and service bridges (see the module text)."""

    def __init__(self, options: DashboardOptions) -> None:
        super().__init__("dashboard", namespace=options.namespace)
        self.options = options
        self.server: Any = None
        self.channels: dict[str, Channel] = {}
        self.forwarded: dict[str, int] = defaultdict(int)
        self.lost_samples = 0
        self.ws_clients: dict[int, set[str]] = defaultdict(set)
        self.overflows = OverflowCounter()
        logger = logging.getLogger(OVERFLOW_LOGGER)
        logger.setLevel(logging.INFO)
        logger.addHandler(self.overflows)
        self._next_index: int | None = None
        self._acceleration = options.resolve("acceleration")
        self._sim_ns: int | None = None
        self._rtf_ref: tuple[float, int] | None = None
        self.real_time_factor = math.nan
        self._lock = threading.Lock()
        self.monitor_name = f"{options.namespace.rstrip('/')}/monitor"
        self.params: dict[str, Any] = {}
        self.param_client = AsyncParameterClient(self, self.monitor_name)
        self.reset_client: Any = self.create_client(Trigger, f"{self.monitor_name}/reset_alarms")
        self.create_subscription(ParameterEvent, "/parameter_events", self._on_parameter_event, 10)
        self.status_channel = Channel(
            options.resolve(STATUS),
            schema={"type": "object", "title": "roadheader_twin dashboard status"},
            message_encoding="json",
        )
        self.create_subscription(message_class(topics.CLOCK_TYPE), CLOCK, self._on_clock, best_effort(1), raw=True)
        self.create_timer(options.discovery_period_s, self.discover)
        self.create_timer(1.0, self._publish_status)

    # -------------------------------------------------------------------------------------------- topics

    def discover(self) -> None:
        """Advertise and subscribe every wanted topic the graph shows with a publisher (once per topic; a topic
        only subscribed to, such as the monitor's operating_point/applied without a twin that announces it,
        would be a channel that never carries data)."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.channels or topic == CLOCK or not self.options.wants(topic) or not types:
                continue
            if self.count_publishers(topic) == 0:
                continue
            msgtype = types[0]
            if not known_type(msgtype) or topic.endswith("/" + STATUS):
                continue
            schema = Schema(name=msgtype, encoding="ros2msg", data=ros2msg_schema(msgtype).encode())
            self.channels[topic] = Channel(topic, message_encoding="cdr", schema=schema)
            stamped = msgtype != "diagnostic_msgs/msg/KeyValue"

            def forward(data: bytes, topic: str = topic, stamped: bool = stamped) -> None:
                self._forward(topic, data, stamped)

            self.create_subscription(message_class(msgtype), topic, forward, best_effort(10), raw=True)
            self.get_logger().info(f"forwarding {topic} ({msgtype})")
        if not self.params and self.count_publishers("/parameter_events") and self.param_client.services_are_ready():
            self._fetch_params()

    def _forward(self, topic: str, data: bytes, stamped: bool) -> None:
        stamp = cdr_stamp_ns(data) if stamped else None
        self.channels[topic].log(data, log_time=stamp if stamp is not None else time.time_ns())
        self.forwarded[topic] += 1
        if topic == self._acceleration:
            self._check_continuity(data)

    def _check_continuity(self, data: bytes) -> None:
        msg: Any = twin_typestore().deserialize_cdr(data, topics.ACCELERATION_TYPE)
        first, n = int(msg.first_sample_index), int(msg.samples_per_channel)
        if self._next_index is not None and first > self._next_index:
            self.lost_samples += first - self._next_index
        self._next_index = first + n if n else None  # an empty block ends a run: the next one starts afresh

    def _on_clock(self, data: bytes) -> None:
        ns = cdr_stamp_ns(data)
        if ns is None or self.server is None:
            return
        self.server.broadcast_time(ns)
        now = time.monotonic()
        if self._rtf_ref is None or ns < self._rtf_ref[1]:
            self._rtf_ref = (now, ns)
        elif now - self._rtf_ref[0] >= 2.0:
            self.real_time_factor = (ns - self._rtf_ref[1]) * 1e-9 / (now - self._rtf_ref[0])
            self._rtf_ref = (now, ns)
        self._sim_ns = ns

    def _publish_status(self) -> None:
        with self._lock:
            clients = {str(cid): sorted(chs) for cid, chs in self.ws_clients.items()}
        self.status_channel.log(
            {
                "sim_time_s": None if self._sim_ns is None else self._sim_ns * 1e-9,
                "real_time_factor": None if math.isnan(self.real_time_factor) else self.real_time_factor,
                "lost_samples": self.lost_samples,
                "forwarded": dict(self.forwarded),
                "clients": clients,
                "client_overflows": dict(self.overflows.by_client),
            }
        )

    # -------------------------------------------------------------------------------------------- params

    def _fetch_params(self) -> None:
        future = self.param_client.get_parameters(list(MONITOR_PARAMS))

        def done(f: Any) -> None:
            result = f.result()
            if result is not None:
                for name, value in zip(MONITOR_PARAMS, result.values, strict=False):
                    self.params[name] = parameter_value_to_python(value)
                self._push_params()

        future.add_done_callback(done)

    def _on_parameter_event(self, event: ParameterEvent) -> None:
        if event.node != self.monitor_name:
            return
        for param in [*event.new_parameters, *event.changed_parameters]:
            if param.name in MONITOR_PARAMS:
                self.params[param.name] = parameter_value_to_python(param.value)
        self._push_params()

    def foxglove_params(self, names: Sequence[str] = ()) -> list[Parameter]:
        """The monitor's parameters as Foxglove parameters (all, or those named)."""
        out = []
        for name, value in self.params.items():
            full = f"{self.monitor_name}.{name}"
            if names and full not in names:
                continue
            if isinstance(value, list):
                out.append(Parameter(full, value=[float(v) for v in value], type=ParameterType.Float64Array))
            else:
                out.append(Parameter(full, value=value))
        return out

    def _push_params(self) -> None:
        if self.server is not None and self.params:
            self.server.publish_parameter_values(self.foxglove_params())

    def set_params(self, params: Sequence[Parameter], timeout: float = 3.0) -> str | None:
        """Forward a Foxglove set to the monitor, atomically; None on success, else the node's reason."""
        ros_params = []
        for param in params:
            name = param.name.removeprefix(f"{self.monitor_name}.")
            if name not in MONITOR_PARAMS:
                return f"{param.name}: not a monitor parameter"
            value: Any = param.get_value() if hasattr(param, "get_value") else param.value
            if isinstance(MONITOR_PARAMS[name][0], float) and isinstance(value, int) and not isinstance(value, bool):
                value = float(value)
            ros_params.append(RosParameter(name, value=value))
        done = threading.Event()
        future = self.param_client.set_parameters_atomically(ros_params, lambda _f: done.set())
        if not done.wait(timeout):
            return "the monitor node did not answer"
        result: Any = future.result()
        return None if result is not None and result.result.successful else getattr(result.result, "reason", "?")

    def reset_alarms(self, timeout: float = 3.0) -> bytes:
        """Call the monitor's ~/reset_alarms; the CDR of its Trigger response."""
        response = Trigger.Response(success=False, message="the monitor node did not answer")
        if self.reset_client.service_is_ready():
            done = threading.Event()
            future = self.reset_client.call_async(Trigger.Request())
            future.add_done_callback(lambda _f: done.set())
            if done.wait(timeout) and future.result() is not None:
                response = future.result()
        return bytes(serialize_message(response))


class Listener(ServerListener):
    """foxglove ServerListener: subscriptions per client, parameter get/set bridged to the monitor."""

    def __init__(self, node: DashboardNode) -> None:
        self.node = node

    def on_subscribe(self, client: Client, channel: ChannelView) -> None:
        with self.node._lock:
            self.node.ws_clients[client.id].add(channel.topic)

    def on_unsubscribe(self, client: Client, channel: ChannelView) -> None:
        with self.node._lock:
            self.node.ws_clients[client.id].discard(channel.topic)
            if not self.node.ws_clients[client.id]:
                del self.node.ws_clients[client.id]

    def on_get_parameters(self, client: Client, param_names: list[str], request_id: str | None = None) -> list[Any]:
        return self.node.foxglove_params(param_names)

    def on_set_parameters(self, client: Client, parameters: list[Any], request_id: str | None = None) -> list[Any]:
        problem = self.node.set_params(parameters)
        if problem is not None:
            self.node.get_logger().warning(f"parameter set refused: {problem}")
        time.sleep(0.1)  # the node's parameter event updates the cache
        return self.node.foxglove_params()

    def on_parameters_subscribe(self, param_names: list[str]) -> None:
        return None

    def on_parameters_unsubscribe(self, param_names: list[str]) -> None:
        return None


def start_server(node: DashboardNode) -> Any:
    """The foxglove-sdk WebSocket server (foxglove.sdk.v1) for `node`; raises on a port in use."""
    options = node.options
    reset = Service(
        f"{node.monitor_name}/reset_alarms",
        schema=ServiceSchema(
            name="std_srvs/srv/Trigger",
            request=MessageSchema(encoding="cdr", schema=Schema(name="std_srvs/srv/Trigger_Request",
                                                                encoding="ros2msg", data=b"")),
            response=MessageSchema(encoding="cdr", schema=Schema(name="std_srvs/srv/Trigger_Response",
                                                                 encoding="ros2msg", data=TRIGGER_RESPONSE.encode())),
        ),
        handler=lambda _request: node.reset_alarms(),
    )
    server = foxglove.start_server(
        name="roadheader_twin",
        host=options.host,
        port=options.port,
        capabilities=[Capability.Time, Capability.Parameters, Capability.Services],
        server_listener=Listener(node),
        supported_encodings=["cdr", "json"],
        services=[reset],
        message_backlog_size=options.backlog,
    )
    node.server = server
    return server


