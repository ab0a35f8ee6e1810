"""monitor node: AccelerationBlock (+ RotorState as the tachometer) -> ConditionMonitor -> condition indicators,
spectra and diagnostics (docs/monitoring.md).

Topics (relative names, in the node's namespace, /roadheader unless remapped with `-r __ns:=/other`):
in `acceleration` (AccelerationBlock) and `rotor_state` (RotorState: f_r = (omega + mean d(phi_h)/dt) / 2 pi,
A-T1), both best effort (so a slow monitor never holds the pipeline back; `reliable_input:=true` for lock-step
tests); out `condition` (ConditionIndicators, one per channel and block), `spectrum` (Spectrum, one per
channel every `spectrum_period_s` of sim time) and the global `/diagnostics` (DiagnosticArray, one status per
channel every `diagnostic_period_s` wall s and at each level change; STALE after `stale_after_s` without data).
Service `~/reset_alarms` (std_srvs/Trigger): every level back to OK (also latched ones).

The monitor's parameters (MONITOR_PARAMS) can be changed while it runs (`ros2 param set`, the dashboard);
a bad value is refused with a reason and changes nothing. Each is statically typed once its start value is
checked (double, integer, bool, string, double array; MONITOR_RANGES as descriptor ranges), so a refused set
keeps the parameter's type, and an integer set on a double (`ros2 param set ... alert_mm_s 150`) is stored as
the double 150.0 (ros/params.py: pin_type, widen_integers). The twin's run parameters (condition, ...) are read
once, as in every node: the head's nominal speed and spline teeth come from the configuration. An end-of-run
marker (empty block) restarts the windows; the node runs until SIGINT.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult  # type: ignore[import-untyped]
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.qos import qos_profile_sensor_data
from roadheader_twin_msgs.msg import AccelerationBlock, ConditionIndicators, OperatingPoint, RotorState, Spectrum
from std_srvs.srv import Trigger

from roadheader_twin import topics
from roadheader_twin.analysis.condition import BearingLine, bearing_lines
from roadheader_twin.io.wire.messages import sensor_block_from_msg, state_block_from_msg
from roadheader_twin.monitor.alarms import LEVEL_NAMES, AlarmLimits
from roadheader_twin.monitor.baseline import load_baseline
from roadheader_twin.monitor.core import (
    ENVELOPE_ALERT_DB,
    ENVELOPE_TRIP_DB,
    ChannelCondition,
    ConditionMonitor,
    MonitorSettings,
    MonitorSettingsError,
    check_node_timing,
    rotation_hz_from_state,
)
from roadheader_twin.monitor.envelope import XTR260_BEARINGS, EnvelopeCondition
from roadheader_twin.monitor.speed import SpeedTrack
from roadheader_twin.monitor.wire import (
    condition_fields,
    diagnostic_array_fields,
    envelope_status_fields,
    spectrum_fields,
    status_fields,
)
from roadheader_twin.monitor.zones import DEFAULT_TABLE, ZONE_TABLES
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import ToolNode, run_node
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.params import declare_settings, pin_type, static_type

NAME = "monitor"
NAMESPACE = topics.NAMESPACE  # the twin's default namespace
ACCELERATION, ROTOR_STATE, CONDITION, SPECTRUM, OPERATING_POINT_APPLIED, ORDER_SPECTRUM = (
    topics.relative(t) for t in (topics.ACCELERATION, topics.ROTOR_STATE, topics.CONDITION, topics.SPECTRUM,
                                 topics.OPERATING_POINT_APPLIED, topics.ORDER_SPECTRUM))

_BC, _CD = ZONE_TABLES[DEFAULT_TABLE][1:]
# name -> (default, description with unit). All can be changed at run time.
MONITOR_PARAMS: dict[str, tuple[Any, str]] = {
    "window_s": (1.0, "s, rolling window of the indicators"),
    "velocity_band_hz": ([2.0, 1000.0], "Hz, [lo, hi] of the velocity RMS (frequency-domain integration)"),
    "band_edges_hz": ([2.0, 10.0, 100.0, 1000.0], "Hz, ascending edges of the acceleration band RMS"),
    "order_window_s": (4.0, "s, window of the order amplitudes"),
    "rotation_orders": (6, "orders k f_r, k = 1..N"),
    "mesh_sidebands": (2, "sidebands f_m +- k f_r, k = 0..N"),
    "spectrum_period_s": (1.0, "s of sim time between two spectra"),
    "spectrum_record_s": (8.0, "s of signal in each Welch spectrum (>= 4 s: 0.25 Hz segments, A-N8)"),
    "zone_table": (DEFAULT_TABLE, "ISO 10816-3 zone table (a convention): " + ", ".join(ZONE_TABLES)),
    "alert_mm_s": (_BC, "mm/s, velocity RMS of WARN (default: the table's B/C boundary)"),
    "trip_mm_s": (_CD, "mm/s, velocity RMS of ERROR (default: the table's C/D boundary)"),
    "deadband": (0.1, "fraction of a threshold the value must fall below it to leave a level"),
    "min_duration_s": (0.5, "s of sim time a new level must hold before it is taken"),
    "latching": (False, "levels stay until reset_alarms"),
    # off by default live: the kurtogram and envelope spectra of 7 channels take ~0.1 s per spectrum update, in which
    # a best-effort monitor at 3x replay lost blocks (each restarts its windows: no condition then)
    "envelope": (False, "envelope indicators per channel with the spectra: BPFO/BPFI±f_r/BSF/FTF levels, dB"),
    "envelope_band_hz": ([0.0, 0.0], "Hz, [lo, hi] demodulation band of the envelope; [0, 0] = the fast kurtogram's"),
    "envelope_alert_db": (ENVELOPE_ALERT_DB, "dB over the envelope median, envelope_db of WARN (a baseline's first)"),
    "envelope_trip_db": (ENVELOPE_TRIP_DB, "dB over the envelope median, envelope_db of ERROR (a baseline's first)"),
    "baseline": ("", "path of a baseline YAML (roadheader-twin baseline): per-channel alert/trip from the healthy "
                 "twin at the nearest operating point; '' = alert_mm_s/trip_mm_s (docs/sync.md)"),
    "stale_after_s": (2.0, "wall s without data before the statuses turn STALE"),
    "diagnostic_period_s": (1.0, "wall s between two DiagnosticArray messages"),
    "reliable_input": (False, "subscribe reliable (lock-step tests); default best effort (never stalls the twin)"),
}
_FLOAT_ARRAYS = ("velocity_band_hz", "band_edges_hz", "envelope_band_hz")
# inclusive descriptor ranges (what `ros2 param describe` shows; MonitorSettings.check refuses the rest, e.g. 0 s)
MONITOR_RANGES: dict[str, tuple[float, float]] = {
    "window_s": (0.0, math.inf),
    "order_window_s": (0.0, math.inf),
    "rotation_orders": (0, 2**31 - 1),
    "mesh_sidebands": (0, 2**31 - 1),
    "spectrum_period_s": (0.0, math.inf),
    "spectrum_record_s": (4.0, math.inf),
    "alert_mm_s": (0.0, math.inf),
    "envelope_alert_db": (0.0, math.inf),
    "envelope_trip_db": (0.0, math.inf),
    "trip_mm_s": (0.0, math.inf),
    "deadband": (0.0, 1.0),
    "min_duration_s": (0.0, math.inf),
    "stale_after_s": (0.0, math.inf),
    "diagnostic_period_s": (0.0, math.inf),
}


def coerce_parameter(name: str, value: Any) -> Any:
    """A parameter value as the type of its default; ValueError with the reason."""
    default = MONITOR_PARAMS[name][0]
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError("expected true or false")
        return value
    if name in _FLOAT_ARRAYS:
        if isinstance(value, str) or not hasattr(value, "__len__"):
            raise ValueError("expected an array of numbers")
        out = [float(v) for v in value]
        if name in ("velocity_band_hz", "envelope_band_hz") and len(out) != 2:
            raise ValueError("expected [lo, hi]")
        return out
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError("expected an integer")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ValueError("expected a number")
        return float(value)
    if not isinstance(value, str):
        raise ValueError("expected a string")
    return value


def settings_from(
    values: dict[str, Any], mesh_teeth: int, bearings: tuple[BearingLine, ...] = XTR260_BEARINGS
) -> MonitorSettings:
    """MonitorSettings from the monitor's parameter values (MonitorSettingsError when inconsistent)."""
    band = values["envelope_band_hz"]
    settings = MonitorSettings(
        window_s=values["window_s"],
        velocity_band_hz=(values["velocity_band_hz"][0], values["velocity_band_hz"][1]),
        band_edges_hz=tuple(values["band_edges_hz"]),
        order_window_s=values["order_window_s"],
        rotation_orders=values["rotation_orders"],
        mesh_sidebands=values["mesh_sidebands"],
        mesh_teeth=mesh_teeth,
        spectrum_period_s=values["spectrum_period_s"],
        spectrum_record_s=values["spectrum_record_s"],
        zone_table=values["zone_table"],
        limits=AlarmLimits(
            values["alert_mm_s"], values["trip_mm_s"], values["deadband"], values["min_duration_s"], values["latching"]
        ),
        baseline=load_baseline(values["baseline"]) if values.get("baseline") else None,
        envelope=values["envelope"],
        envelope_band_hz=None if band[0] == band[1] == 0.0 else (band[0], band[1]),
        envelope_limits=AlarmLimits(values["envelope_alert_db"], values["envelope_trip_db"], values["deadband"],
                                    values["min_duration_s"], values["latching"]),
        bearings=bearings,
    )
    settings.check()
    check_node_timing(values["stale_after_s"], values["diagnostic_period_s"])
    return settings


