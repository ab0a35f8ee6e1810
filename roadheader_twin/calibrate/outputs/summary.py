"""DIR/calibration.json: parameters with intervals and verdicts, correlations, objective, channels, timing.

Also the pieces the report shares: the seed-mean spectra of the before/after runs and the Table 3 matching
(which of the paper's points the twin shows within one E-T8 bin).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from roadheader_twin.analysis.peaks import find_psd_peaks, match_peaks
from roadheader_twin.calibrate.objective import PAPER_SIGMA, SIGMA_FLOOR, weights_from
from roadheader_twin.calibrate.optimizer import FD_STEP, FTOL, GTOL, XTOL
from roadheader_twin.calibrate.parameters import shell_hook_status
from roadheader_twin.calibrate.task import feature_column
from roadheader_twin.calibrate.uncertainty import MAX_CORRELATION
from roadheader_twin.core.channels import FloatArray, Spectrum
from roadheader_twin.io.lms.common import point_direction_from_name
from roadheader_twin.sweep.task import Row

if TYPE_CHECKING:
    from roadheader_twin.calibrate.outcome import CalibrationOutcome

FILE = "calibration.json"
MAX_TWIN_PEAKS = 20

OBJECTIVE_TEXT = (
    "chi^2 = sum_k ((ln f_k - ln y_k) / sigma_k)^2 over the entries: ln RMS and ln max of each paired channel with "
    "statistics, ln band-mean PSD of each band where the reference has a spectrum; f_k is the mean over the "
    "seeds (common random numbers), sigma_k^2 = seed scatter^2 / N + sigma_ref^2 (docs/calibration.md)"
)


def mean_spectrum(rows: Sequence[Row], channel: str) -> Spectrum:
    """The seed-mean Welch PSD of a channel over rows measured with keep_psd."""
    values = np.mean([np.asarray(r[feature_column(channel, "psd")], dtype=np.float64) for r in rows], axis=0)
    freqs = np.asarray(rows[0][feature_column(channel, "psd_hz")], dtype=np.float64)
    point, direction = point_direction_from_name(channel)
    unit = "rad/s^2" if direction == "+RZ" else "m/s^2"
    return Spectrum(channel, point, direction, f"({unit})^2/Hz", freqs, values, "psd")


def table3_matches(outcome: CalibrationOutcome) -> dict[str, Any]:
    """Per channel with Table-3 points: each point, the twin peak within one bin before and after, or none."""
    bin_hz = outcome.problem.targets.bin_hz
    out: dict[str, Any] = {}
    if bin_hz is None:
        return out
    for target in outcome.problem.targets.channels:
        if not target.peaks or not all(r["status"] == "ok" for r in outcome.spectra["after"]):
            continue
        entry: dict[str, Any] = {"tolerance_hz": bin_hz}
        matches = {}
        for when in ("before", "after"):
            peaks = find_psd_peaks(mean_spectrum(outcome.spectra[when], target.channel), max_peaks=MAX_TWIN_PEAKS)
            matches[when] = match_peaks(target.peaks, peaks, bin_hz)
            entry[when] = [m.as_dict() for m in matches[when]]
        entry["matched_after_hz"] = [m.reference.frequency for m in matches["after"] if m.twin is not None]
        entry["unexplained_after_hz"] = [m.reference.frequency for m in matches["after"] if m.twin is None]
        out[target.channel] = entry
    return out


def _stat(rows: Sequence[Row], channel: str, name: str) -> float | None:
    if not rows or any(r["status"] != "ok" for r in rows):
        return None
    values = [float(r[feature_column(channel, name)]) for r in rows]
    if name == "rms":
        return math.sqrt(float(np.mean(np.square(values))))
    return float(np.mean(values))


def channel_table(outcome: CalibrationOutcome) -> dict[str, Any]:
    """Per paired channel: reference, before and after RMS / max / variance (after: seed means)."""
    before, after = outcome.spectra["before"], outcome.spectra["after"]
    out = {}
    for t in outcome.problem.targets.channels:
        out[t.channel] = {
            "reference": t.label,
            "reference_rms": t.rms, "rms_before": _stat(before, t.channel, "rms"),
            "rms_after": _stat(after, t.channel, "rms"),
            "reference_max": t.max_abs, "max_before": _stat(before, t.channel, "max"),
            "max_after": _stat(after, t.channel, "max"),
            "reference_variance": t.variance, "variance_before": _stat(before, t.channel, "variance"),
            "variance_after": _stat(after, t.channel, "variance"),
            "bands": len(t.bands),
        }
    return out


def _entries(outcome: CalibrationOutcome, sigma_start: FloatArray) -> list[dict[str, Any]]:
    start, best = outcome.start, outcome.fit.best
    targets = np.array([e.target_ln for e in outcome.problem.entries])
    final = (best.mean_ln - targets) / outcome.sigma_final
    return [
        {"entry": e.label(), "reference_ln": e.target_ln, "sigma_fit": float(sigma_start[k]),
         "sigma_at_optimum": float(outcome.sigma_final[k]), "seed_scatter_start": float(start.scatter[k]),
         "seed_scatter_optimum": float(best.scatter[k]), "residual_initial": float(start.residuals[k]),
         "residual_final": float(final[k])}
        for k, e in enumerate(outcome.problem.entries)
    ]


def calibration_summary(outcome: CalibrationOutcome) -> dict[str, Any]:
    """The content of calibration.json."""
    p, request = outcome.problem, outcome.request
    keys = [q.key for q in p.parameters]
    evaluations = len(outcome.history)
    sigma_fit = weights_from(p, outcome.start)
    m, n = len(p.entries), len(keys)
    final_chi2 = outcome.fit.best.chi2
    return {
        "parameters": {
            e.key: e.as_dict(q.unit, q.start, q.scale, q.range_source)
            for e, q in zip(outcome.estimates, p.parameters, strict=True)
        },
        "correlation": {"keys": keys, "matrix": outcome.covariance.correlation.tolist(),
                        "max_abs_for_identifiable": MAX_CORRELATION},
        "objective": {"initial": outcome.start.chi2, "final": final_chi2, "entries": m, "parameters": n,
                      "reduced_final": final_chi2 / (m - n) if m > n else None,
                      "covariance_scale": outcome.covariance.scale, "jacobian_rank": outcome.covariance.rank,
                      "definition": OBJECTIVE_TEXT},
        "channels": channel_table(outcome),
        "evaluations": evaluations,
        "runs": evaluations * len(p.seeds),
        "wall_s": outcome.wall_s,
        "time_per_evaluation_s": outcome.wall_s / evaluations if evaluations else None,
        "reference": {"spec": request.reference, "name": p.targets.name, "source": p.targets.source,
                      "kind": p.targets.kind, "notes": list(p.targets.notes), "unmatched": list(p.targets.unmatched),
                      "mapping": dict(request.mapping),
                      "sigma_rule": ("paper: assumed " + ", ".join(f"{k} {v:g}" for k, v in PAPER_SIGMA.items())
                                     + " (ln units, 1 sigma)") if p.targets.kind == "paper" else
                      "measurement: twin seed scatter x sqrt(T_twin / T_ref) (spectra: x 1)",
                      "sigma_floor": SIGMA_FLOOR},
        "condition": request.condition, "overrides": list(request.overrides), "seeds": list(p.seeds),
        "duration_s": p.duration, "step": outcome.step,
        "optimizer": {"method": "scipy.optimize.least_squares, trf, bounds [0, 1] in normalised coordinates",
                      "jacobian": f"forward differences, step {FD_STEP} (normalised), one batch per stencil",
                      "uncertainty_jacobian": f"central differences, step {FD_STEP}, at the optimum",
                      "ftol": FTOL, "xtol": XTOL, "gtol": GTOL, "max_steps": request.max_steps,
                      "status": outcome.fit.status, "message": outcome.fit.message,
                      "starts": [{"u0": u, "chi2_start": a, "chi2_end": b} for u, a, b in outcome.fit.fits]},
        "entries": _entries(outcome, sigma_fit),
        "table3": table3_matches(outcome),
        "history": [{"evaluation": c.index, "chi2": c.chi2 if c.ok else None, "ok": c.ok, "reason": c.reason,
                     "values": c.values} for c in outcome.history],
        "shell": shell_hook_status(),
    }
