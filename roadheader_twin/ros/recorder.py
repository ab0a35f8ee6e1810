"""The recorder node: twin topics from the DDS graph into a rosbag2 MCAP bag (io.bag.writer.BagWriter).

Parameters: out_dir (bag directory to create, required), topics (string array; with regex empty: every
twin topic), regex (optional), split_size_mb (MB = 10^6 bytes, 0 = off), split_duration_s (s of log time,
0 = off), discovery_period_s (graph poll, s), flush_period_s (pending chunk to disk, s), config_file (a
resolved twin config YAML stored as custom_data[roadheader_twin.config]), log_time ("stamp" | "receive"),
drain_timeout_s (s to keep recording after SIGINT while the producers finish, 4).

Namespace. The node runs in topics.NAMESPACE (/roadheader) unless remapped; it records the twin topics of its
own namespace (and /clock) under their canonical names (/roadheader/...), so a bag reads the same whatever
namespace the twin ran in; the namespace is stored as custom_data[roadheader_twin.namespace]. It confirms
each subscription on the handshake topic (ros/handshake.py), so producers started with extra_subscribers 1
wait until it really receives them.

Subscriptions are raw (CDR bytes in, CDR bytes out, no per-type conversion) with KEEP_ALL history.
Known twin topics (io.bag.topics) are subscribed at start with the twin's paced-mode reliability, so the
recorder is ready before any producer exists. Every discovery poll adapts the QoS to the publishers like
rosbag2 (bag_qos.adapted: reliable only if all are): e.g. reliable once `up --mode fast` offers every topic
reliable, best effort when a best-effort publisher appears. A switch keeps the old subscription for
SWITCH_OVERLAP_S. Every topic writes a sample once: the last RECENT_KEYS (publisher gid, sequence number)
pairs of each are kept, because a reliable writer may resend to the new subscription samples that the old
one delivered before the switch (seen in fast mode: 4-20 WrenchStamped twice in a bag). Other topics are
subscribed when discovery finds them. Each topic's offered QoS (every publisher's) is recorded.

Times: log time = the message's sim time, `header.stamp` (or Clock.clock) read from the CDR bytes; types
without a stamp use the node clock (sim time with use_sim_time:=true). log_time:="receive" logs every
message at its wall-clock receive time instead (ros2 bag record's convention). The MCAP publish time is
always the wall-clock receive time (DDS reception timestamp) in ns.

Readiness: the expected topics are TWIN_TOPICS (topics.SPECS) and one Imu per sensor point of the run's
configuration (config_file, else the fp6 condition: `imu_points`), so an added point or the shell's points are
waited for too. Once subscribed to every expected topic, the node writes `<out_dir>/.recorder_ready` (JSON: pid,
topics) and logs "recorder ready: ...". A supervisor starts the producers after that. SIGINT keeps recording
until no publisher is left on the recorded topics (the producers have sent their end-of-run markers and
gone) or drain_timeout_s has passed, then writes what is still queued until DRAIN_QUIET_S pass without a
message (at most BACKLOG_LIMIT_S more); SIGTERM stops at once. Either way the bag is closed (complete: summary,
footer, metadata.yaml), the ready file removed, and the node exits 0.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
import rclpy.logging
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.subscription import MessageInfo, Subscription
from rosbags.interfaces import Qos

from roadheader_twin import topics as twin_topics
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import config_from_file, load_config
from roadheader_twin.errors import BagError
from roadheader_twin.io.bag.metadata import CONFIG_KEY
from roadheader_twin.io.bag.topics import TWIN_TOPICS, twin_topic
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.io.wire.messages import point_axes
from roadheader_twin.ros import bag_qos
from roadheader_twin.ros.entry import StopSignals, guarded, init_ros, stderr_line
from roadheader_twin.ros.handshake import Handshake
from roadheader_twin.ros.params import refuse_undeclared

NODE_NAME = "recorder"
DEFAULT_CONDITION = "fp6"  # the configuration whose sensor points are waited for without a config_file
READY_FILE = ".recorder_ready"
LOG_TIMES = ("stamp", "receive")
TAKE_BATCH = 64  # messages a callback takes at once from its reader (take_queued)
DRAIN_QUIET_S = 0.25  # s without a message after the producers left: the readers' caches are empty
BACKLOG_LIMIT_S = 120.0  # s at most for that backlog (finite: its publishers are gone); ~700 messages/s loaded
SWITCH_OVERLAP_S = 1.0  # s both subscriptions of a QoS switch stay alive (duplicates are dropped)
RECENT_KEYS = 10_000  # per topic: samples remembered to drop one delivered twice (a QoS switch's resends)
NAMESPACE_KEY = "roadheader_twin.namespace"  # custom_data: the namespace the twin was recorded in
HANDSHAKE_PERIOD_S = 0.05  # s between two handshake confirmations checks


def _message_key(info: MessageInfo) -> tuple[bytes, int] | None:
    """(publisher gid, publication sequence number) of a received sample, None if the rmw gives neither."""
    gid, seq = info.get("publisher_gid"), info.get("publication_sequence_number")
    if not gid or seq is None:
        return None
    return bytes(gid.get("data", b"")), int(seq)


class RecentKeys:
    """The last `size` message keys of a topic, in arrival order (bounded memory, O(1) per message)."""

    def __init__(self, size: int) -> None:
        self._order: deque[tuple[bytes, int]] = deque()
        self._keys: set[tuple[bytes, int]] = set()
        self._size = size

    def add(self, key: tuple[bytes, int]) -> bool:
        """Remember `key`; False if it is among the remembered ones already (a duplicate)."""
        if key in self._keys:
            return False
        self._keys.add(key)
        self._order.append(key)
        if len(self._order) > self._size:
            self._keys.discard(self._order.popleft())
        return True


def imu_points(config_file: str = "") -> list[str]:
    """The points with an Imu mirror in the run's configuration (a config.yaml; the fp6 condition without one):
    the virtual accelerometer's channel set, so an added sensor point or the shell is waited for too."""
    config = config_from_file(Path(config_file)) if config_file else load_config(DEFAULT_CONDITION)
    return list(point_axes(sensor_channels(config)))


