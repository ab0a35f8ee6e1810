"""Phase portraits and once-per-revolution Poincaré sections (paper Figs 5-6)."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import FR_55RPM

from roadheader_twin.analysis.poincare import phase_section, section_times
from roadheader_twin.core.channels import Channel


def _state(freq: float, fs: float = 10_000.0, duration: float = 20.0) -> tuple[Channel, Channel]:
    t = np.arange(round(fs * duration)) / fs
    w = 2 * np.pi * freq
    x = Channel("head.x", "head", "+X", "m", fs, 0.5, 1e-4 * np.sin(w * t))
    v = Channel("head.vx", "head", "+X", "m/s", fs, 0.5, 1e-4 * w * np.cos(w * t))
    return x, v


def test_sine_at_rotation_frequency_gives_a_single_point() -> None:
    x, v = _state(FR_55RPM)
    sec = phase_section(x, v, FR_55RPM)
    last = x.duration - 1.0 / x.sample_rate  # time of the last sample after start
    assert sec.tk.size == int(np.floor(last * FR_55RPM)) + 1 == 19
    # linear interpolation error (w dt)^2 / 8 ~ 4e-8 of the range: spread well below 1e-6
    assert sec.spread() < 1e-6


def test_differentiated_velocity_also_gives_a_single_point() -> None:
    x, _ = _state(FR_55RPM)
    assert phase_section(x, None, FR_55RPM).spread() < 1e-6


def test_incommensurate_motion_spreads_over_the_portrait() -> None:
    x, v = _state(FR_55RPM * np.sqrt(2.0))
    assert phase_section(x, v, FR_55RPM).spread() > 0.3


def test_section_times_are_one_revolution_apart() -> None:
    tk = section_times(0.5, 20.5, FR_55RPM)
    assert np.allclose(np.diff(tk), 1.0 / FR_55RPM, rtol=0, atol=1e-12)
    assert tk[0] == 0.5 and tk[-1] <= 20.5
    with pytest.raises(ValueError):
        section_times(0.0, 1.0, 0.0)
