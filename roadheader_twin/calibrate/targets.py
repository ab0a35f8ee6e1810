"""The reference of a calibration as features: the paper's Tables 2 and 3, or a measurement file.

`paper`: Table 2 (max, variance, RMS; E-T7) of the fp = 6 horizontal-cutting wall test and its Table 3 points.
The default pairing is head.ax <-> cutting head x, head.ay <-> cutting head y (analysis.reference); `--map
TWIN=cutting_head.x` (or .y, .z, cutting_arm.y) pairs another twin channel, e.g. a shell sensor point. Table 3
levels have no stated dB reference (analysis.reference), so they are reported, not fitted; with the boom's modes
(shell.boom, S-B1) their frequencies are: `mode_targets` pairs each mode with a Table 3 point of its plane.

A FILE: anything `compare` reads (io.lms.read_lms), channels paired as `compare` pairs them (analysis.reference:
`--map TWIN=MEASURED` by name, the others by point and direction). A time series gives Table-2 statistics and a
Welch PSD; a PSD or autopower (converted to a density) gives the PSD only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from roadheader_twin.analysis.peaks import PAPER_BIN_HZ, Peak, match_peaks
from roadheader_twin.analysis.reference import SENSOR_NOTE, SHELL_SENSOR_NOTE, paper_tables, parse_reference_spec
from roadheader_twin.calibrate.errors import CalibrationError
from roadheader_twin.calibrate.features import (
    BAND_LO_HZ,
    RESOLUTION_HZ,
    ChannelFeatures,
    FeatureSpec,
    band_grid,
    band_means,
    record_psd,
    twin_axis,
    windowed_max,
)
from roadheader_twin.core.channels import FloatArray, Spectrum, sensor_channels
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.config.boom_modes import boom_modes, loaded_mode_frequencies

PAPER = "paper"
PAPER_SPEED_RPM = 55.0  # the wall test ran at fp = 6, 55 r/min (§5)
PAPER_CASE = "horizontal_cutting"
PAPER_POINTS = {"cutting_head.x": ("cutting_head", "x"), "cutting_head.y": ("cutting_head", "y"),
                "cutting_head.z": ("cutting_head", "z"), "cutting_arm.y": ("cutting_arm", "y")}
DEFAULT_PAPER_MAP = {"head.ax": "cutting_head.x", "head.ay": "cutting_head.y"}
SHELL_PAPER_MAP = {"shell.ax": "cutting_head.x", "shell.ay": "cutting_head.y",  # the shell option (S-H1, S-H4)
                   "cutting_arm.ay": "cutting_arm.y"}
TOP_OF_BAND = 0.8  # of the reference's Nyquist frequency: above it the anti-alias filter shapes the PSD


@dataclass(frozen=True)
class ChannelTarget:
    """Reference features of one twin channel: statistics (linear), band means (linear), how to measure."""

    channel: str
    label: str
    rms: float | None = None
    max_abs: float | None = None
    variance: float | None = None
    band_edges: tuple[float, ...] = ()
    bands: FloatArray = field(default_factory=lambda: np.zeros(0), repr=False)
    spectrum: Spectrum | None = field(default=None, repr=False)
    record_s: float | None = None  # length of the reference's time record (None: unknown or a spectrum)
    sample_rate: float | None = None  # the reference time record's rate (the twin is resampled to it)
    peaks: tuple[Peak, ...] = ()
    max_window_s: float | None = None  # both maxima are means over windows this long (features.windowed_max)

    def features(self) -> ChannelFeatures:
        """How a worker measures the twin channel for this target."""
        return ChannelFeatures(self.channel, self.sample_rate, self.band_edges, self.max_window_s)


@dataclass(frozen=True)
class ModeTarget:
    """A boom mode (S-B1) and the Table 3 frequency it is fitted to; sigma_ln: half a bin over the frequency."""

    name: str
    target_hz: float
    sigma_ln: float


@dataclass(frozen=True)
class Targets:
    """Every paired channel of a reference, with where it came from and what was left out."""

    kind: str  # "paper" or "measurement"
    name: str
    source: str
    channels: tuple[ChannelTarget, ...]
    bin_hz: float | None = None  # Table 3 tolerance (E-T8), paper only
    notes: tuple[str, ...] = ()
    unmatched: tuple[str, ...] = ()
    modes: tuple[ModeTarget, ...] = ()  # the boom modes' Table 3 frequencies (paper, shell.boom on)

    def feature_spec(self, keep_psd: bool = False, psd_resolution_hz: float = RESOLUTION_HZ) -> FeatureSpec:
        """The FeatureSpec the workers measure the twin with (keep_psd: also the full PSD, for the report)."""
        return FeatureSpec(tuple(t.features() for t in self.channels), RESOLUTION_HZ, keep_psd, psd_resolution_hz,
                           tuple(m.name for m in self.modes))


def twin_channel_names(config: TwinConfig) -> list[tuple[str, str, str]]:
    """(name, point, direction) of the twin's acceleration channels (the sensor points of `config`)."""
    return [(c.name, c.point, c.direction) for c in sensor_channels(config)]