def default_topics(points: Sequence[str]) -> list[str]:
    """Every topic the twin records by default: TWIN_TOPICS (topics.SPECS) and one Imu per point."""
    return [*TWIN_TOPICS, *(twin_topics.imu_topic(p) for p in points)]


@dataclass(frozen=True)
class RecorderOptions:
    """The recorder's parameters (see the module text); sizes in MB (10^6 bytes), times in s."""

    out_dir: str
    topics: tuple[str, ...] = ()
    regex: str = ""
    split_size_mb: int = 0
    split_duration_s: float = 0.0
    discovery_period_s: float = 0.25
    flush_period_s: float = 1.0
    config_file: str = ""
    log_time: str = "stamp"
    drain_timeout_s: float = 4.0


    def expected(self, points: Sequence[str] = ()) -> list[str]:
        """Topics the recorder waits for before it reports ready (explicit list, or all twin topics with an
        Imu per one of `points`, imu_points())."""
        if self.topics:
            return list(dict.fromkeys(self.topics))
        return [] if self.regex else default_topics(points)

    def wants(self, topic: str, namespace: str = twin_topics.NAMESPACE) -> bool:
        """True if a topic seen on the graph (named in `namespace`) is to be recorded."""
        name = twin_topics.canonical(topic, namespace)
        if topic in self.topics or name in self.topics or (self.regex and re.search(self.regex, name)):
            return True
        own = twin_topics.in_namespace(name, namespace) == topic  # not another twin's /roadheader/...
        return not self.topics and not self.regex and own and twin_topic(name) is not None

    def parameters(self) -> list[Parameter[Any]]:
        """These options as node parameter overrides (for running the node in-process)."""
        values: dict[str, Any] = {k: getattr(self, k) for k in self.__dataclass_fields__}
        values["topics"] = list(self.topics)
        return [Parameter(k, value=v) for k, v in values.items() if k != "topics" or v]


