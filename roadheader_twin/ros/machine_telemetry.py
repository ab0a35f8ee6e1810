"""machine_telemetry node: the machine's state onto /machine/state (+ the boom angles on /machine/joint_states).

Sources (docs/sync.md "Telemetry sources"): a PLC log export (`source` csv / parquet: `file`, `map`,
`time_column`, `time_unit`, `delimiter`, `decimal`), replayed at its timestamps x 1 / `rate` (0: as fast as
possible), each MachineState stamped with the row's own time; or the OPC UA bridge (`source` opcua:
`endpoint`, `nodes` FIELD=NODEID items, `publishing_interval_ms`), one MachineState per data-change
notification, and a DiagnosticStatus "machine_telemetry: opcua" on /diagnostics every second (OK while
connected, STALE while it reconnects). A bag of the machine's topics needs no node of its own: `roadheader-twin
play BAG --as machine`. `roadheader-twin telemetry csv|parquet|opcua` runs this node in-process.

QoS: reliable, keep last 10, volatile (a follower must not lose a sample it could have had). The node runs in
the `machine` namespace (topics.MACHINE_NAMESPACE) with relative names, so `-r __ns:=/machine2` moves it.
Bad parameters, a bad file or map, an endpoint down or a missing node id: one line, exit 2.
SIGINT / SIGTERM end the replay or the bridge between two samples, exit 0 (the CLI: 130).
"""

from __future__ import annotations

import asyncio
import logging
import math
import sys
import time
from collections.abc import Callable, Sequence
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from roadheader_twin_msgs.msg import MachineState
from sensor_msgs.msg import JointState

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import header_fields
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.entry import StopSignals, guarded, init_ros, stderr_line
from roadheader_twin.ros.params import ParameterError, declare_value, refuse_undeclared
from roadheader_twin.ros.player import Pacer
from roadheader_twin.telemetry.sample import MachineSample, joint_state_fields, machine_state_fields

NAME = "machine_telemetry"
SOURCES = ("csv", "parquet", "opcua")
STATUS_PERIOD_S = 1.0
PARAMS: dict[str, tuple[Any, str]] = {
    "source": ("csv", "csv, parquet or opcua"),
    "file": ("", "csv / parquet: the PLC log export"),
    "map": ([], "csv / parquet: FIELD=COLUMN[:UNIT][*FACTOR] items (docs/sync.md)"),
    "time_column": ("time", "csv / parquet: the column of the timestamps"),
    "time_unit": ("s", "csv / parquet: unit of a numeric time column (s, ms, us, ns, min)"),
    "delimiter": ("", "csv: field delimiter ('' = sniffed)"),
    "decimal": (".", "csv: decimal mark"),
    "rate": (1.0, "csv / parquet: replay speed factor (0 = as fast as possible)"),
    "wait_for_subscribers_s": (0.0, "s to wait for a subscriber on /machine/state before the replay starts"),
    "endpoint": ("", "opcua: opc.tcp://HOST:PORT of the controller"),
    "nodes": ([], "opcua: FIELD=NODEID[:UNIT][*FACTOR] items, e.g. head_speed_rpm=ns=2;s=Machine.HeadSpeed"),
    "publishing_interval_ms": (20.0, "opcua: publishing interval of the subscription"),
    "republish_s": (0.1, "opcua: s after which an unchanged state is published again (0: changes only)"),
}


@dataclass
class TelemetryCounts:
    """What the node published."""

    samples: int = 0
    joint_states: int = 0
    first_t_s: float = math.nan
    last_t_s: float = math.nan


