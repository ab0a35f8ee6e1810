"""Table-2 statistics (A-N8, E-T7) on signals whose figures are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import sines

from roadheader_twin.analysis.stats import channel_stats, lowpass_zero_phase


def test_pure_sine_gives_a_over_root2_exactly() -> None:
    # 10 Hz at 1 kHz: integer cycles, and samples hit the crest (t = 25 ms), so max|a| = A.
    ch = sines("head.ax", [(3.0, 10.0)], fs=1000.0, duration=10.0)
    s = channel_stats(ch)
    eps = 1e-12  # float64 summation over 1e4 samples: ~sqrt(N) ulp
    assert s.rms == pytest.approx(3.0 / np.sqrt(2.0), rel=eps)
    assert s.variance == pytest.approx(4.5, rel=eps)
    assert s.max_abs == pytest.approx(3.0, rel=eps)
    assert s.n == 10_000


def test_sine_in_noise_rms_within_derived_tolerance() -> None:
    a, sigma, n = 2.0, 0.5, 200_000
    ch = sines("head.ay", [(a, 9.0)], noise_std=sigma)
    s = channel_stats(ch)
    ms_expected = a**2 / 2 + sigma**2
    # std of the mean-square estimate: n^2 term 2 sigma^4 / N, cross term 4 (A^2/2) sigma^2 / N
    ms_std = np.sqrt((2 * sigma**4 + 2 * a**2 * sigma**2) / n)
    rms_tol = 5 * ms_std / (2 * np.sqrt(ms_expected))  # 5 sigma, propagated through the square root
    assert abs(s.rms - np.sqrt(ms_expected)) < rms_tol
    # E-T7: variance = RMS^2 when the mean is ~0 (mean of the noise ~ sigma/sqrt(N))
    assert s.variance == pytest.approx(s.rms**2 - s.mean**2, rel=1e-12)
    assert abs(s.mean) < 5 * sigma / np.sqrt(n)


def test_lowpass_variant_removes_content_above_300_hz() -> None:
    ch = sines("head.ax", [(1.0, 50.0), (1.0, 1000.0)], duration=10.0)
    raw, lp = channel_stats(ch), channel_stats(ch, lowpass_hz=300.0)
    # filtfilt of a 4th-order Butterworth: |H|^2 = 1 / (1 + (f/fc)^8) per frequency
    g = [1.0 / (1.0 + (f / 300.0) ** 8) for f in (50.0, 1000.0)]
    expected = np.sqrt(0.5 * g[0] ** 2 + 0.5 * g[1] ** 2)
    assert raw.rms == pytest.approx(1.0, rel=1e-9)
    # end transients last ~ a few 1/fc = ~10 ms of a 10 s record: 1e-3 relative
    assert lp.rms == pytest.approx(expected, rel=1e-3)
    assert lp.rms < 0.75  # the 1 kHz half of the power is gone


def test_lowpass_rejects_cutoff_beyond_nyquist() -> None:
    with pytest.raises(ValueError, match="cutoff"):
        lowpass_zero_phase(np.zeros(100), 500.0, 300.0)