class TopicLog:
    """Turns received CDR bytes into bag messages: log time by policy, first-message topic registration.

    Pure Python on top of BagWriter, so a test can drive it without DDS."""

    def __init__(self, writer: BagWriter, log_time: str, now_ns: Callable[[], int]) -> None:
        if log_time not in LOG_TIMES:
            raise BagError(writer.path, f"log_time {log_time!r} is not one of {', '.join(LOG_TIMES)}")
        self.writer = writer
        self.by_stamp = log_time == "stamp"
        self.now_ns = now_ns
        self._stamped: dict[str, bool] = {}

    def declare(self, topic: str, msgtype: str, offered: Sequence[Qos]) -> None:
        """Add the topic to the bag with the QoS its publishers offer (the twin's table if none known)."""
        known = twin_topic(topic)
        qos = list(offered) or ([known[1]] if known else [])
        self.writer.add_topic(topic, msgtype, qos)
        self._stamped[topic] = bag_qos.stamped_type(self.writer.store, msgtype)

    def write(self, topic: str, data: bytes, receive_ns: int) -> None:
        """Write one received message (`declare` first)."""
        if not self.by_stamp:
            t_ns = receive_ns
        elif self._stamped[topic]:
            t_ns = bag_qos.cdr_stamp_ns(data)
        else:
            t_ns = self.now_ns()
        self.writer.write_raw(topic, t_ns, data, publish_ns=receive_ns)

    def declared(self, topic: str) -> bool:
        """True once `declare` was called for `topic`."""
        return topic in self._stamped


def _options_from_parameters(node: Node) -> RecorderOptions:
    """Declare the node's parameters and read them into RecorderOptions (checked before any file exists)."""
    declared = bag_qos.declare_options(node, RecorderOptions(out_dir=""))
    if not declared["out_dir"]:
        raise BagError("recorder", "parameter out_dir (the bag directory to create) is required")
    if declared["log_time"] not in LOG_TIMES:
        raise BagError("recorder", f"parameter log_time = {declared['log_time']!r}: expected {' or '.join(LOG_TIMES)}")
    for name in ("discovery_period_s", "flush_period_s"):
        if not (math.isfinite(declared[name]) and declared[name] > 0):
            raise BagError("recorder", f"parameter {name} = {declared[name]}: expected a number > 0")
    if not (math.isfinite(declared["drain_timeout_s"]) and declared["drain_timeout_s"] >= 0):
        raise BagError("recorder", f"parameter drain_timeout_s = {declared['drain_timeout_s']}: expected >= 0")
    for name in ("split_size_mb", "split_duration_s"):
        if not declared[name] >= 0:  # NaN included
            raise BagError("recorder", f"parameter {name} = {declared[name]}: expected >= 0 (0 = no split)")
    refuse_undeclared(node)
    return RecorderOptions(**declared)


