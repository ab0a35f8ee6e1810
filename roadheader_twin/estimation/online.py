"""The estimator over a stream of SensorBlocks (the load_estimator node's core; no ROS).

The linear model and the force prior (X-K6) are built when the estimator is made, and the filter loops
compiled (or loaded from numba's cache); the filter is tuned on the first `tune_s` seconds of the stream (per
channel the noise std, X-K7, one Riccati solution), which are then estimated as well. Each block is filtered and a
fixed lag of `lag` samples smoothed (X-K5): the estimates of a block come out `lag` samples after they were
measured. A gap in first_index (a lost block on a best-effort topic) restarts the filter from its prior and is
counted. Bearing life accumulates over everything estimated (X-L3..X-L5), on top of the damage of the
estimators before it (a rebuild at an operating-point change). RockTracker turns the estimates into the rock
strength window by window (X-R6..X-R8).
"""

from __future__ import annotations

from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.core.channels import SensorChannel, sensor_channels
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.errors import ConfigError
from roadheader_twin.estimation.defaults import NOISE_FRACTION
from roadheader_twin.estimation.kalman import Estimator, SteadyFilter, steady_filter, warm_up_kernels
from roadheader_twin.estimation.life import (
    BEARING_NAMES,
    LIFE_EXPONENT,
    BearingLife,
    dynamic_load_rating,
    life_at,
)
from roadheader_twin.estimation.offline import SETTLE_S, default_tuning, force_prior
from roadheader_twin.estimation.rock import RockEstimator, band_features
from roadheader_twin.estimation.rock_scenario import WALK_PER_S, WINDOW_S, PointTable, nearest_table
from roadheader_twin.estimation.statespace import LinearModel, build_linear_model

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class EstimateBlock:
    """Estimates of consecutive samples from first_index on, at the sensor rate."""

    first_index: int
    sample_rate: float
    force: FloatArray = field(repr=False)  # (n, 3) Fx, Fy (N), M (N*m)
    force_std: FloatArray = field(repr=False)  # (3,)
    force_covariance: FloatArray = field(repr=False)  # (3, 3)
    bearing_force: FloatArray = field(repr=False)  # (n, 4)
    bearing_force_std: FloatArray = field(repr=False)  # (4,)

    def __len__(self) -> int:
        return int(self.force.shape[0])


def model_channels(config: TwinConfig, names: tuple[str, ...]) -> tuple[SensorChannel, ...]:
    """The configuration's sensor points of `names`, in that order; ConfigError naming a missing one."""
    known = {c.name: c for c in sensor_channels(config)}
    missing = [n for n in names if n not in known]
    if missing or not names:
        raise ConfigError(f"channels {', '.join(missing) or '(none)'}: not sensor points of the configuration "
                          f"({', '.join(known)}; the shell channels need shell.enabled=true)")
    return tuple(known[n] for n in names)


