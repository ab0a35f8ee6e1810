"""`roadheader-twin baseline` on the sweep engine: healthy runs -> the monitor's window indicators -> a Baseline.

Each run is one Dask task (`baseline_run`): the twin simulates `duration` s after its warm-up with exactly the
configuration the live twin runs (the condition, --set and the design point; not the sweeps' step default), its
SensorBlocks go through ConditionMonitor with the monitor's settings, and every full window after the warm-up
gives one value per channel and indicator. `build_baseline` pools them per operating point (monitor/baseline.py
for the statistics). The run count is checked before anything runs: the trip quantile needs
`required_windows(q)` independent windows (seeds x floor(duration / window_s)).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.core.config import load_config
from roadheader_twin.monitor.baseline import (
    Baseline,
    BaselineError,
    BaselinePoint,
    ChannelBaseline,
    indicator_names,
    levels_of,
    required_windows,
)
from roadheader_twin.monitor.core import ChannelCondition, ConditionMonitor, MonitorSettings, velocity_unit
from roadheader_twin.sweep.design import Design, RunSpec, SweepSettings, build_table, format_value
from roadheader_twin.sweep.task import Row, empty_row, one_line

WindowSeries = dict[str, dict[str, list[float]]]  # channel -> indicator -> one value per full window


@dataclass(frozen=True)
class BaselineRequest:
    """What a baseline is computed from: runs (condition, --set, duration in s) and the quantiles asked."""

    condition: str
    overrides: tuple[str, ...]
    duration: float
    seeds: tuple[int, ...]
    alert_quantile: float = 0.99
    trip_quantile: float = 0.999
    residual_window_s: float = 5.0
    monitor: MonitorSettings = MonitorSettings()

    def independent_windows(self) -> int:
        """Non-overlapping monitor windows per operating point: seeds x floor(duration / window_s)."""
        return len(self.seeds) * math.floor(self.duration / self.monitor.window_s + 1e-9)

    def check(self) -> None:
        """BaselineError if the quantiles are out of order or the runs too few for the trip quantile."""
        if not 0.0 < self.alert_quantile <= self.trip_quantile < 1.0:
            raise BaselineError(
                f"--alert-quantile {self.alert_quantile:g}, --trip-quantile {self.trip_quantile:g}: "
                "expected 0 < alert <= trip < 1"
            )
        need = required_windows(self.trip_quantile)
        have = self.independent_windows()
        if have < need:
            per_seed = max(math.floor(self.duration / self.monitor.window_s + 1e-9), 1)
            raise BaselineError(
                f"--seeds: {len(self.seeds)} seeds x {self.duration:g} s give {have} independent "
                f"{self.monitor.window_s:g}-s windows; the {self.trip_quantile:g} quantile needs at least {need} "
                f"(ln 0.05 / ln q, for its 95 % upper bound): use at least {math.ceil(need / per_seed)} seeds at "
                f"--duration {self.duration:g}, a longer --duration, or a lower --trip-quantile"
            )


def window_series(blocks: Sequence[SensorBlock], settings: MonitorSettings, start_s: float,
                  rotation_hz: float) -> tuple[WindowSeries, dict[str, str]]:
    """Feed `blocks` through ConditionMonitor; every full window ending after `start_s` (s of sim time) gives
    one value per channel and indicator. Returns the series and each channel's unit."""
    monitor = ConditionMonitor(dataclasses.replace(settings, envelope=False))  # the baseline holds no envelope
    monitor.set_rotation(rotation_hz)
    names = indicator_names(settings.band_edges_hz)
    series: WindowSeries = {}
    units: dict[str, str] = {}
    n_full = max(round(settings.window_s * blocks[0].sample_rate), 1) if blocks else 0
    for block in blocks:
        if block.t0 + len(block) / block.sample_rate <= start_s:
            continue  # the warm-up, discarded as in every statistic of the twin (A-N5)
        for c in monitor.feed(block).conditions:
            if c.samples < n_full or c.first_sample_index / block.sample_rate < start_s - 1e-9:
                continue
            units[c.channel] = c.unit
            values = indicator_values(c)
            target = series.setdefault(c.channel, {n: [] for n in names})
            for name in names:
                target[name].append(values[name])
    return series, units


def indicator_values(c: ChannelCondition) -> dict[str, float]:
    """A ChannelCondition's baseline indicators by name (monitor/baseline.indicator_names)."""
    names = indicator_names(c.band_edges_hz)
    return dict(zip(names, (c.rms, c.velocity_rms, *c.band_rms), strict=True))