class Recorder(Node):
    """Thin node: parameters -> RecorderOptions, discovery timer, raw subscriptions -> TopicLog."""

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("namespace", twin_topics.NAMESPACE)
        super().__init__(NODE_NAME, **kwargs)
        self.options = _options_from_parameters(self)
        self.out_dir = Path(self.options.out_dir)
        self.namespace = self.get_namespace()
        custom = {NAMESPACE_KEY: self.namespace}
        if self.options.config_file:
            try:
                custom[CONFIG_KEY] = Path(self.options.config_file).read_text(encoding="utf-8")
            except OSError as err:
                raise BagError(self.options.config_file, f"cannot read config_file ({err.strerror})") from None
        self.writer = BagWriter(
            self.out_dir,
            split_size=self.options.split_size_mb * 1_000_000 or None,
            split_duration_s=self.options.split_duration_s or None,
            custom_data=custom,
            on_flush=self._flushed,
        ).open()
        self.log = TopicLog(self.writer, self.options.log_time, lambda: self.get_clock().now().nanoseconds)
        self.subscriptions_by_topic: dict[str, tuple[Subscription[Any], QoSProfile]] = {}
        self._types: dict[str, str] = {}
        self._skipped: set[str] = set()
        self._recent: dict[str, RecentKeys] = {}
        self.duplicates = 0  # samples delivered twice (a QoS switch) and written once
        self._retiring: list[tuple[Subscription[Any], str, float]] = []
        self.ready = False
        self.handshake = Handshake(self)
        points = imu_points(self.options.config_file) if not (self.options.topics or self.options.regex) else []
        self.expected = self.options.expected(points)
        for name in self.expected:
            known = twin_topic(name)
            if known is not None:
                self._subscribe(self.actual(name), known[0], bag_qos.adapted([known[1]], keep_all=True))
        self.discover()
        self.create_timer(self.options.discovery_period_s, self.discover)
        self.create_timer(HANDSHAKE_PERIOD_S, self.handshake.poll)
        self.create_timer(self.options.flush_period_s, self.writer.flush)

    def actual(self, name: str) -> str:
        """The graph name of a canonical twin topic in this node's namespace."""
        return twin_topics.in_namespace(name, self.namespace)

    def bag_name(self, topic: str) -> str:
        """The name a graph topic of this namespace gets in the bag (canonical for the twin's topics)."""
        return twin_topics.canonical(topic, self.namespace)

    def _flushed(self, count: int) -> None:
        self.get_logger().debug(f"flushed {count} messages")

    # ------------------------------------------------------------------------------------- subscriptions

    def _offered(self, topic: str) -> list[Qos]:
        return [bag_qos.from_rclpy(info.qos_profile) for info in self.get_publishers_info_by_topic(topic)]

    def _subscribe(self, topic: str, msgtype: str, qos: QoSProfile) -> None:
        if msgtype not in self.writer.store.types:
            if topic not in self._skipped:
                self._skipped.add(topic)
                self.get_logger().warning(f"not recording {topic}: type {msgtype} unknown to the twin's typestore")
            return
        msg_class = bag_qos.message_class(msgtype)
        own: list[Subscription[Any]] = []  # the callback's own subscription, set below

        def callback(data: bytes, info: MessageInfo) -> None:
            self.on_message(topic, data, info)
            if own:
                self.take_queued(topic, own[0])

        sub = self.create_subscription(msg_class, topic, callback, qos, raw=True)
        own.append(sub)
        self.subscriptions_by_topic[topic] = (sub, qos)
        self.handshake.watch(sub)
        self._types[topic] = msgtype
        reliability = "reliable" if qos.reliability == ReliabilityPolicy.RELIABLE else "best effort"
        self.get_logger().info(f"subscribed to {topic} [{msgtype}] ({reliability})")

    def _resubscribe(self, topic: str, qos: QoSProfile) -> None:
        """Switch a topic's subscription to `qos` without a gap: the old one stays for SWITCH_OVERLAP_S while
        messages seen on both (same publisher gid and sequence number) are written once."""
        old, _ = self.subscriptions_by_topic[topic]
        self._subscribe(topic, self._types[topic], qos)
        self._retiring.append((old, topic, time.monotonic() + SWITCH_OVERLAP_S))

    def _retire(self) -> None:
        now = time.monotonic()
        for entry in [e for e in self._retiring if e[2] <= now]:
            self._retiring.remove(entry)
            self.destroy_subscription(entry[0])

    def discover(self) -> None:
        """One graph poll: subscribe to new matching topics, adapt QoS to the publishers, report readiness.

        A twin topic subscribed best effort at start is upgraded to reliable once every publisher on it
        is reliable (the fast mode of `up`); a reliable one is downgraded when a best-effort publisher
        appears (it could not match)."""
        self._retire()
        for topic, types in self.get_topic_names_and_types():
            if not self.options.wants(topic, self.namespace) or not types:
                continue
            offered = self._offered(topic)
            if not offered:  # a topic known only through its subscribers has nobody to record yet
                continue
            current = self.subscriptions_by_topic.get(topic)
            wanted = bag_qos.adapted(offered, keep_all=True)
            if current is None:
                self._subscribe(topic, types[0], wanted)
            elif current[1].reliability != wanted.reliability or bag_qos.incompatible(current[1], offered):
                self._resubscribe(topic, wanted)
        if not self.ready and all(self.actual(t) in self.subscriptions_by_topic for t in self.expected):
            self._signal_ready()

    def _signal_ready(self) -> None:
        self.ready = True
        topics = sorted(self.bag_name(t) for t in self.subscriptions_by_topic)
        tmp = self.out_dir / f"{READY_FILE}.tmp"
        tmp.write_text(json.dumps({"pid": os.getpid(), "topics": topics}) + "\n", encoding="utf-8")
        tmp.replace(self.out_dir / READY_FILE)
        self.get_logger().info(f"recorder ready: {len(topics)} topics into {self.out_dir}")

    # ------------------------------------------------------------------------------------------ messages

    def on_message(self, topic: str, data: bytes, info: MessageInfo) -> None:
        """A raw message arrived: declare its topic on first use (offered QoS from the graph), write it."""
        if not self.writer.is_open:
            return
        key = _message_key(info)
        if key is not None and not self._recent.setdefault(topic, RecentKeys(RECENT_KEYS)).add(key):
            self.duplicates += 1  # the same sample through the old and the new subscription of a QoS switch
            return
        name = self.bag_name(topic)
        if not self.log.declared(name):
            self.log.declare(name, self._types[topic], self._offered(topic))
        self.log.write(name, data, info.get("received_timestamp") or time.time_ns())

    def take_queued(self, topic: str, sub: Subscription[Any]) -> None:
        """Write up to TAKE_BATCH more messages already in `sub`'s reader cache. Through the executor each
        message costs a wait of its own, in which rclpy rebuilds and scans its wait set of every subscription,
        timer and event handler: ~5x the take and the write, most of the recorder's CPU in a fast run (which
        it shares with the stages on the machine's cores)."""
        for _ in range(TAKE_BATCH):
            try:
                with sub.handle:
                    taken: tuple[Any, MessageInfo] | None = sub.handle.take_message(sub.msg_type, sub.raw)
            except InvalidHandle:  # retired meanwhile
                return
            if taken is None:
                return
            self.on_message(topic, taken[0], taken[1])

    def producers_left(self) -> bool:
        """True once no publisher is left on the recorded topics but /clock (global: another twin's player may
        publish it), i.e. the producers have sent their end-of-run markers and gone."""
        return all(
            self.count_publishers(topic) == 0 for topic in self.subscriptions_by_topic if topic != twin_topics.CLOCK
        )

    def close(self) -> None:
        """Finalise the bag (summary, footer, metadata.yaml) and withdraw the ready file. Idempotent."""
        was_open = self.writer.is_open
        self.writer.close()
        (self.out_dir / READY_FILE).unlink(missing_ok=True)
        if was_open:  # the context is still valid: rclpy's signal handlers are not installed (ros/entry.py)
            twice = f", {self.duplicates} delivered twice written once" if self.duplicates else ""
            self.get_logger().info(f"bag closed: {self.writer.message_count} messages in {self.out_dir}{twice}")


