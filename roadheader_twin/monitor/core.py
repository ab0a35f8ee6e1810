"""ConditionMonitor: rolling-window indicators, zones, alarm levels and Welch spectra of a block stream.

Feed it the SensorBlocks of the virtual accelerometer (`feed`) and the measured head speed (`set_rotation`,
from RotorState: `rotation_hz_from_state`). Every block gives one ChannelCondition per channel over the last
`window_s` of samples (fewer at the start: `samples` says how many); the alarm levels are judged on full
windows only. Every `spectrum_period_s` of sim time, once `segment_s` (4 s, A-N8) of samples are buffered, it
also gives the Welch PSD of the last `spectrum_record_s` with the report's convention (analysis.spectra:
decimated to 1 kHz, Hann, 0.25 Hz, 50 % overlap). A gap in the sample index (a lost block) is counted in
`lost_samples` and empties the windows: no indicator spans lost samples. No ROS here.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from roadheader_twin.analysis.condition import BearingLine
from roadheader_twin.analysis.spectra import (
    DEFAULT_DECIMATE_HZ,
    DEFAULT_OVERLAP,
    DEFAULT_RESOLUTION_HZ,
    n_segments,
    resampled_size,
    segment_length,
    welch_psd,
)
from roadheader_twin.core.blocks import SensorBlock, StateBlock
from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.errors import TwinError
from roadheader_twin.monitor import indicators
from roadheader_twin.monitor.alarms import AlarmEvent, AlarmLimits, AlarmTracker
from roadheader_twin.monitor.baseline import Baseline, BaselinePoint
from roadheader_twin.monitor.envelope import (
    ENVELOPE_INDICATOR,
    XTR260_BEARINGS,
    EnvelopeCondition,
    channel_envelope,
    defect_lines,
)
from roadheader_twin.monitor.window import SampleRing
from roadheader_twin.monitor.zones import DEFAULT_TABLE, ZONE_TABLES, zone_of

PHI_H = 8  # index of the head's torsional perturbation in the 9-DOF vector of eq 22 (A-T1)
LINEAR_UNIT = "m/s^2"
SEGMENT_S = 1.0 / DEFAULT_RESOLUTION_HZ  # s, Welch segment of A-N8 (0.25 Hz)
ORDER_REVS = 2  # revolutions per order-map segment: order resolution 1/2 (analysis/order_map.py)
MIN_SAMPLES = 16  # fewer samples than this give no indicators (start of a run, right after a gap)
ENVELOPE_ALERT_DB, ENVELOPE_TRIP_DB = 20.0, 30.0  # dB over the envelope median (docs/monitoring.md: why)


class MonitorSettingsError(TwinError, ValueError):
    """A monitor setting is out of range (the message names it; exit code 2)."""


def _positive(value: float) -> bool:
    return math.isfinite(value) and value > 0


def check_node_timing(stale_after_s: float, diagnostic_period_s: float) -> None:
    """The monitor node's wall-clock settings: STALE after `stale_after_s` s without data, a DiagnosticArray
    every `diagnostic_period_s` s; both finite and > 0 (MonitorSettingsError otherwise)."""
    if not _positive(stale_after_s):
        raise MonitorSettingsError(f"stale_after_s {stale_after_s:g}: expected a finite number of s > 0")
    if not _positive(diagnostic_period_s):
        raise MonitorSettingsError(f"diagnostic_period_s {diagnostic_period_s:g}: expected a finite number of s > 0")


@dataclass(frozen=True)
class MonitorSettings:
    """Everything the monitor's numbers depend on. Times in s, frequencies in Hz, thresholds in mm/s."""

    window_s: float = 1.0
    velocity_band_hz: tuple[float, float] = (2.0, 1000.0)
    band_edges_hz: tuple[float, ...] = (2.0, 10.0, 100.0, 1000.0)
    order_window_s: float = 4.0
    rotation_orders: int = 6
    mesh_sidebands: int = 2
    mesh_teeth: int = 49  # rotor.spline_teeth (T1): f_m = z f_r (E-T5)
    spectrum_period_s: float = 1.0
    spectrum_record_s: float = 8.0
    zone_table: str = DEFAULT_TABLE
    limits: AlarmLimits = field(default_factory=lambda: AlarmLimits(*ZONE_TABLES[DEFAULT_TABLE][1:]))
    baseline: Baseline | None = None  # per-channel alert/trip of the healthy twin (monitor/baseline.py)
    envelope: bool = True  # envelope indicators with the spectra (monitor/envelope.py)
    envelope_band_hz: tuple[float, float] | None = None  # Hz, fixed demodulation band; None: the fast kurtogram's
    envelope_limits: AlarmLimits = field(default_factory=lambda: AlarmLimits(ENVELOPE_ALERT_DB, ENVELOPE_TRIP_DB))
    bearings: tuple[BearingLine, ...] = XTR260_BEARINGS  # tag, rollers, r/(R + r) (T1, A-B1) for the lines

    def check(self) -> None:
        """Raise MonitorSettingsError naming the first bad setting."""
        lo, hi = self.velocity_band_hz
        edges = self.band_edges_hz
        problems = [
            (not _positive(self.window_s), f"window {self.window_s:g} s: expected a finite number > 0"),
            (not (math.isfinite(hi) and 0 <= lo < hi), f"velocity band {lo:g}-{hi:g} Hz: expected 0 <= lo < hi"),
            (len(edges) < 2 or not all(math.isfinite(e) and e >= 0 for e in edges)
             or any(b <= a for a, b in itertools.pairwise(edges)),
             f"band edges {list(edges)}: expected at least two ascending finite values >= 0 (one band per pair)"),
            (not _positive(self.order_window_s), f"order window {self.order_window_s:g} s: expected a finite "
             "number > 0"),
            (self.rotation_orders < 0 or self.mesh_sidebands < 0, "order counts must be >= 0"),
            (not _positive(self.spectrum_period_s), f"spectrum period {self.spectrum_period_s:g} s: expected a "
             "finite number > 0"),
            (not (math.isfinite(self.spectrum_record_s) and self.spectrum_record_s >= SEGMENT_S),
             f"spectrum record {self.spectrum_record_s:g} s: expected a finite number >= 4 s"),
            (self.zone_table not in ZONE_TABLES, f"zone table {self.zone_table!r}: one of {', '.join(ZONE_TABLES)}"),
        ]
        for bad, text in problems:
            if bad:
                raise MonitorSettingsError(text)
        problem = self.limits.problem()
        if problem is not None:
            raise MonitorSettingsError(problem)
        problem = self.envelope_limits.problem()
        if problem is not None:
            raise MonitorSettingsError(f"envelope limits (dB): {problem}")
        if self.envelope_band_hz is not None:
            elo, ehi = self.envelope_band_hz
            if not (math.isfinite(elo) and math.isfinite(ehi) and 0 <= elo < ehi):
                raise MonitorSettingsError(f"envelope band {elo:g}-{ehi:g} Hz: expected 0 <= lo < hi (or none: "
                                           "the kurtogram's band)")
        if self.baseline is not None:
            mismatch = self.baseline.mismatch(self.window_s, self.velocity_band_hz, self.band_edges_hz)
            if mismatch:
                raise MonitorSettingsError(mismatch)


