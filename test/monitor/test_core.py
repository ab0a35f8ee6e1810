"""ConditionMonitor over a stream of blocks: the window's indicators, gaps, spectra cadence and Parseval,
run-time setting changes, the measured head speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo, StateBlock
from roadheader_twin.monitor import indicators as ind
from roadheader_twin.monitor.alarms import ERROR, AlarmLimits
from roadheader_twin.monitor.core import (
    ConditionMonitor,
    MonitorSettings,
    MonitorSettingsError,
    rotation_hz_from_state,
)

FS, BLOCK = 2048.0, 128
CHANNELS = (
    SensorChannelInfo("head.ax", "head", "+X", "m/s^2", 0.01, 1e-3, 800.0),
    SensorChannelInfo("head.alpha", "head", "+RZ", "rad/s^2", 0.01, 1e-3, 800.0),
)


def signal(seconds: float) -> np.ndarray:
    """Channel 0: 12 m/s^2 at 40 Hz + noise; channel 1: 3 rad/s^2 at 2 f_r."""
    t = np.arange(round(seconds * FS)) / FS
    rng = np.random.default_rng(5)
    return np.vstack(
        [12 * np.sin(2 * np.pi * 40 * t) + rng.standard_normal(t.size), 3 * np.sin(2 * np.pi * 2 * 55 / 60 * t)]
    )


def blocks(data: np.ndarray, start: int = 0) -> list[SensorBlock]:
    return [
        SensorBlock(start + k, FS, CHANNELS, data[:, k : k + BLOCK]) for k in range(0, data.shape[1], BLOCK)
    ]


def test_conditions_are_the_indicators_of_the_last_window() -> None:
    """After 3 s, each block's condition equals indicators.* applied to the last 1 s (2048 samples)."""
    data = signal(3.0)
    monitor = ConditionMonitor()
    monitor.set_rotation(55 / 60)
    for block in blocks(data):
        update = monitor.feed(block)
    head, alpha = update.conditions
    window = data[:, -2048:]
    stats = ind.time_stats(window)
    assert (head.samples, head.first_sample_index, head.window_s) == (2048, data.shape[1] - 2048, 1.0)
    assert head.t_s == pytest.approx((data.shape[1] - 1) / FS)
    assert head.rms == stats.rms[0] and alpha.kurtosis == stats.kurtosis[1]
    v = 1000 * math.sqrt(ind.window_spectrum(window, FS).velocity_mean_square(2.0, 1000.0)[0])
    assert head.velocity_rms == pytest.approx(v, rel=1e-14)
    assert head.velocity_rms == pytest.approx(12 / (2 * math.pi * 40 * math.sqrt(2)) * 1000, rel=0.01)
    assert (head.velocity_unit, alpha.velocity_unit) == ("mm/s", "mrad/s")
    assert head.zone == "D" and alpha.zone == ""  # 33.8 mm/s; no zone for an angular channel
    assert head.level == ERROR and alpha.level == 0
    two = alpha.order_labels.index("2f_r")
    assert alpha.order_amplitude[two] == pytest.approx(3.0, rel=0.01)  # over the 3 s buffered (order window 4 s)
    assert alpha.mesh_hz == pytest.approx(49 * 55 / 60)


def test_start_of_run_windows_grow_and_alarms_wait_for_a_full_window() -> None:
    """The first block gives 128-sample indicators and no alarm judgement."""
    monitor = ConditionMonitor()
    first = monitor.feed(blocks(signal(0.1))[0])
    assert first.conditions[0].samples == BLOCK
    assert first.conditions[0].level == 0 and first.events == ()


def test_gap_counts_lost_samples_and_restarts_the_window() -> None:
    """A lost block: lost_samples = 128, the next window holds only the block after the gap."""
    bs = blocks(signal(2.0))
    monitor = ConditionMonitor()
    for block in bs[:10]:
        monitor.feed(block)
    update = monitor.feed(bs[11])
    assert monitor.lost_samples == BLOCK
    assert update.conditions[0].samples == BLOCK
    assert update.conditions[0].first_sample_index == bs[11].first_index


def test_spectra_every_second_after_one_segment_and_parseval() -> None:
    """First PSD when 4 s are buffered, then every 1 s; 8 s record -> 3 averages at 0.25 Hz; the PSD integrates
    to the (decimated, < 500 Hz) mean square."""
    monitor = ConditionMonitor()
    sets = [(b.first_index, u.spectra) for b in blocks(signal(10.0)) if (u := monitor.feed(b)).spectra]
    ends = [first + BLOCK for first, _ in sets]
    assert ends == [round(k * FS) for k in range(4, 11)]
    last = sets[-1][1]
    assert last is not None and last.averages == 3 and last.record_s == 8.0
    psd = last.spectra[0]
    assert psd.resolution == 0.25 and psd.unit == "(m/s^2)^2/Hz"
    mean_square = float(np.sum(psd.values) * psd.resolution)
    assert mean_square == pytest.approx(12**2 / 2 + 1.0 * 500 / 1024, rel=0.03)  # line + noise below 500 Hz


def test_settings_change_at_run_time_keeps_levels_and_checks_values() -> None:
    monitor = ConditionMonitor()
    for block in blocks(signal(2.0)):
        monitor.feed(block)
    assert monitor.levels()["head.ax"] == ERROR
    monitor.update_settings(MonitorSettings(limits=AlarmLimits(100.0, 200.0, min_duration_s=0.0)))
    assert monitor.levels()["head.ax"] == ERROR  # kept until the next value
    monitor.feed(blocks(signal(2.0625))[32])  # the next block, index 4096
    assert monitor.levels()["head.ax"] == 0
    with pytest.raises(MonitorSettingsError, match="band edges"):
        monitor.update_settings(MonitorSettings(band_edges_hz=(10.0, 5.0)))
    with pytest.raises(MonitorSettingsError, match="zone table"):
        MonitorSettings(zone_table="x").check()


def test_rotation_from_rotor_state() -> None:
    """f_r = (2 pi 55/60 + mean(d phi_h / dt)) / 2 pi (A-T1)."""
    qd = np.zeros((1000, 9))
    qd[:, 8] = 0.01 * np.sin(np.linspace(0, 20, 1000)) - 0.2
    block = StateBlock(0, 1e-4, qd, qd, qd, np.zeros((1000, 4)), np.zeros((1000, 4)), np.zeros(1000, np.uint8))
    assert rotation_hz_from_state(block, 55.0) == pytest.approx(55 / 60 + np.mean(qd[:, 8]) / (2 * np.pi), 1e-14)
