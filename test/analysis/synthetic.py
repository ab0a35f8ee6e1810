"""Synthetic channels with known content, shared by the analysis tests (no randomness without a seed)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy import signal

from roadheader_twin.analysis.spectra import HANN_ENBW_BINS
from roadheader_twin.core.channels import Channel, Spectrum

FR_55RPM = 55.0 / 60.0  # E-T5: 0.9167 Hz, not the printed 0.92


def sines(
    name: str,
    parts: list[tuple[float, float]],
    *,
    fs: float = 10_000.0,
    duration: float = 20.0,
    noise_std: float = 0.0,
    seed: int = 1,
    point: str = "head",
    direction: str = "+X",
    unit: str = "m/s^2",
    start: float = 0.5,
) -> Channel:
    """Sum of A*sin(2*pi*f*t) for (A, f) in parts, plus white Gaussian noise of std `noise_std`."""
    n = round(fs * duration)
    t = np.arange(n) / fs
    x = np.zeros(n)
    for amplitude, freq in parts:
        x += amplitude * np.sin(2.0 * np.pi * freq * t)
    if noise_std:
        x += np.random.default_rng(seed).normal(0.0, noise_std, n)
    return Channel(name, point, direction, unit, fs, start, x)


def band_mean_square(spectrum: Spectrum, f_lo: float = 0.0, f_hi: float = np.inf) -> float:
    """Integral of the PSD over [f_lo, f_hi] in unit^2 (rectangle rule on the bins; Parseval check)."""
    f = spectrum.frequencies
    sel = (f >= f_lo) & (f <= f_hi)
    return float(np.sum(spectrum.values[sel]) * spectrum.resolution)


def sine_peak_density(amplitude: float, resolution_hz: float) -> float:
    """Expected Hann-Welch PSD at the bin of a bin-centred sine of `amplitude`: A^2/2 / (1.5 df)."""
    return amplitude**2 / 2.0 / (HANN_ENBW_BINS * resolution_hz)


def ringing(
    rate_hz: float,
    *,
    duration_s: float = 20.0,
    fs: float = 25_600.0,
    fn: float = 3000.0,
    zeta: float = 0.02,
    noise_std: float = 0.0,
    seed: int = 0,
    amplitude_of_time: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """x(t) = sum_n a_n h(t - t_n): unit impulses every 1/rate_hz s (rounded to the sample) through a single
    mode h(t) = exp(-sigma t) sin(omega_d t), sigma = zeta omega_n (envelope 1 at each strike), plus white
    Gaussian noise of std `noise_std`. `amplitude_of_time(t) -> a_n` modulates the strikes."""
    n = round(fs * duration_s)
    strikes = np.round(np.arange(0.0, duration_s, 1.0 / rate_hz) * fs).astype(int)
    strikes = strikes[strikes < n]
    train = np.zeros(n)
    train[strikes] = 1.0 if amplitude_of_time is None else amplitude_of_time(strikes / fs)
    sigma = zeta * 2.0 * math.pi * fn
    th = np.arange(int(16.0 / sigma * fs)) / fs
    h = np.exp(-sigma * th) * np.sin(2.0 * math.pi * fn * math.sqrt(1.0 - zeta**2) * th)
    x = signal.fftconvolve(train, h)[:n]
    if noise_std:
        x = x + np.random.default_rng(seed).normal(0.0, noise_std, n)
    return np.asarray(x)
