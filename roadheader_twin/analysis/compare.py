"""Twin vs reference comparison: Table-2 statistics, Table-3 peaks, phase sections. Computes, writes nothing.

`compare` does the numbers (stats.py, spectra.py, peaks.py, poincare.py) and returns a ComparisonResult
(results.py) that report.write_report turns into report.html, the PNGs and stats.json; `run_compare` first
resolves the reference spec (`roadheader-twin compare SRC --reference paper|FILE --out DIR`).
Conventions: A-N8 statistics and PSD, E-T7 RMS, E-T8 tolerance for the paper's peaks, E-T5 f_m = z*f_r.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.analysis.envelope import analyse_envelope, envelope_lines
from roadheader_twin.analysis.peaks import Peak, candidate_lines, find_psd_peaks, label_frequency, match_peaks
from roadheader_twin.analysis.poincare import PhaseSection, phase_section
from roadheader_twin.analysis.reference import Reference, parse_reference_spec
from roadheader_twin.analysis.results import ChannelComparison, ComparisonResult
from roadheader_twin.analysis.spectra import (
    DEFAULT_DECIMATE_HZ,
    db_reference_text,
    n_segments,
    resampled_size,
    to_db,
    welch_psd,
)
from roadheader_twin.analysis.stats import DEFAULT_LOWPASS_HZ, ChannelStats, channel_stats
from roadheader_twin.core.channels import Channel, Spectrum

STAT_KEYS = ("max_abs", "variance", "rms")


def _ratio(twin: ChannelStats, ref: ChannelStats | None) -> dict[str, float] | None:
    if ref is None:
        return None
    return {k: getattr(twin, k) / getattr(ref, k) if getattr(ref, k) else math.nan for k in STAT_KEYS}


def _stat_dict(s: ChannelStats | None) -> dict[str, float] | None:
    return None if s is None else {k: float(getattr(s, k)) for k in STAT_KEYS}


def _level_at(spectrum: Spectrum, f: float) -> float:
    """PSD level in dB at frequency f (linear interpolation of the density)."""
    return float(to_db(np.asarray([np.interp(f, spectrum.frequencies, spectrum.values)]))[0])


def _n_averages(ch: Channel, spec: Spectrum, opts: Mapping[str, Any]) -> int:
    """Welch averages behind `spec` (record and segment length at the decimated rate)."""
    target = opts.get("decimate_to_hz", DEFAULT_DECIMATE_HZ)
    n, fs = len(ch.data), ch.sample_rate
    if target is not None:
        n, fs = resampled_size(n, fs, float(target))
    return n_segments(n, round(fs / spec.resolution), float(opts.get("overlap", 0.5)))


def state_pairs(states: Mapping[str, Channel]) -> list[tuple[Channel, Channel | None]]:
    """(displacement, velocity) pairs: "head.x" with "head.vx" (velocity None -> differentiate)."""
    pairs = []
    for name, ch in sorted(states.items()):
        point, _, coord = name.rpartition(".")
        if not point or coord.startswith(("v", "a")):
            continue
        pairs.append((ch, states.get(f"{point}.v{coord}")))
    return pairs


def _json_clean(obj: Any) -> Any:
    """NaN/inf -> None so that stats.json is strict JSON."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_clean(v) for v in obj]
    return obj