def _check_map_names(mapping: Mapping[str, str], names: Sequence[str]) -> None:
    for twin in mapping:
        if twin not in names:
            raise CalibrationError(f"--map {twin}={mapping[twin]}: the twin has no channel {twin!r} "
                                   f"(channels: {', '.join(names)})")


def paper_targets(config: TwinConfig, mapping: Mapping[str, str]) -> Targets:
    """Table 2 statistics and Table 3 points of the fp = 6 wall test, paired with twin channels."""
    if not math.isclose(config.drive.speed_rpm, PAPER_SPEED_RPM):
        raise CalibrationError(f"--reference paper: the paper's Tables 2-3 were measured at fp = 6, "
                               f"{PAPER_SPEED_RPM:g} r/min; the condition runs {config.drive.speed_rpm:g} r/min "
                               "(use --condition fp6)")
    names = [n for n, _, _ in twin_channel_names(config)]
    _check_map_names(mapping, names)
    for twin, paper in mapping.items():
        if paper not in PAPER_POINTS:
            raise CalibrationError(f"--map {twin}={paper}: the paper's Table 2 has {', '.join(PAPER_POINTS)}")
    shell_default = {t: p for t, p in SHELL_PAPER_MAP.items() if t in names}
    pairs = dict(mapping) if mapping else (shell_default or DEFAULT_PAPER_MAP)
    tables = paper_tables()["experiment"]
    table2 = tables["table2_time_domain"][PAPER_CASE]
    table3 = tables["table3_psd_points_Hz_dB"]
    channels = []
    for twin, paper in pairs.items():
        point, axis = PAPER_POINTS[paper]
        max_abs, variance, rms = (float(v) for v in table2[point][axis])
        points = tuple(Peak(float(f), float(db)) for f, db in table3.get(f"{point}_{axis}", []))
        label = f"paper {point.replace('_', ' ')} {axis} (Table 2{', 3' if points else ''})"
        channels.append(ChannelTarget(twin, label, rms, max_abs, variance, peaks=points))
    used = set(pairs.values())
    unmatched = tuple(f"{p} (Table 2, 3)" for p in PAPER_POINTS if p not in used)
    notes: tuple[str, ...] = (
        SHELL_SENSOR_NOTE if shell_default and not mapping else SENSOR_NOTE,
        "Table 3 gives no dB reference or PSD scaling: its points are reported (peak frequencies matched "
        f"within one E-T8 bin, {PAPER_BIN_HZ['fp6']} Hz), not fitted.",
    )
    modes = mode_targets(config)
    if modes:
        notes += ("The boom's modes (S-B1) are fitted to Table 3 frequencies: "
                  + ", ".join(f"{m.name} {m.target_hz:g} Hz" for m in modes) + " (sigma half a bin).",)
    return Targets(PAPER, f"paper {PAPER_CASE.replace('_', ' ')} (fp = 6)", str(paper_tables()["source"]),
                   tuple(channels), PAPER_BIN_HZ["fp6"], notes, unmatched, modes)


MODE_BAND_HZ = 20.0  # Table 3 points below it are boom-mode candidates (S-B1)
PLANE_POINTS = ("cutting_head_x", "cutting_head_y")  # the Table 3 rows of the x and y planes


def mode_targets(config: TwinConfig) -> tuple[ModeTarget, ...]:
    """Each boom mode (S-B1) paired with a Table 3 point of its plane below MODE_BAND_HZ, nearest pairs first,
    each point used once per plane; points within one E-T8 bin of f_r or 2 f_r (the load's lines) are left out.
    Empty without the boom."""
    if not (config.shell.enabled and config.shell.boom.enabled):
        return ()
    bin_hz = PAPER_BIN_HZ["fp6"]
    f_r = config.drive.speed_rpm / 60.0
    start = loaded_mode_frequencies(config)
    table3 = paper_tables()["experiment"]["table3_psd_points_Hz_dB"]
    out = []
    for plane, point in enumerate(PLANE_POINTS):
        candidates = [Peak(float(f), float(db)) for f, db in table3[point]
                      if f < MODE_BAND_HZ and min(abs(f - f_r), abs(f - 2 * f_r)) > bin_hz]
        modes = [m for m in boom_modes(config.shell.boom) if m.plane == plane]
        twin = [Peak(start[m.name], 0.0) for m in modes]
        for mode, match in zip(modes, match_peaks(twin, candidates, math.inf), strict=True):
            if match.twin is not None:
                f = match.twin.frequency
                out.append(ModeTarget(mode.name, f, 0.5 * bin_hz / f))
    return tuple(out)


