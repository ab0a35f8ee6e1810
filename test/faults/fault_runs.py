"""Helpers of the fault tests: line amplitudes of whole-revolution records, run wrappers."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.simulate import run

FloatArray = npt.NDArray[np.float64]
FAST = ["integrator.step_control=period_error"]  # 250 us: accurate below 400 Hz (docs/model.md)


def line_amplitude(x: FloatArray, period: float, frequency: float) -> complex:
    """Complex amplitude X of x(t) ~ Re(X e^{i 2 pi f t}) by a Hann-windowed DFT at exactly `frequency`.

    Exact for a line at frequency when the record holds a whole number (> 1) of its periods and the other
    lines are its harmonics; t counts from the record's first sample."""
    n = x.shape[0]
    t = np.arange(n) * period
    w = np.hanning(n + 1)[:n]
    return complex(2.0 * np.sum(w * (x - x.mean()) * np.exp(-2j * math.pi * frequency * t)) / np.sum(w))


def revolutions_record(config: TwinConfig, revolutions: int, seed: int = 1, random: bool = False
                       ) -> tuple[StateBlock, float]:
    """The rotor states of `revolutions` whole head revolutions after the warm-up; also their first time."""
    f_r = config.drive.speed_rpm / 60.0
    result = run(config, seed=seed, duration=revolutions / f_r + 0.01, random=random)
    assert result.diverged is None
    state = result.state()
    period = state.period
    first = math.ceil(config.integrator.warmup / period)
    count = round(revolutions / f_r / period)
    block = StateBlock(
        first, period, state.q[first:first + count], state.qd[first:first + count],
        state.qdd[first:first + count], state.bearing_force[first:first + count],
        state.head_load[first:first + count], state.newton_iterations[first:first + count],
    )
    return block, first * period


def config_with(*overrides: str, condition: str = "fp6", fast: bool = True) -> TwinConfig:
    """The condition's configuration with `overrides` (and the accelerated step unless fast=False)."""
    return load_config(condition, [*(FAST if fast else []), *overrides])