def compare(
    twin: list[Channel],
    reference: Reference,
    condition: RunCondition,
    *,
    state_channels: Mapping[str, Channel] | None = None,
    lowpass_hz: float | None = DEFAULT_LOWPASS_HZ,
    psd_options: Mapping[str, Any] | None = None,
    max_peaks: int = 12,
    envelope: bool = True,
) -> ComparisonResult:
    """Compare twin channels with `reference` for a run in `condition` (f_r, f_m, bearings, modes).

    With condition.mesh_reaches_lateral False (the twin run with eps_h = 0, MODEL.md section 3) the mesh lines
    f_m +- k f_r stay out of the labels of the twin's lateral channels, which that model cannot excite;
    measured spectra keep every line. psd_options: keyword arguments of spectra.welch_psd. `envelope`: the
    envelope analysis of every twin channel (kurtogram band, squared-envelope spectrum, BPFO/BPFI±f_r/BSF/FTF
    levels of both bearings: analysis.envelope, docs/faults.md)."""
    if not twin:
        raise ValueError("no twin channels to compare")
    opts = dict(psd_options or {})
    lines = candidate_lines(condition)
    lateral_lines = lines if condition.mesh_reaches_lateral else candidate_lines(condition, mesh=False)
    comparisons, stats_rows, peak_rows, envelope_rows = [], [], [], []
    defect_lines = envelope_lines(condition.bearings, condition.rotation_hz)
    for ch in twin:
        rc = reference.channels.get(ch.name)
        spec = welch_psd(ch, **opts)
        tpeaks = find_psd_peaks(spec, lines=lines if ch.direction.upper().endswith("RZ") else lateral_lines)
        ref_spec = rc.spectrum if rc and rc.spectrum else None
        if ref_spec is None and rc and rc.channel:
            ref_spec = welch_psd(rc.channel, **opts)
        tol = reference.bin_hz or max(spec.resolution, ref_spec.resolution if ref_spec else 0.0)
        if rc and rc.peaks:
            rpeaks = [
                Peak(p.frequency, p.level_db, p.prominence_db, *label_frequency(p.frequency, lines, tol))
                for p in rc.peaks
            ]
        elif ref_spec is not None:
            rpeaks = find_psd_peaks(ref_spec, lines=lines, max_peaks=max_peaks, tolerance_hz=tol)
        else:
            rpeaks = []
        analysis = analyse_envelope(ch.data, ch.sample_rate, defect_lines) if envelope else None
        if analysis is not None:
            envelope_rows.append({"channel": ch.name, "unit": f"({ch.unit})^2", **analysis.as_dict()})
        comparisons.append(
            ChannelComparison(ch, spec, tpeaks, rc.channel if rc else None, ref_spec, rpeaks, analysis)
        )
        tstats = channel_stats(ch)
        rstats = rc.stats if rc else None
        stats_rows.append({
            "channel": ch.name, "unit": ch.unit, "reference_label": rc.label if rc else None,
            "twin": _stat_dict(tstats),
            "twin_lowpass": _stat_dict(channel_stats(ch, lowpass_hz=lowpass_hz)) if lowpass_hz else None,
            "reference": _stat_dict(rstats), "ratio": _ratio(tstats, rstats),
        })
        matches = []
        for m in match_peaks(rpeaks, tpeaks, tol):
            d = m.as_dict()
            d["twin_level_at_reference_db"] = _level_at(spec, m.reference.frequency)
            matches.append(d)
        peak_rows.append({
            "channel": ch.name, "tolerance_hz": tol, "twin_resolution_hz": spec.resolution,
            "n_averages": _n_averages(ch, spec, opts),
            "twin": [p.as_dict() for p in tpeaks[:max_peaks]],
            "reference": [p.as_dict() for p in rpeaks], "matches": matches,
        })
    sections: list[tuple[str, PhaseSection]] = []
    for x, v in state_pairs(state_channels or {}):
        sections.append((x.name, phase_section(x, v, condition.rotation_hz)))
    notes = list(reference.notes) + list(condition.notes)
    if not condition.mesh_reaches_lateral:
        notes.append("The twin ran with eps_h = 0 (A-S3): its lateral channels cannot carry the spline mesh "
                     "frequency, so their peaks are not labelled f_m +- k f_r (MODEL.md section 3).")
    summary: dict[str, Any] = {
        "title": "roadheader_twin — twin vs " + reference.name,
        "generated_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "twin_source": condition.twin_source,
        "condition": condition.describe(),
        "provenance": condition.provenance,
        "reference": {"name": reference.name, "source": reference.source, "kind": reference.kind,
                      "bin_hz": reference.bin_hz, "notes": notes, "unmatched": list(reference.unmatched)},
        "conventions": {
            "stats": "max |a|; variance (ddof=0, mean removed); RMS = 'valid value' (E-T7)",
            "lowpass_hz": lowpass_hz,
            "psd": "Welch, Hann, density scaling (energy-corrected: integrates to the mean square), "
                   "FIR-decimated to 1 kHz, 50 % overlap (A-N8)",
            "db_reference": db_reference_text(),
            "peaks": "find_peaks, prominence >= 3 dB on 10*log10(PSD), 0.3-300 Hz, ranked by level (A-N8); "
                     "a mode matches within its load band +- zeta*f",
            "envelope": "fast kurtogram (Antoni 2007, 1/3-binary tree, ideal FFT bands) picks the band of highest "
                        "spectral kurtosis >= 3x the highest line wide and above it; Welch squared-envelope "
                        "spectrum (Hann, 0.25 Hz, 50 % overlap, amplitude-scaled, unit^2); a line's level is its "
                        "amplitude at the nearest bin over the median within +-5 Hz, dB",
            "natural_frequencies": [
                {"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio, "label": m.label,
                 "window_hz": list(m.window_hz)} for m in condition.modes
            ],
        },
        "stats": stats_rows,
        "peaks": peak_rows,
        "envelope": envelope_rows,
        "poincare": [{"state": n, "n_points": int(s.tk.size), "spread": s.spread()} for n, s in sections],
    }
    return ComparisonResult(_json_clean(summary), tuple(comparisons), tuple(sections))


def run_compare(
    twin_channels: list[Channel],
    state_channels: Mapping[str, Channel] | None,
    reference_spec: str,
    condition: RunCondition,
    *,
    mapping: Mapping[str, str | tuple[str, str]] | None = None,
    lowpass_hz: float | None = DEFAULT_LOWPASS_HZ,
    psd_options: Mapping[str, Any] | None = None,
    envelope: bool = True,
) -> ComparisonResult:
    """compare() against reference_spec "paper", "paper:<case>" or a measurement file; `mapping` pairs twin
    channel names with measured channel names or (point, direction)."""
    names = [(c.name, c.point, c.direction) for c in twin_channels]
    reference = parse_reference_spec(reference_spec, names, mapping)
    return compare(twin_channels, reference, condition, state_channels=state_channels, lowpass_hz=lowpass_hz,
                   psd_options=psd_options, envelope=envelope)
