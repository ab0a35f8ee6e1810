"""The rock-strength grid filter against a table whose truth is known (X-R1..X-R5): it finds f, narrows,
follows a step, and its classes sum to one."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.estimation.rock import FeatureTable, RockEstimator, table_from_windows, window_features

# a table like the twin's: two features rising with f, 10 % spread per window
F = np.array([4.0, 6.0, 10.0])
MEAN = np.column_stack([1e4 * F, 1.2e4 * F])
STD = 0.1 * MEAN


def draw(f: float, rng: np.random.Generator) -> np.ndarray:
    mean = np.array([1e4 * f, 1.2e4 * f])
    return mean + 0.1 * mean * rng.standard_normal(2)


def test_finds_f_and_narrows() -> None:
    table = FeatureTable(F, MEAN, STD, ("Fx_rms", "Fy_rms"))
    rng = np.random.default_rng(3)
    est = RockEstimator(table, walk_per_s=0.0)
    stds = []
    for _ in range(20):
        est.update(draw(6.0, rng))
        stds.append(est.std())
    # with two independent 10 % features at f = 6 one window pins f to 6 / sqrt(2) * 0.1 ~ 0.42: after 20,
    # the posterior std is ~ 0.42 / sqrt(20) = 0.095, and the mean within 4 of those
    assert stds[-1] < stds[0] / 3
    assert est.mean() == pytest.approx(6.0, abs=4 * stds[-1] + 0.02)
    assert est.class_probabilities().sum() == pytest.approx(1.0)
    assert est.class_probabilities()[1] > 0.99  # medium: 4 <= f < 8


def test_follows_a_step_within_three_windows() -> None:
    table = FeatureTable(F, MEAN, STD, ("Fx_rms", "Fy_rms"))
    rng = np.random.default_rng(4)
    est = RockEstimator(table, walk_per_s=2.0)
    for _ in range(10):
        est.update(draw(4.0, rng))
    assert abs(est.mean() - 4.0) < 1.0
    track = []
    for _ in range(10):
        est.update(draw(10.0, rng))
        track.append(est.mean())
    assert all(abs(m - 10.0) < 1.0 for m in track[2:]), track


def test_table_from_windows_and_window_features() -> None:
    rng = np.random.default_rng(5)
    windows = {f: np.array([draw(f, rng) for _ in range(200)]) for f in (4.0, 10.0)}
    table = table_from_windows(windows, ("a", "b"))
    assert table.mean[1, 0] == pytest.approx(1e5, rel=0.03)  # 200 windows: standard error 0.7 %
    assert table.std[0, 1] == pytest.approx(4.8e3, rel=0.2)
    fs = 2048.0
    t = np.arange(int(4 * fs)) / fs
    force = np.column_stack([1000 * np.sin(2 * np.pi * 10 * t), 500 * np.sin(2 * np.pi * 100 * t), 0 * t])
    feats = window_features(force, fs)
    assert feats.shape == (4, 2)
    np.testing.assert_allclose(feats[:, 0], 1000 / np.sqrt(2), rtol=1e-6)  # the RMS of the sine in band
    np.testing.assert_allclose(feats[:, 1], 0.0, atol=1e-6)  # 100 Hz is outside 0.5-50 Hz
    with pytest.raises(ValueError, match="ascending"):
        FeatureTable(np.array([6.0, 4.0]), MEAN[:2], STD[:2], ("a", "b"))
