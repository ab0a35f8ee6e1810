"""What the twin is compared with: measured channels from a file, or the paper's printed figures.

Paper reference (`load_paper_reference`): Table 2 (max, variance, RMS, E-T7) and Table 3 (PSD points in
Hz, dB) of the fp = 6 wall test, or the simulated peak lists of §4 (frequencies only, E-T8 bins).
Mapping: head.ax <-> cutting head x, head.ay <-> cutting head y. The paper's sensor sat on the
non-rotating cantilever shell near the head (§5.2, MODEL.md §3), not on the head; its z and the cutting
arm have no twin counterpart and are listed as unmatched. With the shell option (shell.enabled, S-H1) the twin
has that sensor: when its channels shell.ax/shell.ay are present the paper's cutting head x/y pair with them,
and the cutting arm y with cutting_arm.ay (SHELL_PAPER_CHANNELS), and the report says so.
File reference (`reference_from_measurement`): channels matched by point + direction (configurable).
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from roadheader_twin.analysis.peaks import PAPER_BIN_HZ, Peak
from roadheader_twin.analysis.spectra import HANN_ENBW_BINS
from roadheader_twin.analysis.stats import ChannelStats, channel_stats
from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.io.lms.common import Measurement, fail
from roadheader_twin.io.lms.reader import read_lms

PAPER_CHANNELS = {"head.ax": ("cutting_head", "x"), "head.ay": ("cutting_head", "y")}
SHELL_PAPER_CHANNELS = {"shell.ax": ("cutting_head", "x"), "shell.ay": ("cutting_head", "y"),
                        "cutting_arm.ay": ("cutting_arm", "y")}
SHELL_SENSOR_NOTE = (
    "Shell option on (shell.enabled, S-H1): the paper's cutting-head x/y are paired with the twin's shell.ax/"
    "shell.ay, the non-rotating cantilever shell at the spline end where the paper's sensor sat (§5.2), and "
    "its cutting arm y with cutting_arm.ay (S-H4); the head's own head.ax/head.ay are not compared. The "
    "paper's z direction has no twin counterpart."
)
SENSOR_NOTE = (
    "The paper's cutting-head accelerometer sat on the non-rotating cantilever shell close to the head "
    "(§5.2; MODEL.md §3), while the twin's head.ax/head.ay are the head's own lateral accelerations "
    "(eqs 29-30): expect the twin's levels to exceed the measured ones. The paper's z direction and the "
    "cutting-arm channel have no twin counterpart."
)
PAPER_CASES = ("horizontal_cutting", "no_load", "sim_fp6", "sim_fp10")
POINT_ALIASES = {"cutting_head": "head", "cuttinghead": "head", "head": "head", "cutting head": "head"}


@dataclass(frozen=True)
class RefChannel:
    """Reference data for one twin channel: label, Table-2 stats, Table-3 peaks, optional raw data."""

    label: str
    stats: ChannelStats | None = None
    peaks: tuple[Peak, ...] = ()
    channel: Channel | None = None
    spectrum: Spectrum | None = None


@dataclass(frozen=True)
class Reference:
    """A comparison target. `bin_hz`: tolerance for matching peak frequencies (one reference bin)."""

    name: str
    source: str
    kind: str  # "paper" or "measurement"
    channels: dict[str, RefChannel]
    bin_hz: float | None
    notes: tuple[str, ...] = ()
    unmatched: tuple[str, ...] = field(default=())


def paper_tables() -> dict[str, Any]:
    """The package data file roadheader_twin/data/paper_tables.yaml as a dict."""
    text = importlib.resources.files("roadheader_twin").joinpath("data/paper_tables.yaml").read_text("utf-8")
    data: dict[str, Any] = yaml.safe_load(text)
    return data


def _paper_stats(triple: list[float]) -> ChannelStats:
    max_abs, variance, rms = (float(v) for v in triple)
    return ChannelStats(max_abs=max_abs, variance=variance, rms=rms, mean=float("nan"), n=0)


def paper_pairing(shell: bool) -> dict[str, tuple[str, str]]:
    """Twin channel -> (paper point, axis): the shell's channels when the twin has them, else the head's."""
    return SHELL_PAPER_CHANNELS if shell else PAPER_CHANNELS


def load_paper_reference(case: str = "horizontal_cutting", shell: bool = False) -> Reference:
    """Paper figures: case "horizontal_cutting" (Tables 2+3), "no_load" (Table 2) or "sim_fp6"/"sim_fp10"
    (simulated peak lists of §4, no levels). Tolerance: the E-T8 bin of the condition. shell: pair the
    measured channels with the shell's sensor points (S-H1, SHELL_PAPER_CHANNELS)."""
    tables = paper_tables()
    exp = tables["experiment"]
    bin_fp6 = PAPER_BIN_HZ["fp6"]  # E-T8; the wall test ran at fp = 6, 55 r/min
    if case in ("horizontal_cutting", "no_load"):
        t2 = exp["table2_time_domain"][case]
        t3 = exp["table3_psd_points_Hz_dB"] if case == "horizontal_cutting" else {}
        chans = {}
        for twin_name, (point, axis) in paper_pairing(shell).items():
            pts = t3.get(f"{point}_{axis}", [])
            chans[twin_name] = RefChannel(
                label=f"{point.replace('_', ' ')} {axis} (Table 2{', 3' if pts else ''})",
                stats=_paper_stats(t2[point][axis]),
                peaks=tuple(Peak(float(f), float(db)) for f, db in pts),
            )
        unmatched = ["cutting head z (Table 2" + (", 3)" if t3 else ")")]
        if not shell:
            unmatched.append("cutting arm y (Table 2" + (", 3)" if t3 else ")"))
        notes = (
            SHELL_SENSOR_NOTE if shell else SENSOR_NOTE,
            "Table 3 gives no dB reference or PSD scaling; level differences are indicative only.",
            f"Peak frequencies matched within one E-T8 bin, {bin_fp6} Hz (fp = 6, ~1.5 s FFT records).",
        )
        return Reference(f"paper {case.replace('_', ' ')}", tables["source"], "paper", chans, bin_fp6,
                         notes, tuple(unmatched))
    if case in ("sim_fp6", "sim_fp10"):
        fp = case.removeprefix("sim_")
        lists = tables["simulated_psd_peaks_Hz"][fp]
        chans = {
            name: RefChannel(label=f"simulated x_h/y_h {axis} (§4 text)",
                             peaks=tuple(Peak(float(f), float("nan")) for f in lists[axis]))
            for name, (_pt, axis) in paper_pairing(shell).items() if _pt == "cutting_head"
        }
        bin_hz = PAPER_BIN_HZ[fp]
        sim_notes = (f"§4 simulated peak list, frequencies only; E-T8 bin {bin_hz} Hz as tolerance.",)
        return Reference(f"paper simulation {fp}", tables["source"], "paper", chans, bin_hz, sim_notes)
    raise ValueError(f"unknown paper case {case!r} ({', '.join(PAPER_CASES)})")


