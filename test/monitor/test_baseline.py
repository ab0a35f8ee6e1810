"""Baselines: order statistics, the file, and the monitor reading a healthy held-out twin OK with one.

The healthy default twin sits deep in ISO zone D (40-120 mm/s against 4.5 / 7.1 mm/s): with a baseline its
levels come from its own healthy distribution, so held-out seeds read OK at least (1 - alert quantile) of the
time within a binomial tolerance, and the same runs scaled x2 read WARN/ERROR.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from healthy_runs import ALERT_Q, BASELINE_SEEDS, DURATION_S, HELD_OUT, TRIP_Q

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.monitor.alarms import ERROR, OK, WARN
from roadheader_twin.monitor.baseline import (
    Baseline,
    BaselineError,
    load_baseline,
    order_statistic_ci,
    required_windows,
    write_baseline,
)
from roadheader_twin.monitor.core import ConditionMonitor, MonitorSettings, MonitorSettingsError

WARMUP_S = 0.5
TRANSLATIONAL = ("head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay")


def test_required_windows_is_the_95_percent_bound_of_the_maximum() -> None:
    """n = ceil(ln 0.05 / ln q): q^n <= 0.05 < q^(n-1)."""
    for q, n in ((0.99, 299), (0.999, 2995), (0.95, 59), (0.98, 149)):
        assert required_windows(q) == n
        assert q**n <= 0.05 < q ** (n - 1)


def test_order_statistic_interval_covers_the_quantile_95_percent_of_the_time() -> None:
    """Uniform samples, q = 0.9, n = 300: the interval holds 0.9 in 95 % +- 3 binomial sd of 2000 trials."""
    rng = np.random.default_rng(11)
    trials, hits = 2000, 0
    for _ in range(trials):
        lo, hi = order_statistic_ci(rng.random(300), 0.9)
        assert lo is not None and hi is not None
        hits += lo <= 0.9 <= hi
    sd = math.sqrt(0.95 * 0.05 / trials)
    assert 0.95 - 3 * sd <= hits / trials <= 0.995  # distribution-free intervals are conservative
    assert order_statistic_ci(rng.random(10), 0.999)[1] is None  # beyond the sample: no upper bound


@pytest.mark.slow
def test_baseline_holds_every_channel_with_ordered_levels(healthy_baseline: Baseline) -> None:
    """One point at 55 r/min; per channel and indicator alert <= trip, within the pooled range, and the
    independent window count is seeds x floor(duration / window)."""
    (point,) = healthy_baseline.points
    assert point.speed_rpm == 55.0 and point.seeds == BASELINE_SEEDS
    assert set(TRANSLATIONAL) | {"head.alpha"} <= set(point.channels)
    for channel in point.channels.values():
        assert set(channel.indicators) == {"rms", "velocity_rms", "band_rms_2_10", "band_rms_10_100",
                                           "band_rms_100_1000"}
        for levels in channel.indicators.values():
            assert levels.n_independent == len(BASELINE_SEEDS) * int(DURATION_S)
            assert 0 < levels.mean < levels.alert <= levels.trip
            lo, hi = levels.alert_ci
            assert lo is not None and hi is not None and lo <= levels.alert <= hi
            assert 0 < levels.diff_alert <= levels.diff_trip
    head = point.channels["head.ax"].indicators["velocity_rms"]
    assert head.mean > 7.1  # the ISO C/D boundary: the twin is in zone D, which is why a baseline is needed


@pytest.mark.slow
def test_file_round_trip_and_bad_files(healthy_baseline: Baseline, tmp_path: Path) -> None:
    """write -> load gives the same baseline; a wrong kind, a wrong value type and a missing file are one
    BaselineError naming the file and the key."""
    path = tmp_path / "baseline.yaml"
    write_baseline(healthy_baseline, path)
    assert load_baseline(path) == healthy_baseline
    text = path.read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("kind: roadheader_twin baseline", "kind: something else"))
    with pytest.raises(BaselineError, match=r"bad.yaml: kind: expected"):
        load_baseline(bad)
    bad.write_text(text.replace("    trip: ", "    trip: high #", 1))
    with pytest.raises(BaselineError, match=r"points\[0\]\.channels\.head\.ax\.indicators\.rms\.trip"):
        load_baseline(bad)
    bad.write_text("{ not yaml")
    with pytest.raises(BaselineError, match="not a readable YAML"):
        load_baseline(bad)
    with pytest.raises(BaselineError, match="no such file"):
        load_baseline(tmp_path / "missing.yaml")


@pytest.mark.slow
def test_a_monitor_with_other_windows_refuses_the_baseline(healthy_baseline: Baseline) -> None:
    with pytest.raises(MonitorSettingsError, match="window_s 1"):
        ConditionMonitor(MonitorSettings(window_s=2.0, baseline=healthy_baseline))


def levels_over_run(blocks: list[SensorBlock], baseline: Baseline, scale: float = 1.0) -> dict[str, list[int]]:
    """Per channel, the monitor's level at every full window after the warm-up."""
    monitor = ConditionMonitor(MonitorSettings(baseline=baseline))
    monitor.set_rotation(55.0 / 60.0)
    levels: dict[str, list[int]] = {}
    for block in blocks:
        update = monitor.feed(dataclasses.replace(block, data=block.data * scale))
        for c in update.conditions:
            if c.samples == 2048 and c.first_sample_index / block.sample_rate >= WARMUP_S:
                levels.setdefault(c.channel, []).append(c.level)
                assert c.zone in ("C", "D") or c.channel == "head.alpha"  # the ISO zone stays beside
    return levels