@dataclass(frozen=True)
class ChannelCondition:
    """The indicators of one channel over one window (roadheader_twin_msgs/ConditionIndicators)."""

    channel: str
    point: str
    unit: str
    t_s: float  # sim time of the window's last sample
    window_s: float
    first_sample_index: int
    samples: int
    rms: float
    peak: float
    crest_factor: float
    kurtosis: float
    velocity_rms: float  # mm/s or mrad/s
    velocity_unit: str
    velocity_band_hz: tuple[float, float]
    band_edges_hz: tuple[float, ...]
    band_rms: tuple[float, ...]
    rotation_hz: float
    mesh_hz: float
    order_labels: tuple[str, ...]
    order_frequencies_hz: tuple[float, ...]
    order_amplitude: tuple[float, ...]
    zone: str
    level: int


@dataclass(frozen=True)
class SpectrumSet:
    """One Welch PSD per channel of the last record: sim time of its last sample, length, averages."""

    t_s: float
    record_s: float
    averages: int
    spectra: tuple[Spectrum, ...]


@dataclass(frozen=True)
class MonitorUpdate:
    """What one block gives: a condition per channel, perhaps spectra and order spectra (with the spectra,
    once the record spans ORDER_REVS revolutions at a known speed), any alarm level changes."""

    conditions: tuple[ChannelCondition, ...]
    spectra: SpectrumSet | None
    events: tuple[AlarmEvent, ...]
    order_spectra: SpectrumSet | None = None
    envelopes: tuple[EnvelopeCondition, ...] = ()  # with the spectra, once f_r is known (monitor/envelope.py)
    envelope_events: tuple[AlarmEvent, ...] = ()  # envelope_db level changes (value in dB)


