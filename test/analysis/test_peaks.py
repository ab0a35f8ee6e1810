"""Characteristic frequency points (A-N8) and their source labels (k*f_r, f_m +- k*f_r, A-B1, E-T8)."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import FR_55RPM, sines

from roadheader_twin.analysis.condition import ModeLine, RunCondition
from roadheader_twin.analysis.peaks import (
    PAPER_BIN_HZ,
    UNLABELLED,
    Peak,
    candidate_lines,
    find_psd_peaks,
    label_frequency,
    match_peaks,
)
from roadheader_twin.analysis.spectra import welch_psd
from roadheader_twin.core.config import load_config

FP6 = RunCondition.from_config(load_config("fp6"), with_modes=False)

FR = FR_55RPM
FM = 49 * FR  # E-T5: 44.92 Hz
F_B1 = 24 * 0.4429 * FR  # A-B1: 9.744 Hz
SOURCES = [  # (amplitude m/s^2, frequency Hz, expected label)
    (3.0, 2 * FR, "2·f_r"),
    (2.0, FM + 5 * FR, "f_m+5·f_r"),
    (1.0, FM - 3 * FR, "f_m−3·f_r"),
    (1.5, F_B1, "f_b1 (24·0.4429·f_r)"),
    (0.8, 67.0, UNLABELLED),  # no candidate line within one bin of 67 Hz
]


@pytest.fixture(scope="module")
def peaks() -> list[Peak]:
    ch = sines("head.ax", [(a, f) for a, f, _ in SOURCES], noise_std=0.3)
    test_mode = ModeLine(150.0, 0.0, "test", 150.0, 150.0)
    return find_psd_peaks(welch_psd(ch), lines=candidate_lines(FP6.replace(modes=(test_mode,))))


@pytest.mark.parametrize(("amplitude", "freq", "label"), SOURCES)
def test_each_sine_is_found_within_one_bin_and_labelled(
    peaks: list[Peak], amplitude: float, freq: float, label: str
) -> None:
    near = [p for p in peaks if abs(p.frequency - freq) <= 0.25]
    assert near, f"no peak within one 0.25 Hz bin of {freq:.3f} Hz"
    assert max(near, key=lambda p: p.level_db).label == label


def test_peaks_ranked_by_level_inside_band_with_prominence(peaks: list[Peak]) -> None:
    levels = [p.level_db for p in peaks]
    assert levels == sorted(levels, reverse=True)
    assert all(0.3 <= p.frequency <= 300.0 for p in peaks)
    assert all(p.prominence_db >= 3.0 for p in peaks)
    # the five sines stand far above the noise floor: they are the five highest peaks
    assert {round(p.frequency * 4) for p in peaks[:5]} == {round(f * 4) for _, f, _ in SOURCES}


def test_a_sharp_mode_is_labelled_within_the_tolerance_and_the_rest_is_unlabelled() -> None:
    lines = candidate_lines(FP6.replace(modes=(ModeLine(49.0, 0.0, "xh", 49.0, 49.0),)))
    assert label_frequency(49.1, lines, 0.25)[0] == "mode xh"
    assert label_frequency(49.3, lines, 0.25)[0] != "mode xh"
    assert label_frequency(67.0, lines, 0.25) == (UNLABELLED, ())


def test_paper_bin_tolerance_keeps_every_candidate_in_alternatives() -> None:
    # E-T8: the paper's 50.81 Hz (fp=6) lies 0.39 Hz from f_m+6 f_r and 0.52 Hz from f_m+7 f_r
    lines = candidate_lines(FP6)
    label, alts = label_frequency(50.81, lines, PAPER_BIN_HZ["fp6"])
    assert label == "f_m+6·f_r"
    assert alts[:2] == ("f_m+6·f_r", "f_m+7·f_r")
    assert label_frequency(50.81, lines, 0.25) == (UNLABELLED, ())


def test_match_peaks_pairs_nearest_within_tolerance_once() -> None:
    ref = [Peak(0.8, -36.8), Peak(1.9, -38.4), Peak(50.0, -3.5)]
    twin = [Peak(1.75, 14.0), Peak(49.5, 10.0), Peak(100.0, -20.0)]
    m = match_peaks(ref, twin, 0.6514)
    assert m[0].twin is None and np.isnan(m[0].df_hz)
    assert m[1].twin is twin[0] and m[1].df_hz == pytest.approx(-0.15)
    assert m[2].twin is twin[1] and m[2].ddb == pytest.approx(13.5)
