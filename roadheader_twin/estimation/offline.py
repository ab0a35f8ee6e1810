"""Offline estimation of a whole record: measured channels in, head loads, bearing forces and life out.

`estimate_record(config, channels, ...)` builds the linear model of `config` (statespace), tunes the filter from
the twin's own load model and the channels' noise (X-K6, X-K7), smooths the record (kalman) and returns an
Estimate; `validation(estimate, truth)` compares it with the true loads of a twin run in the 0.5-50 Hz band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.channels import Channel, SensorChannel, sensor_channels
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.errors import ArgumentError
from roadheader_twin.estimation.defaults import NOISE_FRACTION
from roadheader_twin.estimation.kalman import SteadyFilter, Tuning, smooth_record, steady_filter
from roadheader_twin.estimation.life import BearingLife, bearing_lives, dynamic_load_rating
from roadheader_twin.estimation.statespace import LinearModel, build_linear_model

FloatArray = npt.NDArray[np.float64]

PRIOR_SECONDS = 4.0  # s of the twin's load model the force prior is taken from (X-K6)
VALIDATION_BAND = (0.5, 50.0)  # Hz
SETTLE_S = 1.0  # s left out of the validation at each end: the filter's start and the smoother's end


@dataclass(frozen=True)
class Estimate:
    """The estimated head loads and bearing forces of a record, each with its standard deviation."""

    t: FloatArray = field(repr=False)  # (n,) s
    force: FloatArray = field(repr=False)  # (n, 3) Fx (N), Fy (N), M (N*m)
    force_std: FloatArray = field(repr=False)  # (n, 3)
    bearing_force: FloatArray = field(repr=False)  # (n, 4) Fx1, Fy1, Fx2, Fy2 in N
    bearing_force_std: FloatArray = field(repr=False)  # (n, 4)
    channels: tuple[str, ...]
    life: tuple[BearingLife, ...]
    speed_rpm: float  # the head speed the life figures are for


def force_prior(config: TwinConfig, sample_rate: float, seed: int = 0) -> tuple[FloatArray, FloatArray, float]:
    """(broadband std (3,), narrow-band std (3,), line frequency in Hz) of the head loads of the twin's own
    load model (X-K6): PRIOR_SECONDS of random loads; the line at helices x f_r takes the variance within
    +-0.2 Hz of it, the rest is broadband."""
    generator = LoadGenerator(config, seed, PRIOR_SECONDS, random=True)
    parts = []
    while not generator.finished:
        block = generator.next_block(4000)
        parts.append(np.column_stack([block.rb, block.ra, block.m]))
    loads = np.concatenate(parts)
    period = generator_period(config)
    loads = loads - loads.mean(axis=0)
    spectrum = np.abs(np.fft.rfft(loads, axis=0)) ** 2
    freqs = np.fft.rfftfreq(loads.shape[0], period)
    line = config.head.helices * config.drive.speed_rpm / 60.0
    near = np.abs(freqs - line) <= 0.2
    below = freqs <= min(sample_rate / 2.0, 1.0 / (2.0 * period))
    total = spectrum[below].sum(axis=0)
    fraction = spectrum[near].sum(axis=0) / np.maximum(total, 1e-300)
    std = loads.std(axis=0)
    return std * np.sqrt(1.0 - fraction), std * np.sqrt(fraction), line


def generator_period(config: TwinConfig) -> float:
    """The load step in s (A-N2)."""
    return float(config.load.dt)


def select_channels(config: TwinConfig, measured: list[Channel], names: tuple[str, ...],
                    mapping: dict[str, str]) -> tuple[tuple[SensorChannel, ...], FloatArray, float, float]:
    """(model channels, data (n, n_out), sample rate, start time) of the named channels; `mapping` names the
    measured channel of a model channel (--map MODEL=MEASURED). One ArgumentError line for what is missing."""
    model_channels = {c.name: c for c in sensor_channels(config)}
    by_name = {c.name: c for c in measured}
    chosen: list[SensorChannel] = []
    data: list[Channel] = []
    for name in names:
        if name not in model_channels:
            known = ", ".join(model_channels) or "none"
            raise ArgumentError(f"--channels {name}: not a sensor point of the model's configuration ({known}; "
                                "the shell channels need shell.enabled=true)")
        source = mapping.get(name, name)
        if source not in by_name:
            raise ArgumentError(f"--channels {name}: the record has no channel {source!r} "
                                f"({', '.join(by_name)}; pair them with --map {name}=MEASURED)")
        chosen.append(model_channels[name])
        data.append(by_name[source])
    rates = {c.sample_rate for c in data}
    if len(rates) != 1:
        raise ArgumentError(f"--channels: the channels have different sample rates ({sorted(rates)} Hz)")
    n = min(len(c.data) for c in data)
    if n < 64:
        raise ArgumentError(f"--channels: only {n} samples to estimate from (at least 64)")
    return tuple(chosen), np.column_stack([c.data[:n] for c in data]), rates.pop(), data[0].start_time


def default_tuning(config: TwinConfig, y: FloatArray, sample_rate: float,
                   noise_fraction: float = NOISE_FRACTION,
                   prior: tuple[FloatArray, FloatArray, float] | None = None) -> Tuning:
    """The filter's covariances: the force prior of the load model (X-K6; `prior`: force_prior's result
    computed beforehand), and per channel a noise std of noise_fraction of its RMS or the configured sensor
    noise, whichever is larger (X-K7)."""
    broadband, line_std, line_hz = prior if prior is not None else force_prior(config, sample_rate)
    sensor_sigma = config.sensor.noise_density * math.sqrt(sample_rate / 2.0)
    rms = np.sqrt(np.mean((y - y.mean(axis=0)) ** 2, axis=0))
    noise = np.maximum(noise_fraction * rms, max(sensor_sigma, 1e-9))
    return Tuning(broadband_std=broadband, noise_std=noise, harmonic_hz=line_hz, harmonic_std=line_std)


@dataclass(frozen=True)
class Prepared:
    """The linear model and the solved filter of one configuration and channel set."""

    model: LinearModel
    steady: SteadyFilter
    tuning: Tuning


def prepare(config: TwinConfig, channels: tuple[SensorChannel, ...], sample_rate: float, tuning: Tuning) -> Prepared:
    """Build the linear model (X-M*) and solve the filter (X-K3, X-K4)."""
    model = build_linear_model(build_rotor(config), channels, sample_rate)
    return Prepared(model, steady_filter(model, tuning), tuning)


def estimate_states(prepared: Prepared, y: FloatArray, t: FloatArray, config: TwinConfig,
                    channels: tuple[str, ...]) -> Estimate:
    """Smooth the record y (n, n_out) and turn the states into loads, bearing forces and life."""
    model, steady = prepared.model, prepared.steady
    states = smooth_record(steady, y - y.mean(axis=0))
    force = steady.forces(states) + model.mean_load
    force_cov = steady.force_covariance(steady.p_smooth)
    n_x = steady.n_x
    bearing = states[:, :n_x] @ model.bearing_map.T + model.mean_bearing_force()
    bearing_cov = model.bearing_map @ steady.p_smooth[:n_x, :n_x] @ model.bearing_map.T
    n = y.shape[0]
    ratings = (dynamic_load_rating(config.bearings.b1), dynamic_load_rating(config.bearings.b2))
    settled = settled_slice(n, 1.0 / model.dt)  # the filter's start-up would count as load (X-L3)
    life = bearing_lives(bearing[settled], ratings, config.drive.speed_rpm, n * model.dt)
    force_std = np.sqrt(np.maximum(np.diag(force_cov), 0.0))
    return Estimate(
        t=t, force=force, force_std=np.tile(force_std, (n, 1)), bearing_force=bearing,
        bearing_force_std=np.tile(np.sqrt(np.maximum(np.diag(bearing_cov), 0.0)), (n, 1)),
        channels=channels, life=life, speed_rpm=config.drive.speed_rpm,
    )


def settled_slice(n: int, sample_rate: float) -> slice:
    """The samples after the filter's start-up (SETTLE_S, in records longer than 2 SETTLE_S) and before the
    smoother's end (SETTLE_S, in records longer than 4 SETTLE_S)."""
    edge = int(SETTLE_S * sample_rate)
    return slice(edge if n > 2 * edge else 0, n - edge if n > 4 * edge else n)