def _band_top(spectrum: Spectrum, sample_rate: float | None, control_band_hz: float) -> float:
    top = float(spectrum.frequencies[-1]) if sample_rate is None else TOP_OF_BAND * sample_rate / 2.0
    return min(top, control_band_hz, float(twin_axis()[-1]) * TOP_OF_BAND)


def measurement_targets(config: TwinConfig, path: str, mapping: Mapping[str, str], duration: float) -> Targets:
    """Features of a measurement file's channels paired as compare pairs them; CalibrationError if none."""
    twin_names = twin_channel_names(config)
    _check_map_names(mapping, [n for n, _, _ in twin_names])
    reference = parse_reference_spec(path, twin_names, dict(mapping))
    if not reference.channels:
        raise CalibrationError(f"--reference {path}: no channel pairs with a twin channel (measured: "
                               f"{', '.join(reference.unmatched) or 'nothing'}); pair them with --map TWIN=MEASURED")
    channels: list[ChannelTarget] = []
    skipped: list[str] = []
    min_record_s = 1.0 / RESOLUTION_HZ
    for twin, ref in reference.channels.items():
        ch, spectrum = ref.channel, ref.spectrum
        rate = record = None
        stats = ref.stats
        if ch is not None:
            record, rate = ch.duration, ch.sample_rate
            if record < min_record_s:
                skipped.append(f"{ref.label}: {record:.3g} s is shorter than one {min_record_s:g} s Welch segment")
                continue
            spectrum = record_psd(ch)
        if spectrum is None or len(spectrum.frequencies) < 2:
            skipped.append(f"{ref.label}: no time record and no spectrum")
            continue
        low = max(BAND_LO_HZ, float(spectrum.frequencies[spectrum.frequencies > 0][0]))
        edges = band_grid(low, _band_top(spectrum, rate, config.integrator.control_band_hz),
                          [twin_axis(), spectrum.frequencies])
        bands = band_means(spectrum, edges) if edges else np.zeros(0)
        if edges and not (np.all(np.isfinite(bands)) and np.all(bands > 0)):
            skipped.append(f"{ref.label}: its PSD is zero or empty in the band {edges[0]:.3g}-{edges[-1]:.3g} Hz")
            continue
        rms = stats.rms if stats is not None else None
        if rms is not None and not rms > 0:
            skipped.append(f"{ref.label}: the record is all zeros")
            continue
        if rms is None and not edges:
            skipped.append(f"{ref.label}: its spectrum does not reach the band {BAND_LO_HZ:g}-"
                           f"{config.integrator.control_band_hz:g} Hz")
            continue
        window = max_abs = None
        if ch is not None and record is not None:
            window = min(duration, record)
            max_abs = windowed_max(ch.data, ch.sample_rate, window)
        channels.append(ChannelTarget(
            twin, ref.label, rms, max_abs, stats.variance if stats else None,
            edges, bands, spectrum, record, rate, max_window_s=window,
        ))
    if not channels:
        raise CalibrationError(f"--reference {path}: no usable data in the paired channels ({'; '.join(skipped)})")
    notes = reference.notes + tuple(f"not used: {s}" for s in skipped)
    return Targets("measurement", reference.name, reference.source, tuple(channels), None, notes,
                   reference.unmatched)


def load_targets(config: TwinConfig, spec: str, mapping: Mapping[str, str], duration: float) -> Targets:
    """`paper` or a measurement file, as calibration targets (one-line errors before any simulation).

    `duration` is the twin's analysed record: a measured maximum is taken over windows as long as the
    shorter of the two records, on both sides (features.windowed_max)."""
    if spec == PAPER:
        return paper_targets(config, mapping)
    if spec.startswith("paper:"):
        raise CalibrationError(f"--reference {spec}: calibrate fits the wall test only; use --reference paper")
    return measurement_targets(config, spec, mapping, duration)
