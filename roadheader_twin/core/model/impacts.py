"""Intermittent impact loads on the engaged picks (option `load.impacts`, docs/model.md S-I1 to S-I5).

MODEL.md's pick loads (A-L4, A-L8) are independent chi-square(2) processes, one per pick; the head load sums
~13 engaged picks' of them and is near Gaussian, so its maximum over a 20 s record is ~4 standard deviations.
Hard-rock cutting also has events that load many picks at once: the head meeting a harder inclusion, a band or a
joint-bounded block, and the burst when such a block breaks out. S-I1 adds them as shot noise on the factors:

    g(t) = sum_k a_k s((t - t_k) / T),   s(u) = sin(pi u) on [0, 1], 0 elsewhere            (S-I4)
    Z_i/Zbar_i <- (1 + g(t)) Z_i/Zbar_i,   Y_i/Ybar_i <- (1 + g(t)) Y_i/Ybar_i   for every pick   (S-I1)

with event times t_k a Poisson process of rate lambda = `rate_hz` (S-I2) and amplitudes a_k exponential with
mean A = `amplitude` (S-I3), T = `duration_s`. Ra, Rb, Rc and M (eqs 9-12) are linear in the factors, so an
event scales the head loads of the engaged picks by 1 + g(t) along the direction the engaged sector sets; the
mean load rises by the factor 1 + lambda A T 2/pi (the half-sine's mean is 2/pi, Campbell's theorem).

S-I5, the random numbers: a generator of its own, default_rng(SeedSequence([seed, IMPACT_STREAM])), so the
chi-square draws of A-N5 / A-N5s are those of the run without impacts. The events are a thinned candidate
process, so that a calibration's common random numbers hold them in place: candidates j arrive at the fixed
rate CANDIDATE_RATE_HZ (times tau_j), each with a mark V_j ~ U(0, 1) and a unit exponential E_j, drawn as
triples in batches. Candidate j becomes event k with weight w_j = clip(1/2 + (1 - V_j / r) / FADE, 0, 1),
r = lambda / CANDIDATE_RATE_HZ, and amplitude a = A E_j w_j. With FADE -> 0 this is exact thinning (V_j < r:
a Poisson process of rate lambda, exponential amplitudes); FADE = 0.2 lets an event fade in over a 20 % change
of lambda instead of appearing at full size, so the features a calibration fits change continuously with
lambda, A and T, and no event moves when they change. The ramp is symmetric about V = r, so sum_j w_j has
the mean lambda t exactly (the mean load factor above is exact); the second moment is (1 - FADE / 6) of the
pure process's (Campbell: var g = lambda A^2 T (1 - FADE/6)). Events depend on the seed only, never on the
block sizes asked for or on the run's length, so a finite and an unbounded run share them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import ImpactsConfig, TwinConfig

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]

IMPACT_STREAM = 0x494D5043  # "IMPC": the second entropy word of the impact generator (S-I5)
DRAW_BATCH = 256  # candidates drawn at a time (triples: gap, mark, amplitude)
PULSE_MEAN = 2.0 / math.pi  # mean of the half-sine pulse over its length (S-I4)
CANDIDATE_RATE_HZ = 50.0  # 1/s, rate of the candidate process the events are thinned from (S-I5)
FADE = 0.2  # relative width in lambda over which a candidate fades in (S-I5)
MAX_RATE_HZ = CANDIDATE_RATE_HZ / (1.0 + FADE / 2.0)  # 45.5 1/s: the ramp stays inside [0, 1] (schema: 40)


@dataclass(frozen=True)
class ImpactEvents:
    """Events of a time window: start times t_k (s) and amplitudes a_k (-), in time order."""

    times: FloatArray
    amplitudes: FloatArray


def mean_load_factor(impacts: ImpactsConfig) -> float:
    """E[1 + g]: the factor by which the impacts raise the mean head loads, 1 + lambda A T 2/pi (S-I1, exact
    with the fade of S-I5)."""
    if not impacts.enabled:
        return 1.0
    return 1.0 + impacts.rate_hz * impacts.amplitude * impacts.duration_s * PULSE_MEAN


class ImpactProcess:
    """The impact events of one run and the gain 1 + g(t) they put on the pick factors (S-I1 to S-I5).

    Reading is forward only, like loads.FactorStream: events that ended before the first time asked for are
    dropped, so an unbounded run holds only the events of the current window.
    """

    def __init__(self, impacts: ImpactsConfig, seed: int) -> None:
        if impacts.rate_hz > MAX_RATE_HZ:
            raise ValueError(f"rate_hz = {impacts.rate_hz:g} exceeds {MAX_RATE_HZ:.4g} 1/s (S-I5)")
        self.rate = impacts.rate_hz
        self.amplitude = impacts.amplitude
        self.duration = impacts.duration_s
        self._ratio = impacts.rate_hz / CANDIDATE_RATE_HZ  # r of the thinning (S-I5)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, IMPACT_STREAM]))
        self._drawn_until = 0.0  # s, the last candidate's time
        self._times = np.zeros(0)  # events kept (w > 0) and not yet dropped, in time order
        self._amplitudes = np.zeros(0)
        self._dropped_until = -math.inf  # end (s) of the last pulse dropped: earlier times cannot be read

    @property
    def active(self) -> bool:
        """False when no event can carry load (rate or amplitude zero): the factors pass untouched."""
        return self.rate > 0.0 and self.amplitude > 0.0

    def _draw_until(self, t_stop: float) -> None:
        """Draw candidates until the last one lies at or after t_stop (s); keep those of weight w > 0."""
        while self._drawn_until < t_stop:
            u = self._rng.random((DRAW_BATCH, 3))
            times = self._drawn_until - np.cumsum(np.log1p(-u[:, 0])) / CANDIDATE_RATE_HZ
            self._drawn_until = float(times[-1])
            weight = np.clip(0.5 + (1.0 - u[:, 1] / self._ratio) / FADE, 0.0, 1.0)
            kept = weight > 0.0
            amplitudes = -self.amplitude * np.log1p(-u[kept, 2]) * weight[kept]
            self._times = np.concatenate([self._times, times[kept]])
            self._amplitudes = np.concatenate([self._amplitudes, amplitudes])

    def events(self, t_first: float, t_stop: float) -> ImpactEvents:
        """The events whose pulse overlaps [t_first, t_stop) s (ValueError for times already dropped)."""
        if not self.active:
            return ImpactEvents(np.zeros(0), np.zeros(0))
        self._draw_until(t_stop)
        if t_first < self._dropped_until:
            raise ValueError(f"impact events ending before t = {self._dropped_until:g} s were dropped")
        first = int(np.searchsorted(self._times + self.duration, t_first, side="left"))
        if first > 0:  # forward only: pulses that ended before t_first are no longer needed
            self._dropped_until = float(self._times[first - 1] + self.duration)
            self._times, self._amplitudes = self._times[first:], self._amplitudes[first:]
        stop = int(np.searchsorted(self._times, t_stop, side="left"))
        return ImpactEvents(self._times[:stop], self._amplitudes[:stop])

    def gain(self, times: FloatArray) -> FloatArray:
        """1 + g(t) at increasing times (s), from the events overlapping them (S-I1, S-I4)."""
        out = np.ones(times.shape[0])
        if not times.size:
            return out
        window = self.events(float(times[0]), float(times[-1]) + 1e-12)
        for start, amplitude in zip(window.times, window.amplitudes, strict=True):
            lo = int(np.searchsorted(times, start, side="left"))
            hi = int(np.searchsorted(times, start + self.duration, side="right"))
            if hi > lo:
                out[lo:hi] += amplitude * np.sin(math.pi * (times[lo:hi] - start) / self.duration)
        return out


class PickImpacts:
    """The impact option of a run as the load generator applies it: off returns the factors untouched."""

    def __init__(self, config: TwinConfig, seed: int, random: bool = True) -> None:
        """random=False (a run driven by the mean pick loads) has no impacts either."""
        impacts = config.load.impacts
        self.period = config.load.dt
        self.process = ImpactProcess(impacts, seed) if impacts.enabled and random else None

    @property
    def active(self) -> bool:
        """True if the option is on and its events carry load."""
        return self.process is not None and self.process.active

    def apply(self, first_index: int, z: Float32Array, y: Float32Array) -> tuple[Float32Array, Float32Array]:
        """The factors of load samples first_index.. times the gain 1 + g(n load.dt) (S-I1), as float32 (A-N4).

        Off (or no event in the window) returns the inputs themselves: the default run stays bit-identical.
        The inputs are never modified (they may be views of the run's factors)."""
        if self.process is None or not self.process.active or not z.shape[0]:
            return z, y
        times = np.asarray((first_index + np.arange(z.shape[0])) * self.period, dtype=np.float64)
        gain = self.process.gain(times)
        if np.all(gain == 1.0):
            return z, y
        column = gain[:, None]
        return (z * column).astype(np.float32), (y * column).astype(np.float32)
