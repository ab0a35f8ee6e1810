"""Race-dent detection with the high-frequency path (analysis/detection.py, docs/faults.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.analysis.detection import (
    bearing_lines,
    envelope_indicator,
    margin_db,
    roc_auc,
    sensor_record,
)
from roadheader_twin.core.config import load_config


def test_roc_auc_counts_pairs_and_ties() -> None:
    assert roc_auc([1.0, 2.0, 3.0], [2.0, 4.0, 5.0]) == pytest.approx(7.5 / 9.0)  # one tie, one pair below
    assert roc_auc([1.0, 2.0], [3.0, 4.0]) == 1.0
    assert roc_auc([1.0, 2.0], [1.0, 2.0]) == 0.5
    assert roc_auc([3.0, 4.0], [1.0, 2.0]) == 0.0
    assert margin_db([1.0, 2.0], [4.0, 8.0]) == pytest.approx(20.0 * math.log10(2.0))
    with pytest.raises(ValueError):
        roc_auc([], [1.0])


def test_impulse_train_on_a_resonance_gives_the_train_rate() -> None:
    """Impulses at 12.93 Hz ringing a 3 kHz mode (zeta 0.03) under white noise and a 10 m/s^2 low-frequency
    motion: the indicator's band holds 3 kHz, its line is the strongest of 5-40 Hz and stands > 20 dB over the
    floor; without the impulses the line is in the floor."""
    fs, rate, f_n, zeta = 25_600.0, 12.93, 3000.0, 0.03
    t = np.arange(int(4 * fs)) / fs
    rng = np.random.default_rng(11)
    low = 10.0 * np.sin(2 * math.pi * 8.9 * t + 0.3)  # a boom mode, as the shell sensor carries
    noise = 0.02 * rng.standard_normal(t.size)
    wd = 2 * math.pi * f_n * math.sqrt(1 - zeta**2)
    ringing = np.zeros(t.size)
    for t0 in np.arange(0.01, t[-1], 1.0 / rate):
        after = t >= t0
        tau = t[after] - t0
        ringing[after] += np.exp(-zeta * 2 * math.pi * f_n * tau) * np.sin(wd * tau)
    with_train = envelope_indicator(low + noise + ringing, fs, rate)
    lo, hi = with_train.band_hz
    assert lo <= f_n <= hi
    f, a = with_train.spectrum
    sel = (f > 5) & (f < 40)
    # a train of short pulses has harmonics of nearly equal height: the line is one of the strongest, and
    # every bin away from the harmonics k * rate is far below it
    assert with_train.amplitude >= 0.8 * a[sel].max()
    off_harmonics = sel & (np.abs(f / rate - np.round(f / rate)) * rate > 1.0)
    assert a[off_harmonics].max() < 0.1 * with_train.amplitude
    assert with_train.level_db > 20.0
    without = envelope_indicator(low + noise, fs, rate, with_train.band_hz)
    assert without.level_db < 10.0 and without.amplitude < 1e-2 * with_train.amplitude


@pytest.fixture(scope="module")
def records() -> dict[str, dict[str, np.ndarray]]:
    """housing2.ay and shell.ay of fp6_hf, seed 3, 2 s of random loads: healthy, 20 um outer and inner dent on b2."""
    out = {}
    for case, sets in (("healthy", []), ("outer", ["faults.race_defect.depth=2e-5"]),
                       ("inner", ["faults.race_defect.depth=2e-5", "faults.race_defect.race=inner"])):
        config = load_config("fp6_hf", ["integrator.warmup=0.3", *sets])
        out[case] = sensor_record(config, 3, 2.0, ("housing2.ay", "shell.ay")).channels
    return out


def test_outer_dent_gives_the_bpfo_envelope_line(records: dict[str, dict[str, np.ndarray]]) -> None:
    config = load_config("fp6_hf")
    bpfo = bearing_lines(config, "b2").bpfo  # 12.93 Hz
    faulty = envelope_indicator(records["outer"]["housing2.ay"], 25_600.0, bpfo)
    healthy = envelope_indicator(records["healthy"]["housing2.ay"], 25_600.0, bpfo, faulty.band_hz)
    f, a = faulty.spectrum
    sel = (f > 5) & (f < 40)
    assert faulty.amplitude >= 0.5 * a[sel].max()  # BPFO is among the strongest lines (with its harmonics)
    assert faulty.level_db > 10.0
    assert faulty.band_hz[1] > 2000.0  # the kurtogram's band is in the kHz, where the housing rings
    assert 20 * math.log10(faulty.amplitude / healthy.amplitude) > 20.0


def test_inner_dent_gives_bpfi_with_rotation_sidebands(records: dict[str, dict[str, np.ndarray]]) -> None:
    config = load_config("fp6_hf")
    lines, f_r = bearing_lines(config, "b2"), config.drive.speed_rpm / 60.0
    x = records["inner"]["housing2.ay"]
    centre = envelope_indicator(x, 25_600.0, lines.bpfi)
    healthy = envelope_indicator(records["healthy"]["housing2.ay"], 25_600.0, lines.bpfi, centre.band_hz)
    assert 20 * math.log10(centre.amplitude / healthy.amplitude) > 12.0
    for side in (-f_r, f_r):  # the dent passes the load zone once per revolution: BPFI +- f_r
        assert envelope_indicator(x, 25_600.0, lines.bpfi + side, centre.band_hz).level_db > 3.0