def band(x: FloatArray, sample_rate: float, low: float, high: float) -> FloatArray:
    """x (n, m) restricted to [low, high] Hz by its FFT (a brick-wall band, mean removed)."""
    spectrum = np.fft.rfft(x - x.mean(axis=0), axis=0)
    freqs = np.fft.rfftfreq(x.shape[0], 1.0 / sample_rate)
    spectrum[(freqs < low) | (freqs > high)] = 0.0
    return np.asarray(np.fft.irfft(spectrum, x.shape[0], axis=0), dtype=np.float64)


def validation(estimate: Estimate, true_force: FloatArray, true_bearing: FloatArray,
               sample_rate: float) -> dict[str, Any]:
    """Estimate against truth: per load component the 0.5-50 Hz correlation and RMS error relative to the
    true band RMS; per bearing-force component the RMS ratio - 1 (total force) and the band correlation; the
    L10 consumption from the estimated forces against the one from the true forces."""
    low, high = VALIDATION_BAND
    keep = settled_slice(len(estimate.t), sample_rate)
    est, true = band(estimate.force[keep], sample_rate, low, high), band(true_force[keep], sample_rate, low, high)
    out: dict[str, Any] = {"band_hz": [low, high], "settle_s": (keep.start or 0) / sample_rate, "force": {},
                           "bearing_force": {}, "life": {}}
    for j, name in enumerate(("Fx", "Fy", "M")):
        true_rms = float(np.sqrt(np.mean(true[:, j] ** 2)))
        err = float(np.sqrt(np.mean((est[:, j] - true[:, j]) ** 2)))
        corr = float(np.corrcoef(est[:, j], true[:, j])[0, 1]) if est[:, j].std() > 0 else 0.0
        out["force"][name] = {"correlation": corr, "rms_error_ratio": err / true_rms if true_rms > 0 else math.nan}
    est_bearing, true_bearing = estimate.bearing_force[keep], true_bearing[keep]
    est_b, true_b = band(est_bearing, sample_rate, low, high), band(true_bearing, sample_rate, low, high)
    for j, name in enumerate(("Fx1", "Fy1", "Fx2", "Fy2")):
        ratio = float(np.sqrt(np.mean(est_bearing[:, j] ** 2)) / np.sqrt(np.mean(true_bearing[:, j] ** 2)))
        corr = float(np.corrcoef(est_b[:, j], true_b[:, j])[0, 1])
        out["bearing_force"][name] = {"rms_ratio_minus_1": ratio - 1.0, "band_correlation": corr}
    ratings = (estimate.life[0].rating_n, estimate.life[1].rating_n)
    duration = true_bearing.shape[0] / sample_rate
    mine_life = bearing_lives(est_bearing, ratings, estimate.speed_rpm, duration)
    truth_life = bearing_lives(true_bearing, ratings, estimate.speed_rpm, duration)
    for mine, theirs in zip(mine_life, truth_life, strict=True):
        out["life"][mine.name] = {"damage_estimated": mine.damage, "damage_true": theirs.damage,
                                  "ratio_minus_1": mine.damage / theirs.damage - 1.0}
    return out

