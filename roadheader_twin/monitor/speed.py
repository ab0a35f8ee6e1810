"""The head speed over sim time from the applied operating points (no ROS).

The twin's nodes announce every operating point they apply on `operating_point/applied`
(roadheader_twin_msgs/OperatingPoint: header.stamp the sim time from which it holds, speed_rpm the set point,
ramp_s the ramp time from the speed then in force; docs/sync.md). `SpeedTrack` replays them: the speed is the
last event's, ramping linearly from the speed in force at its stamp over its ramp_s. The monitor uses it as
the nominal speed of the RotorState tachometer (A-T1: phi_h is a perturbation of omega t) and, without
RotorState, as the speed of its order lines and order map.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass


@dataclass(frozen=True)
class SpeedEvent:
    """From t_s (s of sim time) the speed goes from start_rpm to target_rpm over ramp_s (0: a step)."""

    t_s: float
    start_rpm: float
    target_rpm: float
    ramp_s: float

    def at(self, t_s: float) -> float:
        """The speed in r/min at t_s >= self.t_s."""
        if self.ramp_s > 0 and t_s < self.t_s + self.ramp_s:
            return self.start_rpm + (self.target_rpm - self.start_rpm) * (t_s - self.t_s) / self.ramp_s
        return self.target_rpm


class SpeedTrack:
    """Head speed in r/min as a function of sim time (see the module docstring)."""

    def __init__(self, initial_rpm: float) -> None:
        self.initial_rpm = initial_rpm
        self.events: list[SpeedEvent] = []

    def apply(self, t_s: float, target_rpm: float, ramp_s: float = 0.0) -> None:
        """An applied operating point. An event at or before the last one (a replay that restarted) drops the
        events from there on."""
        cut = bisect.bisect_left([e.t_s for e in self.events], t_s)
        del self.events[cut:]
        self.events.append(SpeedEvent(t_s, self.at(t_s), target_rpm, max(ramp_s, 0.0)))

    def at(self, t_s: float) -> float:
        """The speed in r/min at sim time t_s (the initial speed before the first event)."""
        k = bisect.bisect_right([e.t_s for e in self.events], t_s)
        return self.events[k - 1].at(t_s) if k else self.initial_rpm