def baseline_run(settings: SweepSettings, spec: RunSpec) -> Row:
    """One healthy run -> a row with its window series (a Dask task: never raises, a bad run is `failed`)."""
    from roadheader_twin.core.simulate import run

    row = empty_row(spec, "ok", "")
    try:
        overrides = [*settings.overrides, *(f"{k}={format_value(v)}" for k, v in spec.params)]
        config = load_config(settings.condition, overrides)
        result = run(config, spec.seed, settings.duration, random=settings.random)
        if result.diverged is not None:
            return {**row, "status": "diverged", "reason": one_line(result.diverged)}
        monitor = MonitorSettings(mesh_teeth=config.rotor.spline_teeth)
        series, units = window_series(result.sensor, monitor, result.warmup, config.drive.speed_rpm / 60.0)
        hop = max(round(monitor.window_s * config.sensor.sample_rate / config.sensor.block_size), 1)
        row.update(series=series, units=units, hop=hop, speed_rpm=config.drive.speed_rpm,
                   swing_m_per_min=config.drive.swing_m_per_min)
    except Exception as error:  # one bad run is recorded with its reason, as in every sweep
        row = empty_row(spec, "failed", one_line(error))
    return row


def build_baseline(request: BaselineRequest, design: Design, rows: Sequence[Row]) -> Baseline:
    """Pool the rows of each design point into a BaselinePoint (BaselineError if a point has no good run)."""
    settings = request.monitor
    points = []
    for index, params in enumerate(design.points):
        good = [r for r in rows if r["point"] == index and r["status"] == "ok"]
        bad = [r for r in rows if r["point"] == index and r["status"] != "ok"]
        if bad:
            first = bad[0]
            raise BaselineError(
                f"design point {index}: {len(bad)} of {len(bad) + len(good)} runs did not finish healthy "
                f"(seed {first['seed']}: {first['status']}, {first['reason']}); a baseline is made of healthy runs"
            )
        channels = {}
        hop = int(good[0]["hop"])  # blocks per window length: the step between independent windows
        average = max(round(request.residual_window_s / settings.window_s * hop), 1)
        for channel, unit in good[0]["units"].items():
            indicators = {
                name: levels_of([np.asarray(r["series"][channel][name]) for r in good], hop,
                                request.alert_quantile, request.trip_quantile, average)
                for name in good[0]["series"][channel]
            }
            channels[channel] = ChannelBaseline(unit, velocity_unit(unit), indicators)
        points.append(
            BaselinePoint(
                condition=request.condition,
                overrides=request.overrides,
                params=dict(params),
                speed_rpm=float(good[0]["speed_rpm"]),
                swing_m_per_min=float(good[0]["swing_m_per_min"]),
                seeds=tuple(int(r["seed"]) for r in good),
                duration_s=request.duration,
                channels=channels,
            )
        )
    return Baseline(
        window_s=settings.window_s,
        velocity_band_hz=settings.velocity_band_hz,
        band_edges_hz=tuple(settings.band_edges_hz),
        alert_quantile=request.alert_quantile,
        trip_quantile=request.trip_quantile,
        points=tuple(points),
        residual_window_s=request.residual_window_s,
    )


def compute_baseline(
    request: BaselineRequest,
    design: Design,
    map_rows: Callable[[SweepSettings, Sequence[RunSpec], Callable[[Row], None]], None],
) -> Baseline:
    """Run every (point, seed) through `map_rows` (SweepEngine.map_rows with baseline_run, or in-process)."""
    request.check()
    settings = SweepSettings(request.condition, request.overrides, request.duration, True, None, "")
    table = build_table(settings, design, request.seeds)
    rows: list[Row] = []
    map_rows(settings, table.runs, rows.append)
    rows.sort(key=lambda r: int(r["run_id"]))
    return build_baseline(request, design, rows)


def in_process(settings: SweepSettings, specs: Sequence[RunSpec], on_row: Callable[[Row], None]) -> None:
    """map_rows without a cluster: every run in this process, in order (tests, one-core machines)."""
    for spec in specs:
        on_row(baseline_run(settings, spec))


def describe(baseline: Baseline) -> list[str]:
    """One line per operating point and channel: velocity RMS alert/trip and the ISO boundaries beside."""
    lines: list[str] = []
    for p in baseline.points:
        where = ", ".join(f"{k}={v}" for k, v in p.params.items()) or p.condition
        lines.append(f"  {where}: {p.speed_rpm:g} r/min, {len(p.seeds)} seeds x {p.duration_s:g} s")
        for name, c in p.channels.items():
            lv = c.indicators["velocity_rms"]
            lines.append(
                f"    {name:16s} velocity RMS mean {lv.mean:8.3g} {c.velocity_unit}, alert "
                f"(p{100 * baseline.alert_quantile:g}) {lv.alert:8.3g}, trip (p{100 * baseline.trip_quantile:g}) "
                f"{lv.trip:8.3g}"
            )
    return lines