def _norm_point(point: str) -> str:
    p = point.strip().lower()
    return POINT_ALIASES.get(p, p)


def reference_from_measurement(
    measurement: Measurement,
    twin_names: list[tuple[str, str, str]],
    mapping: Mapping[str, str | tuple[str, str]] | None = None,
) -> Reference:
    """Reference from a measurement file. `twin_names`: (name, point, direction) of each twin channel;
    `mapping` twin name -> measured channel name or (point, direction); default: same point+direction
    (cutting_head == head)."""
    by_name = {c.name: c for c in measurement.channels}
    by_pd = {(_norm_point(c.point), c.direction.upper()): c for c in measurement.channels}
    converted = [s.name for s in measurement.spectra if s.kind == "autopower"]
    spec_pd = {(_norm_point(s.point), s.direction.upper()): as_density(s) for s in measurement.spectra}
    chans: dict[str, RefChannel] = {}
    used: set[str] = set()
    for name, point, direction in twin_names:
        target = (mapping or {}).get(name, (point, direction))
        if isinstance(target, str):
            spectra_by_name = {s.name: as_density(s) for s in measurement.spectra}
            if target not in by_name and target not in spectra_by_name:
                raise fail(measurement.path, f"mapping {name} -> {target!r}: no such channel or spectrum")
            ch: Channel | None = by_name.get(target)
            spec = spectra_by_name.get(target) if ch is None else None
        else:
            key = (_norm_point(target[0]), target[1].upper())
            ch, spec = by_pd.get(key), spec_pd.get(key)
        src: Channel | Spectrum | None = ch if ch is not None else spec
        if src is None:
            continue
        chans[name] = RefChannel(label=f"{src.name} ({src.point} {src.direction})",
                                 stats=channel_stats(ch) if ch else None, channel=ch, spectrum=spec)
        used.add(src.name)
    names = [c.name for c in measurement.channels] + [s.name for s in measurement.spectra]
    unmatched = tuple(n for n in names if n not in used)
    notes: tuple[str, ...] = ("Measured channels matched to the twin by point and direction (cutting_head == head).",)
    if converted:
        notes += (f"Autopower spectra ({', '.join(converted)}) converted to PSDs by dividing by the Hann "
                  "window's noise bandwidth 1.5·Δf (the Test.Lab default window; check the export's window).",)
    return Reference(f"measurement {measurement.path.name}", str(measurement.path), "measurement", chans,
                     None, notes, unmatched)


def as_density(spectrum: Spectrum) -> Spectrum:
    """A PSD in unit^2/Hz: autopowers (unit^2 per line) are divided by the Hann noise bandwidth 1.5 df."""
    if spectrum.kind != "autopower":
        return spectrum
    bandwidth = HANN_ENBW_BINS * spectrum.resolution
    unit = spectrum.unit if spectrum.unit.endswith("/Hz") else f"{spectrum.unit}/Hz"
    return Spectrum(spectrum.name, spectrum.point, spectrum.direction, unit, spectrum.frequencies,
                    spectrum.values / bandwidth, "psd")


def parse_reference_spec(
    spec: str, twin_names: list[tuple[str, str, str]],
    mapping: Mapping[str, str | tuple[str, str]] | None = None,
) -> Reference:
    """"paper" (= paper:horizontal_cutting), "paper:<case>", or a measurement file path."""
    shell = any(name in SHELL_PAPER_CHANNELS for name, _, _ in twin_names)  # the twin runs with its shell
    if spec == "paper":
        return load_paper_reference(shell=shell)
    if spec.startswith("paper:"):
        return load_paper_reference(spec.removeprefix("paper:"), shell=shell)
    return reference_from_measurement(read_lms(Path(spec)), twin_names, mapping)
