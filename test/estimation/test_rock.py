"""The rock-strength grid filter against a table whose truth is known (X-R1..X-R5): it finds f, narrows,
follows a step, and its classes sum to one."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.estimation.online import EstimateBlock, RockTracker
from roadheader_twin.estimation.rock import (
    BANDS_HZ,
    FeatureTable,
    RockEstimator,
    band_features,
    table_from_windows,
    window_features,
)
from roadheader_twin.estimation.rock_scenario import (
    MACHINE_POINTS,
    PACKAGED_TABLES,
    WALK_PER_S,
    WINDOW_S,
    Stretch,
    nearest_table,
    read_tables,
    track_stretches,
)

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


def test_band_features_are_the_log_band_powers() -> None:
    """A sine of amplitude a in band k: ln(a^2 / 2) there (its mean square), the other bands at the floor."""
    fs = 2048.0
    t = np.arange(int(2 * fs)) / fs
    force = np.column_stack([300 * np.sin(2 * np.pi * 12 * t), 80 * np.sin(2 * np.pi * 3 * t), 0 * t])
    feats = band_features(force, fs)
    assert feats.shape == (2, 2 * len(BANDS_HZ))
    k12 = next(j for j, (lo, hi) in enumerate(BANDS_HZ) if lo <= 12 < hi)
    k3 = next(j for j, (lo, hi) in enumerate(BANDS_HZ) if lo <= 3 < hi)
    np.testing.assert_allclose(feats[:, 2 * k12], np.log(300**2 / 2), rtol=1e-9)
    np.testing.assert_allclose(feats[:, 2 * k3 + 1], np.log(80**2 / 2), rtol=1e-9)
    assert np.all(feats[:, 2 * k3] < -40)  # no Fx in the 3 Hz band: round-off (power < 1e-17 N^2)


def test_correlated_table_and_shrinkage() -> None:
    """Two features with correlation 0.8 per window: the pooled correlation is found (+-0.05 for 2000 windows),
    shrinkage 1 gives the identity, and a correlated likelihood counts the pair's information once."""
    rng = np.random.default_rng(6)
    cov = np.array([[1.0, 0.8], [0.8, 1.0]])
    windows = {f: np.array([10.0 * f, 10.0 * f]) + rng.multivariate_normal([0, 0], cov, 2000) for f in (4.0, 8.0)}
    table = table_from_windows(windows, ("a", "b"), correlated=True)
    assert table.correlation is not None and table.correlation[0, 1] == pytest.approx(0.8, abs=0.05)
    independent = table_from_windows(windows, ("a", "b"), correlated=True, shrinkage=1.0)
    assert independent.correlation is not None
    np.testing.assert_allclose(independent.correlation, np.eye(2))
    # curvature of ln p in f at the truth: 2 (10/1)^2 / (1 + 0.8) with the correlation, 2 x 100 without
    grid = np.linspace(5.0, 7.0, 401)
    for t, info in ((table, 2 * 100 / 1.8), (independent, 200.0)):
        est = RockEstimator(t, walk_per_s=0.0, grid=grid)
        ll = est.log_likelihood(np.array([60.0, 60.0]))
        h = grid[1] - grid[0]
        mid = grid.size // 2
        curvature = -(ll[mid + 1] - 2 * ll[mid] + ll[mid - 1]) / h**2
        assert curvature == pytest.approx(info, rel=0.1)


def test_tracker_windows_equal_the_offline_windows() -> None:
    """RockTracker over EstimateBlocks of 128 samples updates with exactly band_features of the whole 1 s
    windows after the first (skipped), and a gap in the indices skips the next window again."""
    fs = 2048.0
    rng = np.random.default_rng(8)
    force = rng.standard_normal((int(5 * fs), 3)) * 1e4
    tables = read_tables(PACKAGED_TABLES)
    tracker = RockTracker(tables, 55.0, 1.5)
    for start in range(0, force.shape[0], 128):
        tracker.feed(EstimateBlock(start, fs, force[start:start + 128], np.zeros(3), np.zeros((3, 3)),
                                   np.zeros((128, 4)), np.zeros(4)))
    reference = RockEstimator(nearest_table(tables, 55.0, 1.5).table, WINDOW_S, WALK_PER_S)
    for row in band_features(force, fs)[1:]:
        reference.update(row)
    assert tracker.updates == 4
    np.testing.assert_array_equal(tracker.estimator.posterior, reference.posterior)
    tracker.feed(EstimateBlock(int(6 * fs), fs, force[:2048], np.zeros(3), np.zeros((3, 3)), np.zeros((2048, 4)),
                               np.zeros(4)))  # a gap: this window is the filter's restart, skipped
    assert tracker.updates == 4


def test_track_follows_a_table_drawn_scenario() -> None:
    """Features drawn from the packaged tables' own Gaussians (4 -> 6 -> 10 at the machine points, 10 windows
    each): within +-1 by the third window of each stretch and on >= 90 % of the settled ones; the posterior
    narrows in each stretch."""
    tables = read_tables(PACKAGED_TABLES)
    rng = np.random.default_rng(9)
    stretches = []
    for k, (f, speed, swing) in enumerate(MACHINE_POINTS):
        table = nearest_table(tables, speed, swing).table
        mean, std = table.at(np.array([f]))
        corr = table.correlation if table.correlation is not None else np.eye(mean.shape[1])
        cov = np.diag(std[0]) @ corr @ np.diag(std[0])
        stretches.append(Stretch(f, speed, swing, 10.0 * k, rng.multivariate_normal(mean[0], cov, 10)))
    figures = track_stretches(tables, stretches).figures()
    assert max(figures["error_at_track_s"]) <= 1.0, figures
    assert figures["settled_within"] >= 0.9, figures
    assert all(last < first for first, last in zip(figures["first_std"], figures["last_std"], strict=True))
