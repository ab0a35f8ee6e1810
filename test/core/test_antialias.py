"""core/antialias.py against scipy.signal: the same design, initial state and filter, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from roadheader_twin.core import antialias

RATES = (1e4, 5e3, 2e4, 8e3, 12345.6)  # Hz, input rates (the rotor's output 1/(dt * output_every))


@pytest.mark.parametrize("order", [2, 4, 8, 10])
def test_butterworth_design_and_initial_state_equal_scipy_bit_for_bit(order: int) -> None:
    rng = np.random.default_rng(order)
    for fs in RATES:
        for cutoff in rng.uniform(1e-3, 0.499, 40) * fs:
            ours = antialias.butter_lowpass_sos(order, cutoff, fs)
            theirs = signal.butter(order, cutoff, btype="low", fs=fs, output="sos")
            assert ours.tobytes() == theirs.tobytes(), (order, fs, cutoff)
            assert antialias.sosfilt_zi(ours).tobytes() == signal.sosfilt_zi(theirs).tobytes()


def test_the_sensor_default_design_is_a_butterworth_low_pass() -> None:
    """-3 dB at the corner, unit gain at DC, the 8th order's 48 dB per octave beyond (analytic |H| = 1/sqrt(1+(w/wc)^2N)
    of the pre-warped analog prototype)."""
    fs, cutoff = 1e4, 0.4 * 2048
    sos = antialias.butter_lowpass_sos(8, cutoff, fs)
    _, h = signal.sosfreqz(sos, worN=[0.0, cutoff, 2 * cutoff], fs=fs)
    warp = np.tan(np.pi * np.array([cutoff, 2 * cutoff]) / fs) / np.tan(np.pi * cutoff / fs)
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-12)
    assert abs(h[1:]) == pytest.approx(1.0 / np.sqrt(1.0 + warp**16), rel=1e-9)


def test_section_filter_equals_scipy_in_blocks_with_its_state() -> None:
    rng = np.random.default_rng(5)
    sos = signal.butter(8, 0.4 * 2048, fs=1e4, output="sos")
    x = 10.0 * rng.standard_normal((3, 7001))
    zi_scipy = signal.sosfilt_zi(sos)[:, None, :] * x[None, :, 0, None]
    zi_ours = zi_scipy.copy()
    for start in range(0, x.shape[1], 1000):  # as the sensor runs: block by block, the state carried
        block = x[:, start:start + 1000]
        y_scipy, zi_scipy = signal.sosfilt(sos, block, axis=-1, zi=zi_scipy)
        y_ours, zi_ours = antialias.sosfilt(sos, block, zi_ours)
        assert y_ours.tobytes() == y_scipy.tobytes()
        assert zi_ours.shape == zi_scipy.shape and zi_ours.tobytes() == zi_scipy.tobytes()
    assert np.abs(y_ours).max() > 1.0  # a real signal went through


def test_bad_designs_are_refused() -> None:
    with pytest.raises(ValueError, match="even order"):
        antialias.butter_lowpass_sos(7, 100.0, 1e4)
    with pytest.raises(ValueError, match="cutoff"):
        antialias.butter_lowpass_sos(8, 5000.0, 1e4)
    with pytest.raises(ValueError, match="sections"):
        antialias.sosfilt(np.zeros((4, 6)), np.zeros((3, 10)), np.zeros((3, 4, 2)))