class OnlineEstimator:
    """SensorBlocks in, EstimateBlocks out (see the module docstring)."""

    def __init__(self, config: TwinConfig, names: tuple[str, ...], sample_rate: float, lag: int = 256,
                 tune_s: float = 1.0, noise_fraction: float = NOISE_FRACTION, background: bool = False,
                 prior_damage: tuple[float, float] = (0.0, 0.0)) -> None:
        """background: solve the tuning in a worker thread while blocks are buffered (the node: a stall there
        would drop blocks of a best-effort stream); False: in feed(), deterministic block boundaries.
        prior_damage: the Miner damage of each bearing before this estimator (X-L5)."""
        self.prior_damage = prior_damage
        self.config = config
        self.names = names
        self.sample_rate = sample_rate
        self.lag = lag
        self.noise_fraction = noise_fraction
        self.model: LinearModel = build_linear_model(build_rotor(config), model_channels(config, names), sample_rate)
        self.prior = force_prior(config, sample_rate)  # the slow part of the tuning (~1-2 s), before the stream
        warm_up_kernels()
        self.tune_samples = max(int(tune_s * sample_rate), 64)
        self.steady: SteadyFilter | None = None
        self._estimator: Estimator | None = None
        self._buffer: list[FloatArray] = []
        self.background = background
        self._pool = ThreadPoolExecutor(max_workers=1) if background else None
        self._pending: Future[SteadyFilter] | None = None
        self._next_in = -1  # first_index expected next
        self._next_out = 0  # first_index of the next estimate
        self._offset = np.zeros(len(names))
        self.lost_samples = 0
        self.restarts = 0
        self.ratings = (dynamic_load_rating(config.bearings.b1), dynamic_load_rating(config.bearings.b2))
        self._life_sum = np.zeros(2)  # sum of P^p per bearing, over the settled samples
        self._life_samples = 0
        self._life_from = 0  # first sample index counted in the life: 1 s after each (re)start
        self.estimated_samples = 0

    def _rows(self, block: SensorBlock) -> FloatArray:
        index = [c.name for c in block.channels]
        missing = [n for n in self.names if n not in index]
        if missing:
            raise ConfigError(f"the acceleration stream has no channel {', '.join(missing)} ({', '.join(index)})")
        return np.column_stack([block.data[index.index(n)] for n in self.names])

    def _solve(self, first: FloatArray) -> SteadyFilter:
        """The filter tuned on the first samples (X-K7): one Riccati and one Lyapunov solution."""
        tuning = default_tuning(self.config, first, self.sample_rate, self.noise_fraction, self.prior)
        return steady_filter(self.model, tuning)

    def _start_filter(self, steady: SteadyFilter) -> list[EstimateBlock]:
        """Take the solved filter and estimate the buffered samples."""
        self.steady = steady
        self._pending = None
        self._estimator = Estimator(steady, self.lag)
        if not self._buffer:
            return []
        y = np.concatenate(self._buffer)
        self._buffer = []
        states = self._estimator.feed(y - self._offset)
        return [self._block(states)] if len(states) else []

    def feed(self, block: SensorBlock) -> list[EstimateBlock]:
        """Estimate a block; returns the estimates that became available (empty while tuning)."""
        if len(block) == 0:
            return []
        y = self._rows(block)
        out: list[EstimateBlock] = []
        if self._next_in >= 0 and block.first_index != self._next_in:  # a lost block: restart the filter
            self.lost_samples += max(block.first_index - self._next_in, 0)
            self.restarts += 1
            if self._pending is not None:
                out.extend(self._start_filter(self._pending.result()))
            out.extend(self.flush())
            self._buffer = []
            self._estimator = Estimator(self.steady, self.lag) if self.steady is not None else None
            self._next_out = block.first_index
            self._life_from = block.first_index + int(SETTLE_S * self.sample_rate)
        if self._next_in < 0:
            self._next_out = block.first_index
            self._life_from = block.first_index + int(SETTLE_S * self.sample_rate)
        self._next_in = block.first_index + len(block)
        if self.steady is None:
            self._buffer.append(y)
            if self._pending is None:
                if sum(len(b) for b in self._buffer) < self.tune_samples:
                    return out
                first = np.concatenate(self._buffer)
                self._offset = first.mean(axis=0)
                if self._pool is None:
                    return out + self._start_filter(self._solve(first))
                self._pending = self._pool.submit(self._solve, first)  # LAPACK releases the GIL: blocks keep coming
                return out
            if not self._pending.done():
                return out
            return out + self._start_filter(self._pending.result())
        assert self._estimator is not None
        states = self._estimator.feed(y - self._offset)
        if len(states):
            out.append(self._block(states))
        return out

    def flush(self) -> list[EstimateBlock]:
        """Smooth and return everything still held (end of the stream)."""
        if self._pending is not None:
            out = self._start_filter(self._pending.result())
            return out + self.flush()
        if self._estimator is None:
            if self._buffer and self._next_in >= 0:  # a stream shorter than the tuning: tune on what there is
                first = np.concatenate(self._buffer)
                self._offset = first.mean(axis=0)
                return self._start_filter(self._solve(first)) + self.flush()
            return []
        states = self._estimator.finish()
        return [self._block(states)] if len(states) else []

    def _block(self, states: FloatArray) -> EstimateBlock:
        assert self.steady is not None
        steady, model = self.steady, self.model
        force = steady.forces(states) + model.mean_load
        p = steady.p_smooth if self.lag > 0 else steady.p_filt  # the fixed lag: ~ the smoothed covariance
        cov = steady.force_covariance(p)
        n_x = steady.n_x
        bearing = states[:, :n_x] @ model.bearing_map.T + model.mean_bearing_force()
        bearing_cov = model.bearing_map @ p[:n_x, :n_x] @ model.bearing_map.T
        settled = slice(max(self._life_from - self._next_out, 0), len(states))  # not the start-up (X-L3)
        for b in range(2):
            radial = np.hypot(bearing[settled, 2 * b], bearing[settled, 2 * b + 1])
            self._life_sum[b] += float(np.sum(radial**LIFE_EXPONENT))
        self._life_samples += max(len(states) - (settled.start or 0), 0)
        self.estimated_samples += len(states)
        block = EstimateBlock(self._next_out, self.sample_rate, force, np.sqrt(np.maximum(np.diag(cov), 0.0)), cov,
                              bearing, np.sqrt(np.maximum(np.diag(bearing_cov), 0.0)))
        self._next_out += len(states)
        return block

    def life(self) -> tuple[BearingLife, ...]:
        """Both bearings' life figures over everything estimated so far (X-L3..X-L5)."""
        n = max(self._life_samples, 1)
        duration = self.estimated_samples / self.sample_rate
        return tuple(
            life_at(name, self.ratings[b], float((self._life_sum[b] / n) ** (1.0 / LIFE_EXPONENT)),
                    self.config.drive.speed_rpm, duration, self.prior_damage[b])
            for b, name in enumerate(BEARING_NAMES)
        )