@pytest.mark.slow
def test_healthy_held_out_seeds_read_ok(healthy_baseline: Baseline,
                                        held_out_blocks: dict[int, list[SensorBlock]]) -> None:
    """Over both held-out seeds, every channel is OK at least 1 - alert quantile of the time, less 3 binomial
    standard deviations of the independent windows (2 x 20), and never at ERROR for more than
    1 - trip quantile plus the same allowance."""
    per_channel: dict[str, list[int]] = {}
    for seed in HELD_OUT:
        for name, values in levels_over_run(held_out_blocks[seed], healthy_baseline).items():
            per_channel.setdefault(name, []).extend(values)
    n_independent = len(HELD_OUT) * int(DURATION_S - WARMUP_S)
    for q, worst in ((ALERT_Q, WARN), (TRIP_Q, ERROR)):
        allowed = (1 - q) + 3 * math.sqrt(q * (1 - q) / n_independent)
        for name, values in per_channel.items():
            share = np.mean(np.asarray(values) >= worst)
            assert share <= allowed, f"{name}: {share:.1%} of the windows at level >= {worst}"
    assert set(TRANSLATIONAL) <= set(per_channel)


@pytest.mark.slow
def test_without_a_baseline_the_healthy_twin_is_in_error(held_out_blocks: dict[int, list[SensorBlock]]) -> None:
    """The ISO convention alone: every translational channel of the healthy twin ends in ERROR."""
    monitor = ConditionMonitor()
    monitor.set_rotation(55.0 / 60.0)
    for block in held_out_blocks[HELD_OUT[0]]:
        monitor.feed(block)
    levels = monitor.levels()
    assert all(levels[name] == ERROR for name in TRANSLATIONAL)


@pytest.mark.slow
def test_scaled_run_reads_warn_or_error(healthy_baseline: Baseline,
                                        held_out_blocks: dict[int, list[SensorBlock]]) -> None:
    """The held-out run x 2 (every window's velocity RMS doubled): each channel above OK most of the time."""
    levels = levels_over_run(held_out_blocks[HELD_OUT[0]], healthy_baseline, scale=2.0)
    for name in (*TRANSLATIONAL, "head.alpha"):
        share = np.mean(np.asarray(levels[name]) > OK)
        assert share >= 0.5, f"{name}: above OK in only {share:.0%} of the windows"
        assert ERROR in levels[name]