def drain_backlog(executor: SingleThreadedExecutor, node: Recorder, signals: StopSignals, limit_s: float) -> None:
    """Write what is still in the readers' caches once the producers have gone: spin until no message arrived
    for DRAIN_QUIET_S (at most `limit_s` more, SIGTERM stops at once). On a busy machine the recorder lags
    seconds behind a fast run (every sample acknowledged, so the producers have exited): five spins here lost
    the last 13 s of /clock and the Imu topics of a 20 s run, and a 4 s bound still lost most of them."""
    deadline = time.monotonic() + limit_s
    quiet_until = time.monotonic() + DRAIN_QUIET_S
    while not signals.terminated and time.monotonic() < deadline:
        before = node.writer.message_count
        executor.spin_once(timeout_sec=0.01)
        if node.writer.message_count != before:
            quiet_until = time.monotonic() + DRAIN_QUIET_S
        elif time.monotonic() > quiet_until:
            return


def spin_recorder(
    parameters: Sequence[Parameter[Any]] = (), duration_s: float | None = None, args: Sequence[str] | None = None
) -> int:
    """Init rclpy, run a Recorder (until SIGINT / SIGTERM, or `duration_s` of wall time), close the bag.

    Returns the number of messages recorded. BagError (bad out_dir, ...) and RosArgumentError propagate
    after shutdown."""
    signals = StopSignals().install()
    node: Recorder | None = None
    try:
        init_ros(args)
        node = Recorder(parameter_overrides=list(parameters))
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + duration_s if duration_s is not None else math.inf
        while not signals.requested and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        if signals.interrupts and not signals.terminated:  # let the producers' last blocks and markers in
            drain_until = time.monotonic() + node.options.drain_timeout_s
            while not signals.terminated and time.monotonic() < drain_until and not node.producers_left():
                executor.spin_once(timeout_sec=0.05)
            # the backlog of producers that are gone is finite; live ones (`record` of a running system) would
            # keep the drain going, so then only what is already queued, as before
            drain_backlog(executor, node, signals, BACKLOG_LIMIT_S if node.producers_left() else DRAIN_QUIET_S)
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
        signals.restore()
    return node.writer.message_count if node is not None else 0


def main(args: Sequence[str] | None = None) -> int:
    """Console script `recorder` / `ros2 run roadheader_twin recorder --ros-args -p out_dir:=DIR`."""

    def body() -> int:
        spin_recorder(args=args if args is not None else sys.argv)
        return 0

    return guarded(NODE_NAME, body, stderr_line(NODE_NAME))


if __name__ == "__main__":
    sys.exit(main())
