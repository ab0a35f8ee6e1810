"""Alarm levels from alert and trip thresholds, with a deadband and a minimum duration (sim time).

Levels are those of diagnostic_msgs/DiagnosticStatus: OK 0, WARN 1 (value >= alert), ERROR 2 (value >= trip),
STALE 3 (no data; set by the caller). A level is entered when the value reaches its threshold; it is left only
when the value falls below threshold * (1 - deadband). A new level must hold for `min_duration_s` of sim time
before it is taken (a single spike does not raise an alarm, a single dip does not clear one). With
`latching`, a level never falls by itself: `reset()` clears it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

OK, WARN, ERROR, STALE = 0, 1, 2, 3
LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}


@dataclass(frozen=True)
class AlarmLimits:
    """Thresholds (value's unit), deadband (fraction of the threshold), minimum duration (s), latching."""

    alert: float
    trip: float
    deadband: float = 0.1
    min_duration_s: float = 0.5
    latching: bool = False

    def problem(self) -> str | None:
        """Why these limits are unusable, or None."""
        if not (math.isfinite(self.trip) and 0 < self.alert <= self.trip):
            return f"expected 0 < alert <= trip, got alert {self.alert:g}, trip {self.trip:g}"
        if not 0 <= self.deadband < 1:
            return f"deadband {self.deadband:g}: expected 0 <= deadband < 1"
        if not (math.isfinite(self.min_duration_s) and self.min_duration_s >= 0):
            return f"min_duration {self.min_duration_s:g} s: expected >= 0"
        return None


@dataclass(frozen=True)
class AlarmEvent:
    """A level change: sim time (s), channel, old and new level, value that caused it."""

    t_s: float
    channel: str
    old: int
    new: int
    value: float


class AlarmTracker:
    """The level of one channel as its values arrive."""

    def __init__(self, channel: str, limits: AlarmLimits) -> None:
        self.channel = channel
        self.limits = limits
        self.level = OK
        self._pending: int | None = None
        self._pending_since = 0.0

    def candidate(self, value: float) -> int:
        """The level `value` indicates from the current level (deadband applies to the levels held)."""
        lim = self.limits
        level = OK
        for target, threshold in ((WARN, lim.alert), (ERROR, lim.trip)):
            held = target <= self.level
            if value >= threshold * ((1.0 - lim.deadband) if held else 1.0):
                level = target
        if lim.latching:
            level = max(level, self.level)
        return level

    def update(self, value: float, t_s: float) -> AlarmEvent | None:
        """Feed one value at sim time `t_s`; the event if the level changed. NaN values change nothing."""
        if math.isnan(value):
            return None
        wanted = self.candidate(value)
        if wanted == self.level:
            self._pending = None
            return None
        if wanted != self._pending:
            self._pending, self._pending_since = wanted, t_s
        if t_s - self._pending_since + 1e-12 < self.limits.min_duration_s:
            return None
        event = AlarmEvent(t_s, self.channel, self.level, wanted, value)
        self.level, self._pending = wanted, None
        return event

    def reset(self) -> None:
        """Back to OK (a latched level too); the next value is judged afresh."""
        self.level, self._pending = OK, None
