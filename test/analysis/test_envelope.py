"""Envelope analysis against analytic cases: a single-mode resonance struck by a periodic impulse train, the
kurtogram's band on a synthetic signal, amplitude modulation by f_r, the noise floor's chi-square statistics."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy import signal, stats

from roadheader_twin.analysis import envelope as ev
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import signatures

FS = 25_600.0  # Hz, a SCADAS rate
FN, ZETA = 3000.0, 0.02  # the mode: 3 kHz, 2 % damping (half-power bandwidth 2 zeta f = 120 Hz)
BAND = (2000.0, 4000.0)  # Hz, +-1 kHz about the mode
RES = ev.DEFAULT_RESOLUTION_HZ


def ringing(
    rate_hz: float,
    *,
    duration_s: float = 20.0,
    fn: float = FN,
    zeta: float = ZETA,
    noise_std: float = 0.0,
    seed: int = 0,
    amplitude_of_time: object = None,
) -> np.ndarray:
    """x(t) = sum_n a_n h(t - t_n): unit impulses every 1/rate_hz s (rounded to the sample) through a single
    mode h(t) = exp(-sigma t) sin(omega_d t), sigma = zeta omega_n (envelope 1 at each strike), plus white
    Gaussian noise of std `noise_std`. `amplitude_of_time(t) -> a_n` modulates the strikes."""
    n = round(FS * duration_s)
    strikes = np.round(np.arange(0.0, duration_s, 1.0 / rate_hz) * FS).astype(int)
    strikes = strikes[strikes < n]
    train = np.zeros(n)
    train[strikes] = 1.0 if amplitude_of_time is None else amplitude_of_time(strikes / FS)  # type: ignore[operator]
    sigma = zeta * 2.0 * math.pi * fn
    th = np.arange(int(16.0 / sigma * FS)) / FS
    h = np.exp(-sigma * th) * np.sin(2.0 * math.pi * fn * math.sqrt(1.0 - zeta**2) * th)
    x = signal.fftconvolve(train, h)[:n]
    if noise_std:
        x = x + np.random.default_rng(seed).normal(0.0, noise_std, n)
    return np.asarray(x)


def welch_dof(x: np.ndarray, band: tuple[float, float]) -> int:
    """Degrees of freedom taken for a bin of the Welch squared-envelope spectrum: the number of segments K
    (conservative: 50 %-overlapped Hann segments give about 1.9 K, fewer dof mean heavier tails)."""
    c, fs_env = ev.band_envelope(x, FS, band)
    return ev.welch_segments(c.size, min(c.size, round(fs_env / RES)))


def false_alarm_level_db(dof: int, alpha: float, bins: int = 3) -> float:
    """dB above the median that noise alone exceeds with probability `alpha` in the max of `bins` bins:
    each bin's power is chi-square(dof)/dof distributed, the level compares amplitudes (10 log10 of powers)."""
    p = alpha / bins
    return 10.0 * math.log10(stats.chi2.isf(p, dof) / stats.chi2.median(dof))


def test_defect_frequencies_are_the_classical_ones_for_both_bearings() -> None:
    config = load_config()
    f_r = signatures.rotation_hz(config)
    for bearing in (config.bearings.b1, config.bearings.b2):
        pitch = bearing.inner_radius + bearing.outer_radius  # D
        roller = bearing.outer_radius - bearing.inner_radius  # d
        ftf = 0.5 * f_r * (1.0 - roller / pitch)
        assert signatures.cage_hz(bearing, f_r) == pytest.approx(ftf, rel=1e-12)
        assert signatures.bpfo_hz(bearing, f_r) == pytest.approx(bearing.n_rollers * ftf, rel=1e-12)
        assert signatures.bpfi_hz(bearing, f_r) == pytest.approx(
            0.5 * bearing.n_rollers * f_r * (1.0 + roller / pitch), rel=1e-12
        )
        assert signatures.bsf_hz(bearing, f_r) == pytest.approx(
            pitch / (2.0 * roller) * f_r * (1.0 - (roller / pitch) ** 2), rel=1e-12
        )
    # b1: 24 rollers, D 280 mm, d 32 mm at 55 r/min: BSF = 280/64 (1 - (32/280)^2) f_r = 3.958 Hz
    assert signatures.bsf_hz(config.bearings.b1, f_r) == pytest.approx(3.9580, abs=1e-4)


@dataclass(frozen=True)
class Geometry:
    tag: str
    n_rollers: int
    cage_ratio: float


