"""Residuals machine - twin per paired channel, judged against the twin's own seed-to-seed scatter (no ROS).

Two monitor instances (ConditionMonitor, or the monitor node in two namespaces) give the window indicators of
the twin's and the machine's accelerations. Pairs are those of `compare --map`: TWIN=MEASURED (`head.ax=CH03`).
For every pair and baseline indicator (rms, velocity_rms, band_rms_LO_HI; monitor/baseline.py) the residual is

    r = mean_L(measured) - mean_L(expected)

the difference of the moving means over the last L = `residual_window_s` (the baseline's, 5 s) of full
windows of the machine and of the twin. It is judged against the baseline's seed-to-seed scatter of the same
moving means at the operating point nearest the head speed: WARN when |r| >= diff_alert (the alert quantile
of |A - B| over pairs of healthy seeds), ERROR when |r| >= diff_trip, with the deadband and minimum duration
of AlarmTracker (monitor/alarms.py). A pair's level is the highest of its indicators'. Nothing is judged until
both sides have L full windows; the expected side is the live twin, so a twin following the machine's
operating point moves its expectation with it.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from roadheader_twin.monitor.alarms import OK, AlarmEvent, AlarmLimits, AlarmTracker
from roadheader_twin.monitor.baseline import Baseline, BaselineError, indicator_names
from roadheader_twin.monitor.core import ChannelCondition


@dataclass(frozen=True)
class ChannelPair:
    """A twin channel and the machine channel it is compared with (compare --map TWIN=MEASURED)."""

    twin: str
    machine: str

    @property
    def name(self) -> str:
        """TWIN=MEASURED."""
        return f"{self.twin}={self.machine}"


def parse_pairs(items: Iterable[str]) -> tuple[ChannelPair, ...]:
    """TWIN=MEASURED items (e.g. head.ax=CH03); BaselineError naming a bad or repeated one."""
    pairs: list[ChannelPair] = []
    for item in items:
        twin, sep, machine = item.partition("=")
        if not sep or not twin.strip() or not machine.strip():
            raise BaselineError(f"pair {item!r}: expected TWIN=MEASURED, e.g. head.ax=head.ax")
        if any(p.twin == twin.strip() for p in pairs):
            raise BaselineError(f"pair {item!r}: {twin.strip()} is already paired")
        pairs.append(ChannelPair(twin.strip(), machine.strip()))
    return tuple(pairs)


@dataclass(frozen=True)
class IndicatorResidual:
    """One indicator of one pair: expected (twin) and measured (machine) moving means, their difference and
    the healthy band (the indicator's unit), and its level."""

    indicator: str
    expected: float
    measured: float
    residual: float
    band_alert: float
    band_trip: float
    level: int


@dataclass(frozen=True)
class PairResidual:
    """A pair's residuals at the machine window ending at `t_s` (machine sim time)."""

    pair: ChannelPair
    t_s: float
    unit: str
    indicators: tuple[IndicatorResidual, ...]
    level: int


class _Means:
    """Moving means of the last `length` values of each indicator."""

    def __init__(self, names: Sequence[str], length: int) -> None:
        self.values = {n: deque[float](maxlen=length) for n in names}
        self.length = length

    def add(self, values: dict[str, float]) -> None:
        for name, q in self.values.items():
            q.append(values[name])

    def full(self) -> bool:
        return all(len(q) == self.length for q in self.values.values())

    def mean(self, name: str) -> float:
        q = self.values[name]
        return math.fsum(q) / len(q) if q else math.nan

    def clear(self) -> None:
        for q in self.values.values():
            q.clear()


class ResidualMonitor:
    """Residuals of paired channels from the twin's and the machine's ChannelConditions (see the module doc)."""

    def __init__(self, pairs: Sequence[ChannelPair], baseline: Baseline, template: AlarmLimits | None = None) -> None:
        if not pairs:
            raise BaselineError("no channel pairs: give at least one TWIN=MEASURED")
        missing = [p.twin for p in pairs if p.twin not in baseline.points[0].channels]
        if missing:
            raise BaselineError(
                f"baseline {baseline.source or '(in memory)'} holds no channel {', '.join(missing)} "
                f"(it has {', '.join(baseline.points[0].channels)})"
            )
        self.pairs = tuple(pairs)
        self.baseline = baseline
        self.template = template or AlarmLimits(1.0, 1.0)
        self.names = indicator_names(baseline.band_edges_hz)
        blocks_per_window = 16  # updated from the first condition: one value per sensor block
        self._length = max(round(baseline.residual_window_s / baseline.window_s * blocks_per_window), 1)
        self._twin: dict[str, _Means] = {}
        self._machine: dict[str, _Means] = {}
        self._trackers = {(p.twin, n): AlarmTracker(f"{p.name} {n}", self.template) for p in pairs for n in self.names}
        self.speed_rpm = math.nan
        self.latest: dict[str, PairResidual] = {}

    def set_speed(self, speed_rpm: float) -> None:
        """The head speed in r/min that selects the baseline's operating point (NaN: the first point)."""
        self.speed_rpm = speed_rpm

    def set_blocks_per_window(self, blocks: int) -> None:
        """Conditions per window length (window_s x sample rate / block size; 16 at 2048 Hz, 128 samples)."""
        self._length = max(round(self.baseline.residual_window_s / self.baseline.window_s * blocks), 1)
        self._twin.clear()
        self._machine.clear()

    def _full_window(self, c: ChannelCondition) -> bool:
        return c.window_s >= self.baseline.window_s - 0.5 / max(c.samples, 1) * c.window_s

    def _add(self, side: dict[str, _Means], key: str, c: ChannelCondition) -> None:
        if not self._full_window(c):
            return
        means = side.setdefault(key, _Means(self.names, self._length))
        means.add(dict(zip(self.names, (c.rms, c.velocity_rms, *c.band_rms), strict=True)))

    def twin(self, c: ChannelCondition) -> None:
        """A condition of the twin (its channel names)."""
        if any(p.twin == c.channel for p in self.pairs):
            self._add(self._twin, c.channel, c)

    def machine(self, c: ChannelCondition) -> tuple[PairResidual | None, tuple[AlarmEvent, ...]]:
        """A condition of the machine: the residual of its pair (None until both sides are full) and events."""
        pair = next((p for p in self.pairs if p.machine == c.channel), None)
        if pair is None:
            return None, ()
        self._add(self._machine, pair.twin, c)
        mine, theirs = self._machine.get(pair.twin), self._twin.get(pair.twin)
        if mine is None or theirs is None or not (mine.full() and theirs.full()):
            return None, ()
        point = self.baseline.point_for(self.speed_rpm)
        channel = point.channels[pair.twin]
        out, events = [], []
        for name in self.names:
            levels = channel.indicators.get(name)
            expected, measured = theirs.mean(name), mine.mean(name)
            residual = measured - expected
            if levels is None or not 0 < levels.diff_alert <= levels.diff_trip:
                out.append(IndicatorResidual(name, expected, measured, residual, math.nan, math.nan, OK))
                continue
            tracker = self._trackers[(pair.twin, name)]
            tracker.limits = AlarmLimits(levels.diff_alert, levels.diff_trip, self.template.deadband,
                                         self.template.min_duration_s, self.template.latching)
            event = tracker.update(abs(residual), c.t_s)
            if event is not None:
                events.append(event)
            out.append(IndicatorResidual(name, expected, measured, residual, levels.diff_alert, levels.diff_trip,
                                         tracker.level))
        result = PairResidual(pair, c.t_s, c.unit, tuple(out), max(r.level for r in out))
        self.latest[pair.twin] = result
        return result, tuple(events)

    def levels(self) -> dict[str, int]:
        """Each pair's level (OK before its first judgement)."""
        return {p.name: (self.latest[p.twin].level if p.twin in self.latest else OK) for p in self.pairs}

    def reset(self) -> None:
        """Every level back to OK and the moving means emptied (a new run on either side)."""
        for tracker in self._trackers.values():
            tracker.reset()
        self._twin.clear()
        self._machine.clear()
        self.latest.clear()