def rotation_hz_from_state(block: StateBlock, speed_rpm: float) -> float:
    """Measured head speed in Hz: (nominal omega + mean d(phi_h)/dt) / 2 pi (A-T1: phi_h is a perturbation)."""
    omega = 2.0 * math.pi * speed_rpm / 60.0
    rate = float(np.mean(block.qd[:, PHI_H])) if len(block) else 0.0
    return (omega + rate) / (2.0 * math.pi)


def velocity_unit(unit: str) -> str:
    """Unit of the integrated signal, scaled by 1000: m/s^2 -> mm/s, rad/s^2 -> mrad/s."""
    return "mm/s" if unit == LINEAR_UNIT else "m" + unit.removesuffix("^2")


class ConditionMonitor:
    """Rolling condition indicators of a stream of SensorBlocks (see the module docstring)."""

    def __init__(self, settings: MonitorSettings | None = None) -> None:
        self.settings = settings or MonitorSettings()
        self.settings.check()
        self.rotation_hz = math.nan
        self.speed_tolerance = 1e-5
        self.lost_samples = 0
        self.blocks = 0
        self._ring: SampleRing | None = None
        self._channels: tuple[str, ...] = ()
        self._points: tuple[str, ...] = ()
        self._units: tuple[str, ...] = ()
        self._rate = 0.0
        self._next_index: int | None = None
        self._next_spectrum: int | None = None
        self._trackers: dict[str, AlarmTracker] = {}
        self._envelope_trackers: dict[str, AlarmTracker] = {}
        self._kernel: indicators.OrderKernel | None = None
        self._point: BaselinePoint | None = None
        self._speed_t: deque[float] = deque()  # sim time of each block's last sample (s)
        self._speed_hz: deque[float] = deque()  # the measured f_r then (Hz)

    # ------------------------------------------------------------------------------------------- control

    def baseline_point(self) -> BaselinePoint | None:
        """The baseline's operating point in use: the one nearest the measured head speed (None: no baseline)."""
        baseline = self.settings.baseline
        if baseline is None:
            return None
        if self._point is None:
            self._point = baseline.point_for(60.0 * self.rotation_hz)
        return self._point

    def limits_for(self, channel: str) -> AlarmLimits | None:
        """The alarm limits that judge `channel`'s velocity RMS: the baseline's at the current operating point,
        else the zone table's (settings.limits) for a translational channel; None: not judged."""
        point = self.baseline_point()
        if point is not None:
            limits = point.limits(channel, self.settings.limits)
            if limits is not None:
                return limits
        unit = self._units[self._channels.index(channel)] if channel in self._channels else LINEAR_UNIT
        return self.settings.limits if unit == LINEAR_UNIT else None

    def envelope_limits_for(self, channel: str) -> AlarmLimits:
        """The limits (dB) that judge `channel`'s envelope_db: the baseline's `envelope_db` alert/trip at the
        current operating point when it holds them, else settings.envelope_limits."""
        point = self.baseline_point()
        template = self.settings.envelope_limits
        base = point.channels.get(channel) if point is not None else None
        levels = base.indicators.get(ENVELOPE_INDICATOR) if base is not None else None
        if levels is None or not 0 < levels.alert <= levels.trip:
            return template
        return AlarmLimits(levels.alert, levels.trip, template.deadband, template.min_duration_s, template.latching)

    def set_rotation(self, rotation_hz: float) -> None:
        """The measured head speed f_r in Hz (NaN: unknown). The order kernel is rebuilt (~1.5 ms) when the
        speed changes by more than `speed_tolerance` (relative): the lines then move by < 5e-4 Hz at f_m."""
        if math.isnan(rotation_hz) or math.isnan(self.rotation_hz) or abs(
            rotation_hz - self.rotation_hz
        ) > self.speed_tolerance * abs(self.rotation_hz):
            self.rotation_hz = float(rotation_hz)
            self._point = None  # the baseline's operating point is chosen again

    def update_settings(self, settings: MonitorSettings) -> None:
        """New settings while running (thresholds, bands, windows); alarm levels are kept, windows refilled
        only if the buffer must grow."""
        settings.check()
        self.settings = settings
        self._point = None
        for tracker in self._trackers.values():
            tracker.limits = self.limits_for(tracker.channel) or settings.limits
        for tracker in self._envelope_trackers.values():
            tracker.limits = self.envelope_limits_for(tracker.channel)
        if self._ring is not None and self._capacity(self._rate) > self._ring.capacity:
            self._ring = None  # rebuilt (empty) with the next block
            self._next_index = None

    def reset_alarms(self) -> None:
        """Every channel back to OK (latched levels too), velocity and envelope."""
        for tracker in (*self._trackers.values(), *self._envelope_trackers.values()):
            tracker.reset()

    def levels(self) -> dict[str, int]:
        """Current alarm level per channel."""
        return {name: t.level for name, t in self._trackers.items()}

    def envelope_levels(self) -> dict[str, int]:
        """Current envelope alarm level per channel (channels analysed at least once)."""
        return {name: t.level for name, t in self._envelope_trackers.items()}

    # ------------------------------------------------------------------------------------------- data

    def feed(self, block: SensorBlock) -> MonitorUpdate:
        """Take one block; the indicators of every channel over the window that ends with it."""
        if len(block) == 0:
            return MonitorUpdate((), None, ())
        self._accept(block)
        assert self._ring is not None
        self._ring.append(np.asarray(block.data, dtype=np.float64))
        self._next_index = block.first_index + len(block)
        self.blocks += 1
        self._speed_t.append((self._next_index - 1) / self._rate)
        self._speed_hz.append(self.rotation_hz)
        horizon = self._speed_t[-1] - self._ring.capacity / self._rate - 1.0
        while self._speed_t and self._speed_t[0] < horizon:
            self._speed_t.popleft()
            self._speed_hz.popleft()
        conditions, events = self._conditions()
        spectra = self._spectra()
        if spectra is None:
            return MonitorUpdate(conditions, None, events)
        envelopes, envelope_events = self._envelopes(spectra)
        return MonitorUpdate(conditions, spectra, events, self._order_spectra(), envelopes, envelope_events)

    def _capacity(self, rate: float) -> int:
        s = self.settings
        return math.ceil(max(s.window_s, s.order_window_s, s.spectrum_record_s) * rate)

    def _accept(self, block: SensorBlock) -> None:
        names = tuple(c.name for c in block.channels)
        if self._ring is None or names != self._channels or block.sample_rate != self._rate:
            self._channels, self._rate = names, block.sample_rate
            self._points = tuple(c.point for c in block.channels)
            self._units = tuple(c.unit for c in block.channels)
            self._ring = SampleRing(len(names), self._capacity(block.sample_rate))
            self._trackers = {n: self._trackers.get(n) or AlarmTracker(n, self.settings.limits) for n in names}
            self._next_index = None
        if self._next_index is not None and block.first_index != self._next_index:
            self.lost_samples += max(block.first_index - self._next_index, 0)
            self._ring.clear()
        if self._ring.size == 0:
            self._next_spectrum = block.first_index + round(SEGMENT_S * self._rate)  # end index of the first PSD
            self._speed_t.clear()
            self._speed_hz.clear()

    def _conditions(self) -> tuple[tuple[ChannelCondition, ...], tuple[AlarmEvent, ...]]:
        assert self._ring is not None and self._next_index is not None
        s, fs = self.settings, self._rate
        n_window = max(round(s.window_s * fs), 1)
        x = self._ring.last(n_window)
        n = x.shape[1]
        if n < MIN_SAMPLES:
            return (), ()
        full = n >= n_window
        stats = indicators.time_stats(x)
        spec = indicators.window_spectrum(x, fs)
        lo, hi = s.velocity_band_hz
        velocity = 1000.0 * np.sqrt(spec.velocity_mean_square(lo, hi))
        bands = indicators.band_rms(spec, np.asarray(s.band_edges_hz))
        lines = indicators.order_lines(self.rotation_hz, s.mesh_teeth, s.rotation_orders, s.mesh_sidebands)
        xo = self._ring.last(round(s.order_window_s * fs))
        if lines.labels and (self._kernel is None or not self._kernel.matches(xo.shape[1], fs, lines.frequencies_hz)):
            self._kernel = indicators.order_kernel(xo.shape[1], fs, lines.frequencies_hz)
        orders = indicators.order_amplitudes(xo, fs, lines.frequencies_hz, self._kernel)
        t_s = (self._next_index - 1) / fs
        out, events = [], []
        for c, name in enumerate(self._channels):
            linear = self._units[c] == LINEAR_UNIT
            tracker = self._trackers[name]
            limits = self.limits_for(name)
            judged = limits is not None
            if limits is not None and full:
                tracker.limits = limits
                event = tracker.update(float(velocity[c]), t_s)
                if event is not None:
                    events.append(event)
            out.append(
                ChannelCondition(
                    channel=name,
                    point=self._points[c],
                    unit=self._units[c],
                    t_s=t_s,
                    window_s=n / fs,
                    first_sample_index=self._next_index - n,
                    samples=n,
                    rms=float(stats.rms[c]),
                    peak=float(stats.peak[c]),
                    crest_factor=float(stats.crest_factor[c]),
                    kurtosis=float(stats.kurtosis[c]),
                    velocity_rms=float(velocity[c]),
                    velocity_unit=velocity_unit(self._units[c]),
                    velocity_band_hz=(lo, hi),
                    band_edges_hz=tuple(s.band_edges_hz),
                    band_rms=tuple(float(v) for v in bands[c]),
                    rotation_hz=self.rotation_hz,
                    mesh_hz=s.mesh_teeth * self.rotation_hz,
                    order_labels=lines.labels,
                    order_frequencies_hz=tuple(float(f) for f in lines.frequencies_hz),
                    order_amplitude=tuple(float(a) for a in orders[c]),
                    zone=zone_of(float(velocity[c]), s.zone_table) if linear else "",
                    level=tracker.level if judged else 0,
                )
            )
        return tuple(out), tuple(events)

    def _spectra(self) -> SpectrumSet | None:
        assert self._ring is not None and self._next_index is not None
        s, fs = self.settings, self._rate
        if self._next_spectrum is None or self._next_index < self._next_spectrum:
            return None
        if self._ring.size < round(SEGMENT_S * fs):
            return None
        self._next_spectrum += max(round(s.spectrum_period_s * fs), 1)
        x = self._ring.last(round(s.spectrum_record_s * fs))
        n = x.shape[1]
        t_end = (self._next_index - 1) / fs
        spectra = tuple(
            welch_psd(Channel(name, self._points[c], "", self._units[c], fs, t_end - (n - 1) / fs, x[c]))
            for c, name in enumerate(self._channels)
        )
        n_dec, fs_dec = resampled_size(n, fs, DEFAULT_DECIMATE_HZ)
        averages = n_segments(n_dec, segment_length(n_dec, fs_dec), DEFAULT_OVERLAP)
        return SpectrumSet(t_end, n / fs, averages, spectra)

    def _envelopes(self, spectra: SpectrumSet) -> tuple[tuple[EnvelopeCondition, ...], tuple[AlarmEvent, ...]]:
        """Envelope indicators of the spectra's record per channel and their alarm level changes (none while
        f_r is unknown or with settings.envelope off)."""
        assert self._ring is not None
        s, fs = self.settings, self._rate
        lines = defect_lines(s.bearings, self.rotation_hz)
        if not s.envelope or not lines or (s.envelope_band_hz is not None and s.envelope_band_hz[0] >= fs / 2.0):
            return (), ()  # off, f_r unknown, or a fixed band at or above Nyquist: no envelope indicators
        band = None if s.envelope_band_hz is None else (s.envelope_band_hz[0], min(s.envelope_band_hz[1], fs / 2.0))
        x = self._ring.last(round(s.spectrum_record_s * fs))
        out, events = [], []
        for c, name in enumerate(self._channels):
            condition = channel_envelope(x[c], fs, name, self._points[c], spectra.t_s, lines, band)
            tracker = self._envelope_trackers.get(name)
            if tracker is None:
                tracker = self._envelope_trackers[name] = AlarmTracker(name, self.envelope_limits_for(name))
            tracker.limits = self.envelope_limits_for(name)
            event = tracker.update(condition.envelope_db, spectra.t_s)
            if event is not None:
                events.append(event)
            out.append(dataclasses.replace(condition, level=tracker.level))
        return tuple(out), tuple(events)

    def _order_spectra(self) -> SpectrumSet | None:
        """Order spectra of the last spectrum_record_s, resampled on the head angle (analysis/order_map.py):
        the mean of the map's rows of ORDER_REVS revolutions; None while f_r is unknown or the record spans
        fewer than ORDER_REVS revolutions. Values: peak amplitude per order (the channel's unit); the Spectrum's
        `frequencies` are orders (multiples of f_r)."""
        from roadheader_twin.analysis.order_map import order_map

        assert self._ring is not None and self._next_index is not None
        s, fs = self.settings, self._rate
        speed_t, speed_hz = np.asarray(self._speed_t), np.asarray(self._speed_hz)
        if speed_t.size < 2 or not np.all(np.isfinite(speed_hz)) or np.any(speed_hz <= 0):
            return None
        x = self._ring.last(round(s.spectrum_record_s * fs))
        n = x.shape[1]
        t0 = (self._next_index - n) / fs
        max_order = s.mesh_teeth + s.mesh_sidebands + 2.0
        maps = [order_map(row, fs, t0, speed_t, speed_hz, revs_per_segment=ORDER_REVS, max_order=max_order)
                for row in x]
        if maps[0].amplitude.shape[0] == 0:
            return None
        spectra = tuple(
            Spectrum(name, self._points[c], "", self._units[c], m.orders, m.amplitude.mean(axis=0), kind="order")
            for c, (name, m) in enumerate(zip(self._channels, maps, strict=True))
        )
        return SpectrumSet((self._next_index - 1) / fs, n / fs, int(maps[0].amplitude.shape[0]), spectra)