def test_envelope_lines_label_bpfo_bpfi_with_sidebands_bsf_and_ftf_of_each_bearing() -> None:
    lines = ev.envelope_lines([Geometry("b1", 20, 0.375), Geometry("b2", 31, 0.455)], 1.0, sidebands=2)
    by_label = {ln.label: ln.frequency_hz for ln in lines}
    assert by_label["BPFO b1"] == pytest.approx(7.5)  # 20 * 0.375
    assert by_label["BPFI b1"] == pytest.approx(12.5)  # 20 * 0.625
    assert by_label["BPFI b1+f_r"] == pytest.approx(13.5)
    assert by_label["BPFI b1-2·f_r"] == pytest.approx(10.5)
    assert by_label["FTF b1"] == pytest.approx(0.375)
    assert by_label["BSF b1"] == pytest.approx(2 * 0.375 * 0.625 / 0.25)
    assert {ln.bearing for ln in lines} == {"b1", "b2"}
    assert len(lines) == 2 * 8  # BPFO, BPFI, 4 sidebands, BSF, FTF
    assert ev.envelope_lines([Geometry("b1", 20, 0.375)], math.nan) == ()


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_impulse_train_through_a_single_mode_gives_the_envelope_line_at_the_rate_and_its_harmonics(seed: int) -> None:
    rate = 37.0 + 0.35 * seed  # Hz, not on a bin for seeds 1 and 3
    # noise std 0.5 against a ringing of RMS sqrt(rate / (4 sigma)) ~ 0.16: the strikes are buried in the raw signal
    x = ringing(rate, noise_std=0.5, seed=seed)
    freq, amp = ev.envelope_spectrum(x, FS, BAND)
    df = freq[1] - freq[0]
    assert df == pytest.approx(RES, rel=1e-3)
    above = freq > 5.0
    assert abs(freq[above][np.argmax(amp[above])] - rate) <= df  # the strongest envelope line is the rate
    threshold = false_alarm_level_db(welch_dof(x, BAND), alpha=1e-4)
    for k in (1, 2, 3):
        assert ev.line_level(freq, amp, k * rate, df) > threshold + 10.0, k
    # between the harmonics only noise: below the false-alarm level
    assert ev.line_level(freq, amp, 1.5 * rate, df) < threshold


def test_noise_free_line_amplitudes_follow_the_fourier_series_of_the_squared_ring() -> None:
    """|c(t)|^2 of one strike is exp(-2 sigma t); struck every T it has the Fourier lines
    2 |c_k| = 2 / (T |2 sigma + i 2 pi k / T|) (decay << T). The band +-Delta keeps the fraction
    (2/pi) atan(Delta / (zeta fn)) of the mode's power (Lorentzian near resonance)."""
    rate = 32.0  # on a 0.25 Hz bin: Hann without scalloping loss
    x = ringing(rate)
    freq, amp = ev.envelope_spectrum(x, FS, BAND)
    sigma = ZETA * 2.0 * math.pi * FN
    kept = 2.0 / math.pi * math.atan((BAND[1] - FN) / (ZETA * FN))
    for k in (1, 2, 3, 5):
        expected = 2.0 * rate / abs(2.0 * sigma + 2j * math.pi * k * rate) * kept
        got = amp[np.argmin(np.abs(freq - k * rate))]
        assert got == pytest.approx(expected, rel=0.01), k


def test_amplitude_modulation_by_f_r_gives_sidebands_at_bpfi_plus_minus_f_r() -> None:
    """Strikes a_n = 1 + m cos(2 pi f_r t_n) (an inner-race dent through the load zone): |c|^2 scales with
    a_n^2 = 1 + m^2/2 + 2 m cos + ..., so each sideband is m / (1 + m^2/2) of the BPFI line."""
    f_r, m = 1.0, 0.5
    (bpfi, upper, lower) = (
        ln.frequency_hz
        for ln in ev.envelope_lines([Geometry("b1", 20, 0.375)], f_r)
        if ln.kind in ("BPFI", "BPFI+f_r", "BPFI-f_r")
    )
    assert (bpfi, upper, lower) == pytest.approx((12.5, 13.5, 11.5))
    x = ringing(bpfi, noise_std=0.2, seed=7, amplitude_of_time=lambda t: 1.0 + m * np.cos(2.0 * math.pi * f_r * t))
    freq, amp = ev.envelope_spectrum(x, FS, BAND)
    df = freq[1] - freq[0]
    window = (freq > 9.0) & (freq < 16.0)
    peaks, _ = signal.find_peaks(amp[window])  # local maxima: the Hann skirt of BPFI is no line
    top3 = np.sort(freq[window][peaks[np.argsort(amp[window][peaks])[-3:]]])
    assert np.all(np.abs(top3 - np.array([lower, bpfi, upper])) <= df)
    centre = amp[np.argmin(np.abs(freq - bpfi))]
    for f_side in (lower, upper):
        ratio = amp[np.argmin(np.abs(freq - f_side))] / centre
        assert ratio == pytest.approx(m / (1.0 + m * m / 2.0), rel=0.05)
    threshold = false_alarm_level_db(welch_dof(x, BAND), alpha=1e-4)
    assert ev.line_level(freq, amp, upper, df) > threshold
    assert ev.line_level(freq, amp, lower, df) > threshold