class RockTracker:
    """EstimateBlocks in, a rock-strength posterior per whole WINDOW_S window of estimates out (X-R6..X-R8).

    Windows are aligned to the estimates' sample index; the first window after a start, a restart of the
    filter (a gap in the estimates) or an operating-point change is skipped (the filter's start-up)."""

    def __init__(self, tables: list[PointTable], speed_rpm: float, swing_m_per_min: float) -> None:
        self.tables = tables
        self.estimator = RockEstimator(nearest_table(tables, speed_rpm, swing_m_per_min).table, WINDOW_S,
                                       WALK_PER_S)
        self._held: list[FloatArray] = []
        self._next = -1  # sample index expected next
        self._skip = 1  # windows still to skip
        self.updates = 0

    def change_point(self, speed_rpm: float, swing_m_per_min: float) -> None:
        """A new operating point: its table, the prior again (X-R8), the next window skipped."""
        self.estimator.use_table(nearest_table(self.tables, speed_rpm, swing_m_per_min).table)
        self.estimator.reset()
        self._held, self._skip = [], 1

    def feed(self, block: EstimateBlock) -> int:
        """Take a block's force estimates; returns the number of windows the posterior was updated with."""
        if self._next >= 0 and block.first_index != self._next:
            self._held, self._skip = [], 1
        self._next = block.first_index + len(block)
        self._held.append(block.force)
        n = int(WINDOW_S * block.sample_rate)  # as band_features
        held = np.concatenate(self._held)
        done = 0
        while held.shape[0] >= n:
            window, held = held[:n], held[n:]
            if self._skip > 0:
                self._skip -= 1
                continue
            self.estimator.update(band_features(window, block.sample_rate, WINDOW_S)[0])
            done += 1
        self._held = [held]
        self.updates += done
        return done
