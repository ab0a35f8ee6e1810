"""Synthetic channels with known content, shared by the analysis tests (no randomness without a seed)."""

from __future__ import annotations

import numpy as np

from roadheader_twin.channels import Channel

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