def welch_effective_dof(segments: int, overlap_correlation: float = 0.1667) -> float:
    """nu = 2K / (1 + 2 rho^2 (1 - 1/K)) of a Welch estimate of K Hann segments at 50 % overlap (rho = 0.167,
    Harris 1978): the chi-square dof of a bin of Gaussian noise."""
    return 2.0 * segments / (1.0 + 2.0 * overlap_correlation**2 * (1.0 - 1.0 / segments))


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_noise_floor_of_the_squared_envelope_spectrum_is_chi_square_with_the_welch_dof(seed: int) -> None:
    """Gaussian noise alone: each bin's power is chi-square(nu)/nu about the floor, so var/mean^2 = 2/nu and
    10 % of the bins exceed the 10 % point. Tolerances: 5 standard errors for ~N/2 independent bins (Hann
    correlates neighbours), relative std of a sample variance sqrt((kurtosis - 1) / N), binomial for the share."""
    x = np.random.default_rng(seed).normal(0.0, 1.0, round(20 * FS))
    freq, amp = ev.envelope_spectrum(x, FS, BAND)
    sel = (freq > 1.0) & (freq < 200.0)  # where the floor of 2 kHz-wide noise is flat within 10 %
    power = amp[sel] ** 2 / np.mean(amp[sel] ** 2)
    nu = welch_effective_dof(welch_dof(x, BAND))
    independent = power.size / 2
    kurtosis = 3.0 + 12.0 / nu
    assert np.var(power) == pytest.approx(2.0 / nu, rel=5.0 * math.sqrt((kurtosis - 1.0) / independent))
    share = float(np.mean(power / np.median(power) > stats.chi2.isf(0.1, nu) / stats.chi2.median(nu)))
    assert share == pytest.approx(0.1, abs=5.0 * math.sqrt(0.1 * 0.9 / independent))


@pytest.mark.parametrize(("fn", "seed"), [(3000.0, 21), (3000.0, 22), (7400.0, 23)])
def test_kurtogram_picks_the_resonance_band_under_noise_and_a_strong_low_frequency_sine(fn: float, seed: int) -> None:
    n = round(20 * FS)
    t = np.arange(n) / FS
    x = ringing(29.3, fn=fn, noise_std=0.3, seed=seed) + 5.0 * np.sin(2.0 * math.pi * 50.0 * t)
    kurtogram = ev.fast_kurtogram(x, FS)
    best = kurtogram.best()
    lo, hi = best.band_hz
    assert lo <= fn <= hi
    assert best.level > 0 and best.bandwidth_hz <= FS / 8  # a band, not the whole spectrum
    assert best.kurtosis > kurtogram.kurtosis[0][0] + 1.0
    assert ev.best_band(x, FS, min_bandwidth_hz=1000.0).bandwidth_hz >= 1000.0


def test_spectral_kurtosis_is_zero_for_gaussian_noise_and_minus_one_for_a_sine() -> None:
    """For circular Gaussian c, K = m4/m2^2 - 2 has standard error 2/sqrt(M) (delta method: E|c|^4 = 2,
    var|c|^4 = 20, cov(|c|^4, |c|^2) = 4); every band of level 3 lies within 5 standard errors of 0."""
    x = np.random.default_rng(5).normal(0.0, 1.0, 2**18)
    kurtogram = ev.fast_kurtogram(x, FS, 3)
    for level, bands, values in zip(kurtogram.levels, kurtogram.n_bands, kurtogram.kurtosis, strict=True):
        samples = (x.size // 2) / bands
        assert np.all(np.abs(values) <= 5.0 * 2.0 / math.sqrt(samples)), level
    sine = np.sin(2.0 * math.pi * 1234.5 * np.arange(2**16) / FS)
    assert ev.spectral_kurtosis(ev.band_envelope(sine, FS, (1000.0, 1500.0))[0]) == pytest.approx(-1.0, abs=1e-3)
    assert kurtogram.image(64).shape == (len(kurtogram.levels), 64)


def test_levels_follow_antonis_one_third_binary_tree() -> None:
    levels = ev.kurtogram_levels(3)
    assert [b for _, b in levels] == [1, 2, 3, 4, 6, 8]
    assert [round(lv, 1) for lv, _ in levels] == [0.0, 1.0, 1.6, 2.0, 2.6, 3.0]


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: ev.envelope_spectrum(np.zeros(4096), FS, (13_000.0, 14_000.0)), "Nyquist"),
        (lambda: ev.envelope_spectrum(np.zeros(4096), FS, (3000.0, 2000.0)), "expected 0 <= lo < hi"),
        (lambda: ev.envelope_spectrum(np.full(4096, np.nan), FS, BAND), "NaN"),
        (lambda: ev.envelope_spectrum(np.zeros(4096), FS, BAND, resolution_hz=0.0), "resolution"),
        (lambda: ev.fast_kurtogram(np.zeros(1024), FS, 6), "needs >= 4096 samples"),
    ],
)
def test_bad_input_names_what_is_wrong(call: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()  # type: ignore[operator]
