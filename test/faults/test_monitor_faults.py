"""The condition monitor (monitor.core) sees a fault that starts mid-run, at its analytic level."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fault_runs import config_with

from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.signatures import lost_pick_response
from roadheader_twin.core.simulate import run
from roadheader_twin.monitor.alarms import OK, WARN, AlarmEvent, AlarmLimits
from roadheader_twin.monitor.core import ConditionMonitor, MonitorSettings

WINDOW_S = 4.0  # s, the velocity RMS window: the random-load scatter of 1 s windows is +-30 %
BROKEN_HELIX = "faults.lost_picks.picks=[9, 10, 11, 12, 13, 14, 15, 16, 17, 18]"  # helix 0, lines 9-18


def test_lost_picks_mid_run_raise_the_1xfr_order_of_the_head_to_its_analytic_amplitude() -> None:
    """Ten picks of one helix lost at 6.5 s: the monitor's 1 x f_r order amplitude of head.ay (4 s Hann window
    on the virtual accelerometer, noise included) goes from the random-load floor to the receptance value."""
    onset = 6.5
    config = config_with(BROKEN_HELIX, f"faults.lost_picks.onset={onset}")
    expected = lost_pick_response(config).acceleration[7]  # y_h: 6.87 mm/s^2 at fp6
    result = run(config, seed=1, duration=14.0)
    monitor = ConditionMonitor()
    monitor.set_rotation(config.drive.speed_rpm / 60.0)
    order = monitor.settings.order_window_s
    times, amplitude = [], []
    for block in result.sensor:
        for condition in monitor.feed(block).conditions:
            if condition.channel == "head.ay":
                times.append(condition.t_s)
                amplitude.append(condition.order_amplitude[condition.order_labels.index("1f_r")])
    t, a = np.array(times), np.array(amplitude)
    before = a[(t >= 0.5 + order) & (t < onset)]  # whole order windows after the warm-up, before the onset
    after = a[t >= onset + order]  # whole order windows after the onset
    assert before.size >= 30 and after.size >= 60  # 16 blocks per second
    assert before.mean() < 0.35 * expected  # measured 1.6 mm/s^2
    assert after.mean() == pytest.approx(expected, rel=0.15)  # measured 7.00 vs 6.87 mm/s^2


def velocity_series(config: TwinConfig, channel: str, limits: AlarmLimits | None = None
                    ) -> tuple[np.ndarray, np.ndarray, list[AlarmEvent]]:
    """(window end times, velocity RMS in mm/s, alarm events of `channel`) of the monitor (4 s windows) over a
    16 s run."""
    settings = MonitorSettings(window_s=WINDOW_S)
    monitor = ConditionMonitor(settings if limits is None else dataclasses.replace(settings, limits=limits))
    monitor.set_rotation(config.drive.speed_rpm / 60.0)
    times, values, events = [], [], []
    for block in run(config, seed=1, duration=16.0).sensor:
        update = monitor.feed(block)
        events += [e for e in update.events if e.channel == channel]
        for condition in update.conditions:
            if condition.channel == channel and condition.samples >= round(condition.window_s * block.sample_rate):
                times.append(condition.t_s)
                values.append(condition.velocity_rms)
    return np.array(times), np.array(values), events


def test_bearing_wear_switched_on_mid_run_raises_the_diagnostics_level_of_its_spindle_after_the_onset() -> None:
    """b2 worn to 500 um at 7 s (random loads, seed 1): spindle2.ax's velocity RMS (the /diagnostics value, 4 s
    windows) rises out of its healthy scatter, and with the alert set 10 % above the healthy run's largest
    window (the twin's healthy level lies above the ISO zones, docs/faults.md) the level goes OK -> WARN after
    the onset (at most a window plus the minimum duration later), never before, and stays there. Broadband
    velocity is a weak wear indicator under random cutting loads (docs/faults.md, detectability)."""
    channel, onset = "spindle2.ax", 7.0
    times, healthy, _ = velocity_series(config_with(), channel)
    settled = times >= 0.5 + WINDOW_S  # windows after the warm-up
    alert = 1.1 * float(healthy[settled].max())
    limits = AlarmLimits(alert=alert, trip=3.0 * alert, deadband=0.1, min_duration_s=0.5)
    faulty_cfg = config_with("faults.bearing_wear.bearing=b2", "faults.bearing_wear.clearance_final=5e-4",
                             f"faults.bearing_wear.onset={onset}")
    times, faulty, events = velocity_series(faulty_cfg, channel, limits)
    before = (times >= 0.5 + WINDOW_S) & (times < onset)
    after = times >= onset + WINDOW_S  # whole windows after the onset
    assert np.array_equal(faulty[before], healthy[before])  # the fault changes nothing before its onset
    assert faulty[after].mean() > 1.2 * healthy[after].mean()
    above = float(np.mean(faulty[after] >= alert))
    assert above >= 0.4  # measured 0.55 (alert 70.6 mm/s; mean after the onset 52.2 healthy, 72.6 worn)
    assert [(e.old, e.new) for e in events] == [(OK, WARN)]  # held through the 10 % deadband to the end
    assert onset < events[0].t_s <= onset + WINDOW_S + 0.5 + 0.2  # window, minimum duration, one block
