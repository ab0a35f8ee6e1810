"""Characteristic frequency points of a PSD, as in the paper's Table 3 (A-N8), and their likely sources.

Peaks: `scipy.signal.find_peaks` on 10*log10(PSD) with prominence >= 3 dB, 0.3-300 Hz, ranked by level.
Labels: the likeliest candidate line within a tolerance (default one PSD bin). Candidates come from the run's
RunCondition: k*f_r (rotation harmonics), n*f_m +- k*f_r (spline mesh, f_m = z*f_r, and its sidebands), the
bearing varying-compliance lines N_b * r/(R+r) * f_r and harmonics (A-B1) and the linearised modes. A mode is
not a sharp line: it matches anywhere in its window (load band +- zeta*f, see condition.ModeLine) widened by
the tolerance. A peak that nothing explains is "unlabelled". With the paper's coarse bins (E-T8: 0.6514 Hz at
fp=6) several candidates often fall inside the tolerance; all of them are kept in `alternatives`. A run whose
configuration has faults on (docs/faults.md) adds their lines (BPFO, BPFI and its f_r sidebands, 1×f_r
unbalance or lost pick, mesh sidebands of spline wear) as kind "fault", the likeliest label within the tolerance.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import signal

from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.analysis.spectra import to_db
from roadheader_twin.core.channels import Spectrum

PEAK_BAND_HZ = (0.3, 300.0)  # A-N8
PEAK_PROMINENCE_DB = 3.0  # A-N8
PAPER_BIN_HZ = {"fp6": 0.6514, "fp10": 0.3223}  # E-T8
UNLABELLED = "unlabelled"


@dataclass(frozen=True)
class Line:
    """A candidate source: nominal frequency in Hz, label, kind (rotation, mesh, bearing, natural), and the
    band [low, high] in Hz it can show in (a point for sharp lines; the window of a mode)."""

    frequency: float
    label: str
    kind: str
    low: float | None = None
    high: float | None = None

    def distance(self, frequency: float) -> float:
        """Hz from `frequency` to the line's band (0 inside it)."""
        low = self.frequency if self.low is None else self.low
        high = self.frequency if self.high is None else self.high
        return max(low - frequency, frequency - high, 0.0)


@dataclass(frozen=True)
class Peak:
    """One characteristic point: frequency in Hz, level in dB (re 1 unit^2/Hz), prominence in dB, label."""

    frequency: float
    level_db: float
    prominence_db: float = float("nan")
    label: str = UNLABELLED
    alternatives: tuple[str, ...] = field(default=())

    def as_dict(self) -> dict[str, object]:
        """Plain dict for JSON."""
        return {
            "frequency_hz": self.frequency,
            "level_db": self.level_db,
            "prominence_db": self.prominence_db,
            "label": self.label,
            "alternatives": list(self.alternatives),
        }


def _k(k: int) -> str:
    return "" if k == 1 else f"{k}·"


KIND_PRIORITY = {"fault": -1, "natural": 0, "rotation": 1, "bearing": 2, "mesh": 3}


def candidate_lines(
    condition: RunCondition,
    *,
    max_rotation_order: int = 20,
    max_mesh_harmonic: int = 6,
    max_sideband: int = 10,
    max_bearing_harmonic: int = 3,
    f_max: float = PEAK_BAND_HZ[1] * 1.1,
    mesh: bool = True,
) -> list[Line]:
    """Every candidate line up to `f_max` Hz of a run in `condition`; `mesh=False` leaves out f_m +- k f_r
    (and the spline-wear lines, which are mesh lines too)."""
    fr, fm = condition.rotation_hz, condition.mesh_hz
    lines = [Line(k * fr, f"{_k(k)}f_r", "rotation") for k in range(1, max_rotation_order + 1)]
    for n in range(1, max_mesh_harmonic + 1 if mesh else 1):
        base = f"{_k(n)}f_m"
        lines.append(Line(n * fm, base, "mesh"))
        for k in range(1, max_sideband + 1):
            lines.append(Line(n * fm + k * fr, f"{base}+{_k(k)}f_r", "mesh"))
            lines.append(Line(n * fm - k * fr, f"{base}−{_k(k)}f_r", "mesh"))
    for bearing in condition.bearings:
        f_b = bearing.frequency(fr)
        name = f"f_{bearing.tag} ({bearing.n_rollers}·{bearing.cage_ratio:.4g}·f_r)"
        for n in range(1, max_bearing_harmonic + 1):
            lines.append(Line(n * f_b, f"{_k(n)}{name}", "bearing"))
    for mode in condition.modes:
        low, high = mode.window_hz
        lines.append(Line(mode.frequency_hz, mode.label, "natural", low, high))
    lines += [Line(hz, label, "fault") for hz, label, fault in condition.fault_lines if mesh or fault != "spline_wear"]
    return [ln for ln in lines if 0.0 < ln.frequency <= f_max]


