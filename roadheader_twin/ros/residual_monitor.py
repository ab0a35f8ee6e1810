"""residual_monitor node: the twin's and the machine's ConditionIndicators -> residuals machine - twin per paired
channel, judged against the baseline's seed-to-seed scatter (monitor/residuals.py; docs/sync.md "Side by side").

Two monitor instances give the indicators: the twin's monitor (`/roadheader/condition`) and a monitor on the
machine's accelerations (`ros2 run roadheader_twin monitor --ros-args -r __ns:=/machine -r
__node:=machine_monitor`: `/machine/condition`). This node pairs their channels (`pairs`, TWIN=MEASURED as
`compare --map`; empty: every baseline channel with the same name) and publishes

* `residual` (ConditionIndicators, one per pair and machine block, channel "TWIN=MEASURED"): rms, velocity_rms
  and band_rms hold measured - expected of the moving means over the baseline's residual_window_s; level the
  pair's level; rotation_hz the twin's measured head speed (it selects the baseline's operating point);
* `/diagnostics`: one status per pair ("residual_monitor: head.ax=head.ax"), every `diagnostic_period_s` and
  at each level change, with expected, measured, residual and band per indicator; STALE after
  `stale_after_s` without machine data.

Parameters are read at start (`baseline` is required). Service `~/reset_alarms` (std_srvs/Trigger).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor  # type: ignore[import-untyped]
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.qos import qos_profile_sensor_data
from roadheader_twin_msgs.msg import ConditionIndicators
from std_srvs.srv import Trigger

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import header_fields, time_ns
from roadheader_twin.monitor.alarms import LEVEL_NAMES, STALE, AlarmLimits
from roadheader_twin.monitor.baseline import BaselineError, load_baseline
from roadheader_twin.monitor.core import ChannelCondition
from roadheader_twin.monitor.residuals import ChannelPair, PairResidual, ResidualMonitor, parse_pairs
from roadheader_twin.monitor.wire import diagnostic_array_fields
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import ToolNode, run_node
from roadheader_twin.ros.convert import to_msg

NAME = "residual_monitor"
NAMESPACE = topics.CONDITION.rsplit("/", 1)[0]  # "/roadheader"
RESIDUAL = topics.RESIDUAL.removeprefix(NAMESPACE + "/")
PARAMS: dict[str, tuple[Any, str]] = {
    "baseline": ("", "path of the baseline YAML (roadheader-twin baseline); required"),
    "pairs": ("", "TWIN=MEASURED pairs, comma-separated (compare --map); '' = every baseline channel with itself"),
    "twin_condition": (topics.CONDITION, "topic of the twin's ConditionIndicators"),
    "machine_condition": (topics.MACHINE_NAMESPACE + "/condition", "topic of the machine's ConditionIndicators"),
    "deadband": (0.1, "fraction of a band the residual must fall below it to leave a level"),
    "min_duration_s": (0.5, "s of sim time a new level must hold before it is taken"),
    "stale_after_s": (2.0, "wall s without machine data before the statuses turn STALE"),
    "diagnostic_period_s": (1.0, "wall s between two DiagnosticArray messages"),
    "reliable_input": (False, "subscribe reliable (lock-step tests); default best effort"),
}


def condition_from_msg(msg: Any) -> ChannelCondition:
    """A ConditionIndicators message as the core's ChannelCondition (the fields the residuals read)."""
    stamp = msg.header.stamp
    return ChannelCondition(
        channel=msg.channel, point=msg.header.frame_id, unit=msg.unit, t_s=stamp.sec + 1e-9 * stamp.nanosec,
        window_s=msg.window_s, first_sample_index=msg.first_sample_index, samples=msg.samples, rms=msg.rms,
        peak=msg.peak, crest_factor=msg.crest_factor, kurtosis=msg.kurtosis, velocity_rms=msg.velocity_rms,
        velocity_unit=msg.velocity_unit, velocity_band_hz=(msg.velocity_band_lo_hz, msg.velocity_band_hi_hz),
        band_edges_hz=tuple(msg.band_edges_hz), band_rms=tuple(msg.band_rms), rotation_hz=msg.rotation_hz,
        mesh_hz=msg.mesh_hz, order_labels=tuple(msg.order_labels),
        order_frequencies_hz=tuple(msg.order_frequencies_hz), order_amplitude=tuple(msg.order_amplitude),
        zone=msg.zone, level=msg.level,
    )


def residual_fields(r: PairResidual, band_edges_hz: tuple[float, ...], rotation_hz: float) -> dict[str, Any]:
    """A pair's residuals as ConditionIndicators fields (rms, velocity_rms, band_rms = measured - expected)."""
    by_name = {i.indicator: i.residual for i in r.indicators}
    bands = [i.residual for i in r.indicators[2:]]
    return {
        "header": header_fields(time_ns(r.t_s), ""), "channel": r.pair.name, "unit": r.unit,
        "rms": by_name["rms"], "velocity_rms": by_name["velocity_rms"],
        "velocity_unit": "mm/s" if r.unit == "m/s^2" else "mrad/s",
        "band_edges_hz": list(band_edges_hz), "band_rms": bands, "rotation_hz": rotation_hz,
        "zone": "", "level": r.level,
    }