class MonitorNode(ToolNode):
    """Thin adapter over ConditionMonitor (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NAME, NAMESPACE)
        self.values: dict[str, Any] = {}
        for name, (default, text) in MONITOR_PARAMS.items():  # first: declare_settings refuses undeclared ones
            descriptor = ParameterDescriptor(description=text, dynamic_typing=True)
            value = self.declare_parameter(name, default, descriptor).value
            try:
                self.values[name] = coerce_parameter(name, value)
            except ValueError as error:
                raise MonitorSettingsError(f"parameter {name} = {value!r}: {error}") from None
        self.settings = declare_settings(self)
        self.summary_file = self.settings.summary_file
        config = self.settings.config
        self.speed_rpm = config.drive.speed_rpm
        self.speed = SpeedTrack(config.drive.speed_rpm)  # nominal speed over sim time (operating_point/applied)
        self.tachometer = False  # True once a RotorState arrived
        self.bearings = bearing_lines(config)  # A-B1, as analysis.condition.RunCondition
        self.monitor = ConditionMonitor(settings_from(self.values, config.rotor.spline_teeth, self.bearings))
        for name, (default, text) in MONITOR_PARAMS.items():  # checked: from now on statically typed
            pin_type(self, name, self.values[name], static_type(default), text, MONITOR_RANGES.get(name))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        fast = self.settings.fast
        self.pub_condition = self.create_publisher(
            ConditionIndicators, CONDITION, qos.topic_profile(topics.CONDITION, fast))
        self.pub_spectrum = self.create_publisher(Spectrum, SPECTRUM, qos.topic_profile(topics.SPECTRUM, fast))
        self.pub_order_spectrum: Any = None  # created with the first order spectra: no empty channel before
        self.out_qos = qos.topic_profile(topics.ORDER_SPECTRUM, fast)
        self.pub_diagnostics = self.create_publisher(
            DiagnosticArray, topics.DIAGNOSTICS, qos.topic_profile(topics.DIAGNOSTICS, fast))
        in_qos = qos.keep_all_reliable() if self.values["reliable_input"] else qos_profile_sensor_data
        self.create_subscription(AccelerationBlock, ACCELERATION, self._on_acceleration, in_qos)
        self.create_subscription(RotorState, ROTOR_STATE, self._on_rotor_state, in_qos)
        self.create_subscription(OperatingPoint, OPERATING_POINT_APPLIED, self._on_operating_point,
                                 qos.keep_all_reliable())
        self.create_service(Trigger, "~/reset_alarms", self._on_reset)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.values["diagnostic_period_s"], self._publish_diagnostics, clock=self.steady)
        self.latest: dict[str, ChannelCondition] = {}
        self.latest_envelope: dict[str, EnvelopeCondition] = {}
        self.last_data = time.monotonic()
        self.counts = {CONDITION: 0, SPECTRUM: 0, ORDER_SPECTRUM: 0, topics.DIAGNOSTICS: 0}
        self.blocks = 0
        self.cpu_s: list[float] = []  # thread CPU time per block: feed + publish
        self.events: list[dict[str, Any]] = []
        self.get_logger().info(
            f"monitoring {self.resolve_topic_name(ACCELERATION)} -> {self.resolve_topic_name(CONDITION)}, "
            f"{self.resolve_topic_name(SPECTRUM)}, {topics.DIAGNOSTICS}"
        )

    # ------------------------------------------------------------------------------------------- inputs

    def _on_rotor_state(self, msg: RotorState) -> None:
        block = state_block_from_msg(msg)
        if len(block):
            self.tachometer = True
            self.monitor.set_rotation(rotation_hz_from_state(block, self.speed.at(block.t0)))

    def _on_operating_point(self, msg: OperatingPoint) -> None:
        if msg.accepted:
            stamp = msg.header.stamp
            self.speed.apply(stamp.sec + 1e-9 * stamp.nanosec, msg.speed_rpm, msg.ramp_s)

    def _on_acceleration(self, msg: AccelerationBlock) -> None:
        t0 = time.thread_time()
        block = sensor_block_from_msg(msg)
        if len(block) == 0:  # end-of-run marker: the next run starts with empty windows
            self.get_logger().info(f"end of run at sample {block.first_index}")
            self.monitor = ConditionMonitor(self.monitor.settings)
            return
        self.last_data = time.monotonic()
        if not self.tachometer and self.speed.events:  # no RotorState: the applied operating point's speed
            self.monitor.set_rotation(self.speed.at(block.t0 + len(block) / block.sample_rate) / 60.0)
        update = self.monitor.feed(block)
        self.blocks += 1
        for condition in update.conditions:
            self.pub_condition.publish(to_msg(ConditionIndicators, condition_fields(condition)))
            self.latest[condition.channel] = condition
        self.counts[CONDITION] += len(update.conditions)
        if update.spectra is not None:
            for spectrum in update.spectra.spectra:
                self.pub_spectrum.publish(to_msg(Spectrum, spectrum_fields(spectrum, update.spectra)))
            self.counts[SPECTRUM] += len(update.spectra.spectra)
        if update.order_spectra is not None:
            if self.pub_order_spectrum is None:
                self.pub_order_spectrum = self.create_publisher(Spectrum, ORDER_SPECTRUM, self.out_qos)
            for spectrum in update.order_spectra.spectra:
                self.pub_order_spectrum.publish(to_msg(Spectrum, spectrum_fields(spectrum, update.order_spectra)))
            self.counts[ORDER_SPECTRUM] += len(update.order_spectra.spectra)
        for envelope in update.envelopes:
            self.latest_envelope[envelope.channel] = envelope
        tagged = [*((e, "mm/s") for e in update.events), *((e, "dB envelope") for e in update.envelope_events)]
        for event, unit in tagged:
            text = f"{event.channel}: {LEVEL_NAMES[event.old]} -> {LEVEL_NAMES[event.new]} at {event.value:.3g} {unit}"
            self.get_logger().info(f"t = {event.t_s:.3f} s: {text}")
            self.events.append({"t_s": event.t_s, "channel": event.channel, "old": event.old, "new": event.new,
                                "indicator": "envelope_db" if unit.endswith("envelope") else "velocity_rms"})
        if update.events or update.envelope_events:
            self._publish_diagnostics()
        self.cpu_s.append(time.thread_time() - t0)

    # ------------------------------------------------------------------------------------------- outputs

    def _publish_diagnostics(self) -> None:
        if not self.latest:
            return
        idle = time.monotonic() - self.last_data
        stale = idle if idle > self.values["stale_after_s"] else None
        levels = self.monitor.levels()
        settings = self.monitor.settings
        source = settings.baseline.source if settings.baseline is not None else ""
        statuses = []
        for name, condition in self.latest.items():
            limits = self.monitor.limits_for(name)
            fields = status_fields(
                self.get_name(), condition, levels.get(name, 0) if limits is not None else 0,
                limits, settings.zone_table, stale, source if limits is not settings.limits else "",
            )
            fields["level"] = bytes([fields["level"]])
            statuses.append(fields)
        for name, envelope in self.latest_envelope.items():
            limits = self.monitor.envelope_limits_for(name)
            fields = envelope_status_fields(self.get_name(), envelope, limits, stale,
                                            source if limits is not settings.envelope_limits else "")
            fields["level"] = bytes([fields["level"]])
            statuses.append(fields)
        t_s = max(c.t_s for c in self.latest.values())
        self.pub_diagnostics.publish(to_msg(DiagnosticArray, diagnostic_array_fields(t_s, statuses)))
        self.counts[topics.DIAGNOSTICS] += 1

    # ------------------------------------------------------------------------------------------- control

    def _on_set_parameters(self, params: list[Any]) -> SetParametersResult:
        values = dict(self.values)
        try:
            for param in params:
                if param.name not in MONITOR_PARAMS:
                    continue
                if param.name in ("reliable_input", "diagnostic_period_s"):
                    raise MonitorSettingsError(f"{param.name} is read at start only")
                values[param.name] = coerce_parameter(param.name, param.value)
            settings = settings_from(values, self.monitor.settings.mesh_teeth, self.bearings)
        except (ValueError, MonitorSettingsError) as error:
            return SetParametersResult(successful=False, reason=str(error))
        self.values = values
        self.monitor.update_settings(settings)
        self.get_logger().info("monitor settings changed: " + ", ".join(f"{p.name}={p.value}" for p in params))
        return SetParametersResult(successful=True)

    def _on_reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self.monitor.reset_alarms()
        self.get_logger().info("alarms reset")
        self._publish_diagnostics()
        response.success = True
        response.message = "every channel back to OK"
        return response

    # ------------------------------------------------------------------------------------------- run_node

    def summary(self) -> dict[str, Any]:
        """Blocks, lost samples, messages, CPU time per block (ms: median, p95, max), alarm events."""
        cpu = np.asarray(self.cpu_s) * 1e3
        return {
            "node": self.get_name(),
            "blocks": self.blocks,
            "lost_samples": self.monitor.lost_samples,
            "published": {self.resolve_topic_name(t): n for t, n in self.counts.items()},
            "cpu_ms_per_block": {
                "median": float(np.median(cpu)) if cpu.size else None,
                "p95": float(np.percentile(cpu, 95)) if cpu.size else None,
                "max": float(cpu.max()) if cpu.size else None,
            },
            "events": self.events,
        }

    def last_words(self) -> None:
        """SIGINT / SIGTERM: the last diagnostics."""
        self._publish_diagnostics()


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin monitor`."""
    return run_node(MonitorNode, NAME, args)


if __name__ == "__main__":
    sys.exit(main())
