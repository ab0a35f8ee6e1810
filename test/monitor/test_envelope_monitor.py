"""The monitor's envelope indicators: a mode struck at BPFO b2 raises that line and the channel's envelope alarm,
noise alone stays below its chi-square false-alarm level, a baseline's envelope_db limits take over, settings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, stats

from roadheader_twin.analysis.envelope import band_envelope, welch_segments
from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.monitor.alarms import OK, WARN, AlarmLimits
from roadheader_twin.monitor.baseline import Baseline, BaselinePoint, ChannelBaseline, levels_of
from roadheader_twin.monitor.core import ConditionMonitor, MonitorSettings, MonitorSettingsError
from roadheader_twin.monitor.envelope import ENVELOPE_INDICATOR, XTR260_BEARINGS, defect_lines

FS, BLOCK = 2048.0, 128
F_R = 55.0 / 60.0  # E-T5
CHANNELS = (
    SensorChannelInfo("spindle2.ax", "spindle2", "+X", "m/s^2", 0.01, 1e-3, 800.0),
    SensorChannelInfo("head.ax", "head", "+X", "m/s^2", 0.01, 1e-3, 800.0),
)
BPFO_B2 = next(ln.frequency_hz for ln in defect_lines(XTR260_BEARINGS, F_R) if ln.label == "BPFO b2")


def struck_mode(seconds: float, rate_hz: float, seed: int, fn: float = 700.0, zeta: float = 0.03) -> np.ndarray:
    """A fn-Hz mode struck every 1/rate_hz s (envelope 1 per strike) plus white noise of std 0.2."""
    n = round(seconds * FS)
    train = np.zeros(n)
    train[np.round(np.arange(0.0, seconds, 1.0 / rate_hz) * FS).astype(int)] = 1.0
    sigma = zeta * 2.0 * math.pi * fn
    th = np.arange(int(16.0 / sigma * FS)) / FS
    x = signal.fftconvolve(train, np.exp(-sigma * th) * np.sin(2.0 * math.pi * fn * th))[:n]
    return np.asarray(x + np.random.default_rng(seed).normal(0.0, 0.2, n))


def feed(monitor: ConditionMonitor, data: np.ndarray) -> list:
    updates = []
    for k in range(0, data.shape[1], BLOCK):
        updates.append(monitor.feed(SensorBlock(k, FS, CHANNELS, data[:, k : k + BLOCK])))
    return updates


def noise_level_db(alpha: float, lines: int) -> float:
    """dB above the median that noise alone exceeds with probability alpha at the largest of `lines` lines,
    taking each bin as a single periodogram's chi-square(2) (exponential): the heaviest tail, which leaves the
    averaging of the 3 overlapping segments uncounted to cover the scatter of the floor's own median."""
    return 10.0 * math.log10(stats.chi2.isf(alpha / lines, 2) / stats.chi2.median(2))


@pytest.mark.parametrize("seed", [1, 2])
def test_a_mode_struck_at_bpfo_b2_raises_that_line_and_the_envelope_alarm(seed: int) -> None:
    data = np.vstack([struck_mode(12.0, BPFO_B2, seed), np.random.default_rng(100 + seed).normal(0, 0.3, 24576)])
    monitor = ConditionMonitor(MonitorSettings())
    monitor.set_rotation(F_R)
    updates = feed(monitor, data)
    envelopes = [u.envelopes for u in updates if u.envelopes]
    assert len(envelopes) == 9  # spectra at 4, 5, ..., 12 s of sim time
    faulty, healthy = envelopes[-1]
    assert faulty.labels[int(np.nanargmax(faulty.levels_db))] == "BPFO b2"
    assert faulty.band_hz[0] <= 700.0 <= faulty.band_hz[1]
    assert faulty.envelope_db > monitor.settings.envelope_limits.alert and faulty.level >= WARN
    # the noise channel: its largest line (12 lines, each at its nearest bin) stays below the 1e-4 point
    assert healthy.level == OK and healthy.averages == 3  # 8 s at 4 s segments, 50 % overlap
    bound = noise_level_db(1e-4, len(healthy.labels))
    assert all(e[1].envelope_db < bound for e in envelopes), bound
    events = [e for u in updates for e in u.envelope_events]
    assert events and {e.channel for e in events} == {"spindle2.ax"} and events[0].t_s == pytest.approx(5.0, abs=0.1)
    assert monitor.envelope_levels() == {"spindle2.ax": faulty.level, "head.ax": OK}
    monitor.reset_alarms()
    assert set(monitor.envelope_levels().values()) == {OK}