def label_frequency(
    frequency: float, lines: Sequence[Line], tolerance_hz: float
) -> tuple[str, tuple[str, ...]]:
    """(likeliest label within `tolerance_hz`, all labels within it) or ("unlabelled", ()).

    Within the tolerance a configured fault's line is the likeliest source, then a mode of the model, a
    rotation order, a bearing line and last a mesh sideband (with f_r < 1 Hz the sidebands f_m +- k f_r fill
    the whole band around f_m, so they are only the answer when nothing else is near); ties go to the line
    whose nominal frequency is nearest.
    """
    near = sorted(
        (KIND_PRIORITY.get(ln.kind, len(KIND_PRIORITY)), abs(ln.frequency - frequency), i)
        for i, ln in enumerate(lines)
        if ln.distance(frequency) <= tolerance_hz
    )
    if not near:
        return UNLABELLED, ()
    labels = tuple(dict.fromkeys(lines[i].label for _, _, i in near))
    return labels[0], labels


def find_psd_peaks(
    spectrum: Spectrum,
    *,
    band_hz: tuple[float, float] = PEAK_BAND_HZ,
    prominence_db: float = PEAK_PROMINENCE_DB,
    max_peaks: int | None = None,
    lines: Sequence[Line] = (),
    tolerance_hz: float | None = None,
    db_reference: float = 1.0,
) -> list[Peak]:
    """Peaks of 10*log10(PSD) in `band_hz` with prominence >= `prominence_db`, highest level first.

    Each is labelled from `lines` within `tolerance_hz` (default: one bin of `spectrum`)."""
    f = spectrum.frequencies
    level = to_db(spectrum.values, db_reference)
    idx, props = signal.find_peaks(level, prominence=prominence_db)
    keep = (f[idx] >= band_hz[0]) & (f[idx] <= band_hz[1])
    idx, prom = idx[keep], np.asarray(props["prominences"])[keep]
    order = np.argsort(-level[idx], kind="stable")
    if max_peaks is not None:
        order = order[:max_peaks]
    tol = spectrum.resolution if tolerance_hz is None else tolerance_hz
    peaks = []
    for j in order:
        freq = float(f[idx[j]])
        label, alts = label_frequency(freq, lines, tol)
        peaks.append(Peak(freq, float(level[idx[j]]), float(prom[j]), label, alts))
    return peaks


@dataclass(frozen=True)
class PeakMatch:
    """A reference peak and the twin peak nearest to it within the tolerance (None if none)."""

    reference: Peak
    twin: Peak | None
    tolerance_hz: float

    @property
    def df_hz(self) -> float:
        """Twin minus reference frequency in Hz (nan if unmatched)."""
        return float("nan") if self.twin is None else self.twin.frequency - self.reference.frequency

    @property
    def ddb(self) -> float:
        """Twin minus reference level in dB (nan if unmatched or reference level unknown)."""
        return float("nan") if self.twin is None else self.twin.level_db - self.reference.level_db

    def as_dict(self) -> dict[str, object]:
        """Plain dict for JSON."""
        return {
            "reference": self.reference.as_dict(),
            "twin": None if self.twin is None else self.twin.as_dict(),
            "tolerance_hz": self.tolerance_hz,
            "df_hz": self.df_hz,
            "ddb": self.ddb,
        }


def match_peaks(reference: Sequence[Peak], twin: Sequence[Peak], tolerance_hz: float) -> list[PeakMatch]:
    """Pair each reference peak with the nearest twin peak within `tolerance_hz` (each twin peak used once,
    closest pairs first)."""
    pairs = sorted(
        (abs(t.frequency - r.frequency), i, j)
        for i, r in enumerate(reference)
        for j, t in enumerate(twin)
        if abs(t.frequency - r.frequency) <= tolerance_hz
    )
    chosen: dict[int, int] = {}
    used: set[int] = set()
    for _, i, j in pairs:
        if i not in chosen and j not in used:
            chosen[i] = j
            used.add(j)
    return [
        PeakMatch(r, twin[chosen[i]] if i in chosen else None, tolerance_hz) for i, r in enumerate(reference)
    ]
