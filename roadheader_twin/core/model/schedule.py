"""The operating point over a run: changes (steps and ramps) at load samples, evaluated per load sample (S-O5).

A change starts at load sample n0 (a block boundary when it is requested live, the scenario's time rounded
to the load step otherwise) and moves speed, swing and f linearly from the point in force at n0 to its
target over `ramp_samples` samples (0: a step at n0; between samples n0 - 1 and n0 the speed then moves
within one load step, 0.25 ms). A later change replaces what is left of an earlier ramp.

The head angle is Theta(t) = int w dt: Theta_0 = 0, Theta_{n+1} = Theta_n + (w_n + w_{n+1}) dt_L / 2 (exact
for w linear between samples), accumulated in sample order from sample 0, so every consumer - the load
generator, the rotor, offline or in a node - gets the same numbers whatever its block sizes.

The random factors' statistics (alpha, V_Z, V_Y) change by regime (S-O5b): the condition's factors hold up
to the first change; from each change - and every REGIME_SAMPLES samples along a ramp, and at its end - the
factors are a new draw with the statistics of the point at the regime's first sample (model.loads). Before
the first change a run is the fixed-point run bit for bit. No ROS here.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.operating import OperatingPoint, PointLoads, point_loads

FloatArray = npt.NDArray[np.float64]

REGIME_SAMPLES = 400  # load samples per factor regime along a ramp (0.1 s, one load block)
MAX_RAMP_S = 3600.0  # s, the longest ramp accepted


@dataclass(frozen=True)
class Change:
    """One operating-point change: from `start` (the point at first_index) to `target` over ramp_samples."""

    first_index: int
    ramp_samples: int
    start: OperatingPoint
    target: OperatingPoint
    source: str = "scenario"
    request_id: int = 0

    def point_at(self, n: int) -> OperatingPoint:
        """The point at load sample n >= first_index."""
        if n >= self.first_index + self.ramp_samples:
            return self.target
        u = (n - self.first_index) / self.ramp_samples
        s, e = self.start, self.target
        return OperatingPoint(
            s.speed_rpm + (e.speed_rpm - s.speed_rpm) * u,
            s.swing_m_per_min + (e.swing_m_per_min - s.swing_m_per_min) * u,
            s.rock_f + (e.rock_f - s.rock_f) * u,
        )


@dataclass(frozen=True)
class OperatingRequest:
    """A request to change the point (a topic message, a parameter set): NaN keeps a value."""

    speed_rpm: float = math.nan
    swing_m_per_min: float = math.nan
    rock_f: float = math.nan
    ramp_s: float = 0.0
    source: str = "topic"
    request_id: int = 0


class OperatingWindow(NamedTuple):
    """Per load sample first .. stop-1 of a run whose point varies: what the kernel and the projection read."""

    omega: FloatArray  # rad/s
    theta: FloatArray  # rad, Theta at the sample (S-O5)
    loads: PointLoads


class ScheduleError(ValueError):
    """A change the model cannot run; the message is the reason."""


class OperatingSchedule:
    """The operating point of one run at every load sample (the condition's point until the first change)."""

    def __init__(self, config: TwinConfig, cosine_radius_sum: float, mean_radius: float) -> None:
        self.config = config
        self.dt_load = config.load.dt
        self.start = OperatingPoint.from_config(config)
        self.changes: list[Change] = []
        self._geometry = (cosine_radius_sum, mean_radius)
        self._theta_first = 0  # Theta of samples _theta_first .. is cached in _theta
        self._theta = np.zeros(1)

    @property
    def first_change(self) -> int | None:
        """Load sample of the first change, None for a fixed-point run."""
        return self.changes[0].first_index if self.changes else None

    def varies_by(self, last_sample: int) -> bool:
        """True if the point may differ from the condition's at some sample <= last_sample."""
        return bool(self.changes) and last_sample >= self.changes[0].first_index

    def point_at(self, n: int) -> OperatingPoint:
        """The operating point at load sample n."""
        k = bisect.bisect_right([c.first_index for c in self.changes], n) - 1
        return self.start if k < 0 else self.changes[k].point_at(n)

    def add(
        self, first_index: int, target: OperatingPoint, ramp_s: float, source: str = "scenario", request_id: int = 0
    ) -> Change:
        """Append a change at load sample first_index (not before the last change); ScheduleError if refused."""
        reason = target.refusal()
        if reason is None and not (math.isfinite(ramp_s) and 0.0 <= ramp_s <= MAX_RAMP_S):
            reason = f"ramp_s = {ramp_s:g}: expected 0 to {MAX_RAMP_S:g} s"
        if reason is None and first_index < 1:
            reason = f"load sample {first_index}: the run starts at the condition's point (sample 0)"
        if reason is None and self.changes and first_index < self.changes[-1].first_index:
            reason = f"load sample {first_index}: before the last change (sample {self.changes[-1].first_index})"
        if reason is None and first_index < self._theta_first + self._theta.shape[0] - 1 and first_index > 0:
            reason = f"load sample {first_index}: already computed (the point can change from sample " \
                     f"{self._theta_first + self._theta.shape[0] - 1} on)"
        if reason is not None:
            raise ScheduleError(reason)
        change = Change(first_index, round(ramp_s / self.dt_load), self.point_at(first_index), target, source,
                        request_id)
        self.changes.append(change)
        return change

    def request(self, first_index: int, request: OperatingRequest) -> Change:
        """A request (NaN: keep a value) as a change at load sample first_index; ScheduleError if refused."""
        held = self.changes[-1].target if self.changes else self.start
        target = held.with_values(request.speed_rpm, request.swing_m_per_min, request.rock_f)
        ramp = 0.0 if math.isnan(request.ramp_s) else request.ramp_s
        return self.add(first_index, target, ramp, request.source, request.request_id)

    def points(self, first: int, stop: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """speed_rpm, swing_m_per_min, rock_f of samples first .. stop-1."""
        n = np.arange(first, stop)
        speed = np.full(n.shape, self.start.speed_rpm)
        swing = np.full(n.shape, self.start.swing_m_per_min)
        rock = np.full(n.shape, self.start.rock_f)
        for k, change in enumerate(self.changes):
            end = self.changes[k + 1].first_index if k + 1 < len(self.changes) else stop
            mask = (n >= change.first_index) & (n < end)
            if not mask.any():
                continue
            if change.ramp_samples > 0:
                u = np.minimum((n[mask] - change.first_index) / change.ramp_samples, 1.0)
            else:
                u = np.ones(int(mask.sum()))
            s, e = change.start, change.target
            speed[mask] = np.where(u >= 1.0, e.speed_rpm, s.speed_rpm + (e.speed_rpm - s.speed_rpm) * u)
            swing[mask] = np.where(u >= 1.0, e.swing_m_per_min,
                                   s.swing_m_per_min + (e.swing_m_per_min - s.swing_m_per_min) * u)
            rock[mask] = np.where(u >= 1.0, e.rock_f, s.rock_f + (e.rock_f - s.rock_f) * u)
        return speed, swing, rock

    def loads(self, first: int, stop: int) -> PointLoads:
        """The load quantities (S-O4) of samples first .. stop-1."""
        return point_loads(self.config, *self.points(first, stop), *self._geometry)

    def theta(self, first: int, stop: int) -> FloatArray:
        """Theta (rad) of samples first .. stop-1 (forward: earlier samples are recomputed from sample 0)."""
        if first < self._theta_first:
            self._theta_first, self._theta = 0, np.zeros(1)
        end = self._theta_first + self._theta.shape[0]  # first sample not cached
        if stop > end:
            omega = point_loads_omega(*self.points(end - 1, stop))
            increments = 0.5 * (omega[:-1] + omega[1:]) * self.dt_load
            extended = np.add.accumulate(np.concatenate([self._theta[-1:], increments]))  # in sample order
            self._theta = np.concatenate([self._theta, extended[1:]])
        keep = max(first - self._theta_first, 0)
        if keep > 4 * REGIME_SAMPLES:  # drop what no consumer asks for any more (consumers read forward)
            self._theta = self._theta[keep:]
            self._theta_first += keep
        return self._theta[first - self._theta_first : stop - self._theta_first].copy()

    def window(self, first: int, stop: int) -> OperatingWindow:
        """Everything the kernel reads per load sample first .. stop-1."""
        loads = self.loads(first, stop)
        return OperatingWindow(loads.omega, self.theta(first, stop), loads)

    def regime_starts(self) -> list[int]:
        """First samples of the factor regimes after the condition's (S-O5b), ascending."""
        starts: list[int] = []
        for k, change in enumerate(self.changes):
            end = self.changes[k + 1].first_index if k + 1 < len(self.changes) else None
            ramp_end = change.first_index + change.ramp_samples
            marks = [*range(change.first_index, ramp_end, REGIME_SAMPLES), ramp_end]
            starts += [m for m in marks if end is None or m < end]
        return sorted(set(starts))


def point_loads_omega(speed_rpm: FloatArray, _swing: FloatArray, _rock: FloatArray) -> FloatArray:
    """w (rad/s) of speeds in r/min, as layout.kinematics computes it (E-T5)."""
    f_r: FloatArray = np.asarray(speed_rpm, dtype=np.float64) / 60.0
    return 2.0 * math.pi * f_r


def sample_of_time(config: TwinConfig, t_analysed: float) -> int:
    """The load sample of analysed time t (s after the warm-up), rounded to the load step."""
    return max(round((t_analysed + config.integrator.warmup) / config.load.dt), 0)