def test_a_fixed_band_is_demodulated_as_given_over_the_last_record() -> None:
    monitor = ConditionMonitor(MonitorSettings(envelope_band_hz=(500.0, 900.0)))
    monitor.set_rotation(F_R)
    data = np.vstack([struck_mode(10.0, BPFO_B2, 3)] * 2)
    e = [u.envelopes for u in feed(monitor, data) if u.envelopes][-1][0]
    assert e.band_hz == (500.0, 900.0) and math.isnan(e.kurtosis)  # a fixed band: no kurtogram
    assert e.record_s == pytest.approx(8.0) and e.resolution_hz == pytest.approx(0.25, rel=0.01)
    c, fs_env = band_envelope(data[0, -round(8.0 * FS):], FS, (500.0, 900.0), trim=False)
    assert e.averages == welch_segments(c.size, round(fs_env / 0.25))
    beyond = ConditionMonitor(MonitorSettings(envelope_band_hz=(1100.0, 1500.0)))  # above Nyquist (1024 Hz)
    beyond.set_rotation(F_R)
    assert not any(u.envelopes for u in feed(beyond, data))


def test_a_baseline_with_envelope_levels_judges_the_envelope() -> None:
    """The baseline's envelope_db alert/trip (here: quantiles of made-up healthy values) replace the defaults."""
    healthy = [np.random.default_rng(s).normal(8.0, 1.0, 200) for s in range(4)]
    levels = levels_of(healthy, 8, 0.99, 0.999)
    point = BaselinePoint("fp6", (), {}, 55.0, 1.6, (0, 1, 2, 3), 20.0,
                          {"spindle2.ax": ChannelBaseline("m/s^2", "mm/s", {ENVELOPE_INDICATOR: levels})})
    baseline = Baseline(1.0, (2.0, 1000.0), (2.0, 10.0, 100.0, 1000.0), 0.99, 0.999, (point,))
    monitor = ConditionMonitor(MonitorSettings(baseline=baseline))
    monitor.set_rotation(F_R)
    judged = monitor.envelope_limits_for("spindle2.ax")
    assert (judged.alert, judged.trip) == (levels.alert, levels.trip)
    assert monitor.envelope_limits_for("head.ax") == monitor.settings.envelope_limits  # not in the baseline


def test_no_envelope_without_the_speed_or_when_switched_off() -> None:
    data = np.vstack([struck_mode(6.0, BPFO_B2, 4)] * 2)
    unknown = ConditionMonitor(MonitorSettings())  # f_r never set: the lines are unknown
    assert not any(u.envelopes for u in feed(unknown, data))
    off = ConditionMonitor(MonitorSettings(envelope=False))
    off.set_rotation(F_R)
    updates = feed(off, data)
    assert any(u.spectra is not None for u in updates) and not any(u.envelopes for u in updates)


@pytest.mark.parametrize(
    ("changes", "text"),
    [
        ({"envelope_limits": AlarmLimits(30.0, 20.0)}, "envelope limits (dB): expected 0 < alert <= trip"),
        ({"envelope_limits": AlarmLimits(math.nan, 20.0)}, "envelope limits (dB)"),
        ({"envelope_band_hz": (900.0, 500.0)}, "envelope band 900-500 Hz: expected 0 <= lo < hi"),
        ({"envelope_band_hz": (math.nan, 500.0)}, "envelope band nan-500 Hz"),
    ],
)
def test_bad_envelope_settings_are_one_line(changes: dict[str, object], text: str) -> None:
    with pytest.raises(MonitorSettingsError, match=text.replace("(", r"\(").replace(")", r"\)")):
        MonitorSettings(**changes).check()  # type: ignore[arg-type]