class MachineTelemetryNode(Node):
    """Thin node: MachineSample -> MachineState (+ JointState); connection status -> /diagnostics."""

    def __init__(self, stop: StopSignals | None = None, **kwargs: Any) -> None:
        kwargs.setdefault("namespace", topics.MACHINE_NAMESPACE)
        super().__init__(NAME, **kwargs)
        self.stop = stop if stop is not None else StopSignals()
        self.values = {name: declare_value(self, name, default, text) for name, (default, text) in PARAMS.items()}
        refuse_undeclared(self)
        if self.values["source"] not in SOURCES:
            raise ParameterError(f"parameter source = {self.values['source']!r}: expected one of {', '.join(SOURCES)}")
        profile = qos.profile("block", False)
        state, joints = (topics.relative_in(t, topics.MACHINE_NAMESPACE)
                         for t in (topics.MACHINE_STATE, topics.MACHINE_JOINT_STATES))
        self.pub_state = self.create_publisher(MachineState, state, profile)
        self.pub_joints = self.create_publisher(JointState, joints, profile)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, profile)
        self.counts = TelemetryCounts()

    def running(self) -> bool:
        """False once SIGINT / SIGTERM arrived or rclpy shut down."""
        return not self.stop.requested and bool(rclpy.ok(context=self.context))

    def emit(self, sample: MachineSample) -> None:
        """Publish one sample."""
        self.pub_state.publish(to_msg(MachineState, machine_state_fields(sample)))
        joints = joint_state_fields(sample)
        if joints is not None:
            self.pub_joints.publish(to_msg(JointState, joints))
            self.counts.joint_states += 1
        self.counts.samples += 1
        if self.counts.samples == 1:
            self.counts.first_t_s = sample.t_s
        self.counts.last_t_s = sample.t_s

    def publish_status(self, ok: bool, message: str) -> None:
        """One DiagnosticStatus of the source: OK, or STALE (3) with the reason."""
        status = {"level": bytes([0 if ok else 3]), "name": f"{NAME}: {self.values['source']}",
                  "message": message, "hardware_id": "machine",
                  "values": [{"key": "samples", "value": str(self.counts.samples)}]}
        self.pub_diagnostics.publish(to_msg(DiagnosticArray, {"header": header_fields(time.time_ns(), ""),
                                                              "status": [status]}))

    def wait_for_subscribers(self, timeout_s: float) -> None:
        """Up to timeout_s until /machine/state has a subscriber (then a moment for it to match our side)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and self.running():
            if self.pub_state.get_subscription_count() > 0:
                time.sleep(0.25)
                return
            time.sleep(0.02)

    def replay(self, samples: Sequence[MachineSample], rate: float) -> TelemetryCounts:
        """Publish the samples at their timestamps / rate (module text)."""
        pacer = Pacer(rate)
        if samples:
            pacer.restart(round(samples[0].t_s * 1e9))
        for sample in samples:
            if not pacer.wait(round(sample.t_s * 1e9), self.running):
                break
            self.emit(sample)
        with suppress(Exception):  # a reader that went away: nothing to wait for
            self.pub_state.wait_for_all_acked(Duration(seconds=2.0))
        return self.counts

    async def bridge(self, settings: Any, log: Callable[[str], None]) -> TelemetryCounts:
        """Run the OPC UA bridge until SIGINT / SIGTERM (module text)."""
        from roadheader_twin.telemetry.opcua_bridge import OpcUaBridge

        state = {"ok": False, "text": "connecting"}

        def on_status(ok: bool, text: str) -> None:
            state.update(ok=ok, text=text)
            self.publish_status(ok, text)

        bridge = OpcUaBridge(settings, self.emit, log=log, on_status=on_status)
        stop = asyncio.Event()

        async def watch() -> None:
            next_status = time.monotonic() + STATUS_PERIOD_S
            while not stop.is_set():
                if not self.running():
                    stop.set()
                if time.monotonic() >= next_status:
                    self.publish_status(bool(state["ok"]), str(state["text"]))
                    next_status += STATUS_PERIOD_S
                await asyncio.sleep(0.05)

        watcher = asyncio.ensure_future(watch())
        try:
            await bridge.run(stop)
        finally:
            stop.set()
            await watcher
        return self.counts


def log_samples(samples: Sequence[MachineSample]) -> str:
    """One line about what a log holds."""
    from roadheader_twin.telemetry.plc_log import describe

    return describe(list(samples))


def quiet_asyncua() -> None:
    """asyncua logs every lost connection with a traceback; the bridge says it in one line itself."""
    logging.getLogger("asyncua").setLevel(logging.CRITICAL)


def load_samples(values: dict[str, Any]) -> list[MachineSample]:
    """csv / parquet parameters -> the log's samples (DataFormatError / ArgumentError: one line)."""
    from roadheader_twin.telemetry.column_map import parse_map
    from roadheader_twin.telemetry.plc_log import LogFormat, read_plc_log

    if not values["file"]:
        raise ParameterError(f"parameter file: required with source {values['source']}")
    specs = parse_map(list(values["map"]), "map")
    fmt = LogFormat(values["time_column"], values["time_unit"], values["delimiter"] or None, values["decimal"])
    return read_plc_log(Path(values["file"]), values["source"], specs, fmt)


def bridge_settings(values: dict[str, Any]) -> Any:
    """opcua parameters -> BridgeSettings (BridgeError / ArgumentError: one line)."""
    from roadheader_twin.telemetry.column_map import parse_map
    from roadheader_twin.telemetry.opcua_bridge import BridgeSettings

    specs = parse_map(list(values["nodes"]), "--node")
    interval = float(values["publishing_interval_ms"])
    if not (math.isfinite(interval) and interval > 0):
        raise ParameterError(f"parameter publishing_interval_ms = {interval}: expected a number > 0")
    republish = float(values.get("republish_s", 0.1))
    if not (math.isfinite(republish) and republish >= 0):
        raise ParameterError(f"parameter republish_s = {republish}: expected a finite number >= 0")
    settings = BridgeSettings(values["endpoint"], tuple(specs), publishing_interval_ms=interval,
                              republish_s=republish)
    settings.check()
    return settings


def run_telemetry(
    parameters: Sequence[Parameter[Any]] = (),
    args: Sequence[str] | None = None,
    samples: Sequence[MachineSample] | None = None,
    log: Callable[[str], None] | None = None,
) -> TelemetryCounts:
    """Init rclpy, run the node (replay `samples` if given, else its source), shut down. KeyboardInterrupt
    after a SIGINT / SIGTERM (the CLI exits 130)."""
    signals = StopSignals().install()
    node: MachineTelemetryNode | None = None
    counts = TelemetryCounts()
    try:
        init_ros(args)
        node = MachineTelemetryNode(stop=signals, parameter_overrides=list(parameters))
        logger = node.get_logger()

        def to_log(text: str) -> None:
            logger.info(text)

        say = log or to_log
        values = node.values
        if values["source"] == "opcua":
            quiet_asyncua()
            counts = asyncio.run(node.bridge(bridge_settings(values), say))
        else:
            replayed = list(samples) if samples is not None else load_samples(values)
            rate = float(values["rate"])
            if not (math.isfinite(rate) and rate >= 0):
                raise ParameterError(f"parameter rate = {rate}: expected a finite number >= 0")
            node.wait_for_subscribers(float(values["wait_for_subscribers_s"]))
            counts = node.replay(replayed, rate)
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        signals.restore()
    if signals.requested:
        raise KeyboardInterrupt
    return counts


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin machine_telemetry --ros-args -p source:=csv -p file:=...`."""

    def body() -> int:
        with suppress(KeyboardInterrupt):
            run_telemetry(args=args if args is not None else sys.argv)
        return 0

    return guarded(NAME, body, stderr_line(NAME))


if __name__ == "__main__":
    sys.exit(main())