def residual_status(node: str, pair: ChannelPair, r: PairResidual | None, stale_s: float | None) -> dict[str, Any]:
    """diagnostic_msgs/DiagnosticStatus of one pair."""
    values: list[dict[str, str]] = []
    if stale_s is not None:
        level, message = STALE, f"no machine data for {stale_s:.1f} s"
    elif r is None:
        level, message = 0, "waiting for a full residual window of both sides"
    else:
        level = r.level
        worst = max(r.indicators, key=lambda i: (i.level, abs(i.residual) / i.band_alert if i.band_alert else 0))
        message = (f"{LEVEL_NAMES[level]}: {worst.indicator} machine - twin {worst.residual:+.3g} "
                   f"(band +-{worst.band_alert:.3g} alert, +-{worst.band_trip:.3g} trip)")
        for i in r.indicators:
            values.append({"key": i.indicator, "value": f"measured {i.measured:.6g}, expected {i.expected:.6g}, "
                           f"residual {i.residual:+.6g}, band {i.band_alert:.6g}/{i.band_trip:.6g}"})
    return {"level": bytes([level]), "name": f"{node}: {pair.name}", "message": message,
            "hardware_id": pair.machine, "values": values}


class ResidualMonitorNode(ToolNode):
    """Thin adapter over ResidualMonitor (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NAME, NAMESPACE)
        self.values = {
            name: self.declare_parameter(name, default, ParameterDescriptor(description=text)).value
            for name, (default, text) in PARAMS.items()
        }
        if not self.values["baseline"]:
            raise BaselineError("parameter baseline: required (a file of roadheader-twin baseline)")
        baseline = load_baseline(self.values["baseline"])
        items = [p for p in str(self.values["pairs"]).split(",") if p.strip()]
        pairs = parse_pairs(items or [f"{c}={c}" for c in baseline.points[0].channels])
        template = AlarmLimits(1.0, 1.0, self.values["deadband"], self.values["min_duration_s"])
        problem = template.problem()
        if problem is not None:
            raise BaselineError(f"parameters deadband / min_duration_s: {problem}")
        self.residuals = ResidualMonitor(pairs, baseline, template)
        self.band_edges = baseline.band_edges_hz
        self.rotation_hz = float("nan")
        in_qos = qos.keep_all_reliable() if self.values["reliable_input"] else qos_profile_sensor_data
        self.create_subscription(ConditionIndicators, self.values["twin_condition"], self._on_twin, in_qos)
        self.create_subscription(ConditionIndicators, self.values["machine_condition"], self._on_machine, in_qos)
        out_qos = qos.profile("block", False)
        self.pub_residual = self.create_publisher(ConditionIndicators, RESIDUAL, out_qos)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, out_qos)
        self.create_service(Trigger, "~/reset_alarms", self._on_reset)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.values["diagnostic_period_s"], self._publish_diagnostics, clock=self.steady)
        self.last_machine: float | None = None
        self.last_t_s = 0.0
        self.get_logger().info(
            f"residuals {self.values['machine_condition']} - {self.values['twin_condition']} for "
            f"{', '.join(p.name for p in pairs)} against {baseline.source}"
        )

    def _on_twin(self, msg: ConditionIndicators) -> None:
        condition = condition_from_msg(msg)
        if condition.rotation_hz == condition.rotation_hz:  # not NaN: the baseline's point nearest this speed
            self.rotation_hz = condition.rotation_hz
            self.residuals.set_speed(60.0 * condition.rotation_hz)
        self.residuals.twin(condition)

    def _on_machine(self, msg: ConditionIndicators) -> None:
        self.last_machine = time.monotonic()
        result, events = self.residuals.machine(condition_from_msg(msg))
        if result is None:
            return
        self.last_t_s = result.t_s
        self.pub_residual.publish(to_msg(ConditionIndicators, residual_fields(result, self.band_edges,
                                                                              self.rotation_hz)))
        for event in events:
            self.get_logger().info(f"t = {event.t_s:.3f} s: {event.channel}: {LEVEL_NAMES[event.old]} -> "
                                   f"{LEVEL_NAMES[event.new]} at |residual| {event.value:.3g}")
        if events:
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        if self.last_machine is None:
            return
        idle = time.monotonic() - self.last_machine
        stale = idle if idle > self.values["stale_after_s"] else None
        statuses = [residual_status(self.get_name(), p, self.residuals.latest.get(p.twin), stale)
                    for p in self.residuals.pairs]
        self.pub_diagnostics.publish(to_msg(DiagnosticArray, diagnostic_array_fields(self.last_t_s, statuses)))

    def _on_reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.residuals.reset()
        response.success, response.message = True, "every pair back to OK, residual windows emptied"
        return response

    # ------------------------------------------------------------------------------------------- run_node

    def last_words(self) -> None:
        """SIGINT / SIGTERM: the last diagnostics (no summary file)."""
        self._publish_diagnostics()


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin residual_monitor`."""
    return run_node(ResidualMonitorNode, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
