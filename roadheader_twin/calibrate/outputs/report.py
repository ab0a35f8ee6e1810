"""DIR/report.html of a calibration: self-contained (PNG figures as base64 data URIs, inline CSS), opens offline.

Sections: the verdict (parameters with intervals and identifiability), before/after Table-2 statistics against
the reference, before/after PSDs against the reference spectrum or the paper's Table 3 points, the Table 3
matching, the convergence of the objective and of the parameters, the parameter correlations, the residual of
every entry, and the notes (assumptions, bounds reached, what stays unexplained). Numeric cells carry
data-key="<section>.<field>" as in the compare report.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from roadheader_twin.analysis.report import fmt_db, fmt_hz, fmt_stat
from roadheader_twin.analysis.spectra import db_reference_text, to_db
from roadheader_twin.calibrate.outputs.summary import mean_spectrum

if TYPE_CHECKING:
    from roadheader_twin.calibrate.outcome import CalibrationOutcome

FILE = "report.html"
PSD_XLIM = (0.5, 500.0)
STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:1em auto;color:#222}"
    "table{border-collapse:collapse;font-size:13px;margin:0.5em 0 1.5em}"
    "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}td.t{text-align:left}"
    "td.bad{background:#fbe3e3}td.good{background:#e3f4e3}figure{margin:1em 0}img{max-width:100%}"
    "figcaption{font-size:13px;color:#555}.note{background:#f6f6e8;padding:0.4em 0.8em}"
)


def _png(fig: Any) -> str:
    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _figure(fig: Any, caption: str) -> str:
    return (f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{_png(fig)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _cell(text: str, key: str | None = None, cls: str = "") -> str:
    attrs = (f' data-key="{html.escape(key)}"' if key else "") + (f' class="{cls}"' if cls else "")
    return f"<td{attrs}>{html.escape(text)}</td>"


def _ratio(value: float | None, reference: float | None) -> str:
    if value is None or reference is None or not reference:
        return "—"
    return f"{value / reference:.3f}"


def parameter_table(summary: dict[str, Any]) -> str:
    """Fitted value, start, range, standard error, 95 % interval and verdict of every parameter."""
    head = ("<tr><th>key</th><th>unit</th><th>start</th><th>value</th><th>std error</th><th>95 % interval</th>"
            "<th>range</th><th>scale</th><th>identifiable</th><th>why not</th></tr>")
    rows = []
    for key, p in summary["parameters"].items():
        se = "∞" if p["std_error"] is None else fmt_stat(p["std_error"])
        bound = " (at a bound)" if p["at_bound"] else ""
        rows.append("<tr>" + "".join([
            _cell(key, cls="t"), _cell(p["unit"], cls="t"), _cell(fmt_stat(p["start"]), "start"),
            _cell(fmt_stat(p["value"]) + bound, "value"), _cell(se, "std_error"),
            _cell(f"[{fmt_stat(p['ci95'][0])}, {fmt_stat(p['ci95'][1])}]", "ci95"),
            _cell(f"[{fmt_stat(p['lower'])}, {fmt_stat(p['upper'])}] ({p['range']})", "range"),
            _cell(p["scale"], cls="t"),
            _cell("yes" if p["identifiable"] else "no", "identifiable", "good" if p["identifiable"] else "bad"),
            _cell("; ".join(p["why_not"]), cls="t"),
        ]) + "</tr>")
    return f'<table id="parameters-table">{head}{"".join(rows)}</table>'


def statistics_table(summary: dict[str, Any]) -> str:
    """Before / after Table-2 statistics against the reference."""
    head = "<tr><th>channel</th><th>reference</th>" + "".join(
        f"<th>{q} ref</th><th>{q} before</th><th>{q} after</th><th>after/ref</th>"
        for q in ("RMS", "max", "variance")) + "</tr>"
    rows = []
    for channel, c in summary["channels"].items():
        cells = [_cell(channel, cls="t"), _cell(c["reference"], cls="t")]
        for q in ("rms", "max", "variance"):
            ref, before, after = c[f"reference_{q}"], c[f"{q}_before"], c[f"{q}_after"]
            cells += [_cell(fmt_stat(ref), f"reference_{q}"), _cell(fmt_stat(before), f"{q}_before"),
                      _cell(fmt_stat(after), f"{q}_after"), _cell(_ratio(after, ref), f"{q}_ratio")]
        rows.append(f'<tr data-channel="{html.escape(channel)}">' + "".join(cells) + "</tr>")
    return f'<table id="statistics-table">{head}{"".join(rows)}</table>'


def table3_section(summary: dict[str, Any]) -> str:
    """Which Table 3 points the twin shows within one E-T8 bin, before and after."""
    parts = []
    for channel, entry in summary["table3"].items():
        head = ("<tr><th>Table 3 f [Hz]</th><th>level [dB]</th><th>twin before [Hz]</th>"
                "<th>twin after [Hz]</th><th>after level [dB]</th><th>matched after</th></tr>")
        rows = []
        for before, after in zip(entry["before"], entry["after"], strict=True):
            twin_b, twin_a = before["twin"] or {}, after["twin"] or {}
            ok = after["twin"] is not None
            rows.append("<tr>" + "".join([
                _cell(fmt_hz(after["reference"]["frequency_hz"]), "reference.frequency_hz"),
                _cell(fmt_db(after["reference"]["level_db"]), "reference.level_db"),
                _cell(fmt_hz(twin_b.get("frequency_hz")), "before.frequency_hz"),
                _cell(fmt_hz(twin_a.get("frequency_hz")), "after.frequency_hz"),
                _cell(fmt_db(twin_a.get("level_db")), "after.level_db"),
                _cell("yes" if ok else "no", "matched", "good" if ok else "bad"),
            ]) + "</tr>")
        parts.append(f"<h3>{html.escape(channel)}: Table 3 points within one bin "
                     f"({fmt_hz(entry['tolerance_hz'])} Hz)</h3>"
                     f'<table id="table3-{html.escape(channel)}">{head}{"".join(rows)}</table>')
    return "".join(parts)


def psd_figures(outcome: CalibrationOutcome) -> list[str]:
    """Before / after seed-mean PSDs of every paired channel against the reference."""
    out: list[str] = []
    spectra = outcome.spectra
    if not all(r["status"] == "ok" for r in spectra["before"] + spectra["after"]):
        return out
    for target in outcome.problem.targets.channels:
        fig, ax = plt.subplots(figsize=(9, 4))
        for when, color in (("before", "0.6"), ("after", "C0")):
            s = mean_spectrum(spectra[when], target.channel)
            ax.semilogx(s.frequencies[1:], to_db(s.values[1:]), lw=0.8, color=color,
                        label=f"twin {when} (mean of {len(spectra[when])} seeds, Δf = {s.resolution:.3g} Hz)")
        if target.spectrum is not None:
            r = target.spectrum
            ax.semilogx(r.frequencies[1:], to_db(r.values[1:]), lw=0.8, color="C3", alpha=0.8,
                        label=f"reference {r.name}")
        if target.band_edges:
            ax.axvspan(target.band_edges[0], target.band_edges[-1], color="C2", alpha=0.06, label="fitted band")
        if target.peaks:
            ax.plot([p.frequency for p in target.peaks], [p.level_db for p in target.peaks], "r*", ms=9,
                    label="Table 3 points (no stated dB reference)")
        ax.set_xlim(*PSD_XLIM)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"PSD [dB], {db_reference_text()}", fontsize=8)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="lower left")
        ax.set_title(f"{target.channel} vs {target.label}", fontsize=9)
        out.append(_figure(fig, f"PSD {target.channel}: before and after calibration against the reference"))
    return out


def convergence_figure(summary: dict[str, Any], keys: Sequence[str]) -> str:
    """Objective of every evaluation and the best so far; the parameters' normalised path of the best."""
    history = summary["history"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
    idx = [h["evaluation"] for h in history if h["ok"]]
    chi2 = [h["chi2"] for h in history if h["ok"]]
    best: list[float] = list(np.minimum.accumulate(chi2)) if chi2 else []
    a1.semilogy(idx, chi2, ".", color="0.6", ms=4, label="evaluation")
    a1.semilogy(idx, best, "-", color="C0", label="best so far")
    a1.set_xlabel("evaluation")
    a1.set_ylabel("objective χ²")
    a1.grid(alpha=0.3, which="both")
    a1.legend(fontsize=8)
    params = summary["parameters"]
    record = math.inf
    path: list[tuple[int, list[float]]] = []
    for h in history:
        if h["ok"] and h["chi2"] < record:
            record = h["chi2"]
            path.append((h["evaluation"], [h["values"][k] for k in keys]))
    for j, key in enumerate(keys):
        p = params[key]
        lo, hi = p["lower"], p["upper"]
        if p["scale"] == "log":
            ys = [math.log(v[j] / lo) / math.log(hi / lo) for _, v in path]
        else:
            ys = [(v[j] - lo) / (hi - lo) for _, v in path]
        a2.step([e for e, _ in path], ys, where="post", label=key)
    a2.set_ylim(-0.05, 1.05)
    a2.set_xlabel("evaluation")
    a2.set_ylabel("best parameters, normalised to their range")
    a2.grid(alpha=0.3)
    a2.legend(fontsize=7)
    return _figure(fig, "convergence: objective per evaluation and the path of the best parameters")


def correlation_figure(summary: dict[str, Any]) -> str:
    """The parameter correlation matrix as a heat map with its numbers."""
    keys = summary["correlation"]["keys"]
    matrix = np.array([[np.nan if v is None else v for v in row] for row in summary["correlation"]["matrix"]],
                      dtype=np.float64)
    fig, ax = plt.subplots(figsize=(1.2 * len(keys) + 3, 1.0 * len(keys) + 2))
    image = ax.imshow(matrix, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(keys)), keys, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(keys)), keys, fontsize=8)
    for i in range(len(keys)):
        for j in range(len(keys)):
            text = "—" if not np.isfinite(matrix[i, j]) else f"{matrix[i, j]:.2f}"
            ax.text(j, i, text, ha="center", va="center", fontsize=8)
    fig.colorbar(image, ax=ax, shrink=0.8)
    return _figure(fig, "parameter correlations at the optimum (|r| > 0.95: not identifiable apart)")


def entries_table(summary: dict[str, Any]) -> str:
    """Every residual entry: its weight and its residual before and after."""
    head = ("<tr><th>entry</th><th>σ (fit)</th><th>seed scatter</th><th>residual before</th>"
            "<th>residual after</th></tr>")
    rows = "".join(
        "<tr>" + "".join([
            _cell(e["entry"], cls="t"), _cell(fmt_stat(e["sigma_fit"]), "sigma_fit"),
            _cell(fmt_stat(e["seed_scatter_start"]), "seed_scatter_start"),
            _cell(f"{e['residual_initial']:.2f}", "residual_initial"),
            _cell(f"{e['residual_final']:.2f}", "residual_final"),
        ]) + "</tr>"
        for e in summary["entries"]
    )
    return f'<table id="entries-table">{head}{rows}</table>'


def notes_of(outcome: CalibrationOutcome, summary: dict[str, Any]) -> list[str]:
    """What a reader must know: assumptions, bounds reached, what the fit leaves unexplained."""
    notes = list(summary["reference"]["notes"])
    notes.append(f"Reference uncertainty: {summary['reference']['sigma_rule']}.")
    notes.append(f"Step: accelerated step pinned at dt = {outcome.step['dt_s'] * 1e6:.4g} µs for every candidate "
                 f"(output every {outcome.step['output_every']}); the optimum's own controlled step "
                 + ("is the same." if outcome.step["same_at_optimum"] else
                    f"would be {outcome.step['dt_at_optimum_s'] * 1e6:.4g} µs."))
    at_bound = [k for k, p in summary["parameters"].items() if p["at_bound"]]
    if at_bound:
        notes.append(f"At a bound of its range: {', '.join(at_bound)} — the data pull it further than the range "
                     "allows; its interval is the local one and the fit is limited by the model or the range.")
    reduced = summary["objective"]["reduced_final"]
    if reduced is not None and reduced > 4.0:
        notes.append(f"The reduced χ² at the optimum is {reduced:.3g}: the calibrated twin does not explain the "
                     "reference within its noise; intervals are widened by √χ²_red.")
    for channel, entry in summary["table3"].items():
        if entry["unexplained_after_hz"]:
            notes.append(f"{channel}: Table 3 points without a twin peak within one bin after calibration: "
                         + ", ".join(f"{f:g} Hz" for f in entry["unexplained_after_hz"]) + ".")
    notes.append(summary["shell"] + ".")
    return notes


def write_report(outcome: CalibrationOutcome, summary: dict[str, Any], out_dir: Path) -> Path:
    """Write DIR/report.html."""
    keys = list(summary["parameters"])
    objective = summary["objective"]
    title = f"roadheader_twin calibration — {outcome.request.condition} vs {summary['reference']['name']}"
    parts = [
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{STYLE}</style></head><body><h1>{html.escape(title)}</h1>",
        f"<p>{summary['evaluations']} evaluations × {len(summary['seeds'])} seeds = {summary['runs']} runs of "
        f"{summary['duration_s']:g} s in {summary['wall_s']:.1f} s. Objective χ² "
        f'<span data-key="objective.initial">{objective["initial"]:.4g}</span> → '
        f'<span data-key="objective.final">{objective["final"]:.4g}</span> over {objective["entries"]} entries. '
        f"Optimizer: {html.escape(summary['optimizer']['message'])}</p>",
        "<h2>Fitted parameters</h2>", parameter_table(summary),
        "<h2>Statistics before and after (Table 2 style)</h2>", statistics_table(summary),
        f"<h2>Power spectral densities ({html.escape(db_reference_text())})</h2>", *psd_figures(outcome),
    ]
    if summary["table3"]:
        parts += ["<h2>Table 3 points</h2>", table3_section(summary)]
    parts += [
        "<h2>Convergence</h2>", convergence_figure(summary, keys),
        "<h2>Parameter correlations</h2>", correlation_figure(summary),
        "<h2>Residuals</h2>", entries_table(summary),
        '<h2>Notes</h2><div class="note"><ul>'
        + "".join(f"<li>{html.escape(n)}</li>" for n in notes_of(outcome, summary)) + "</ul></div>",
        f"<p>Objective: {html.escape(objective['definition'])}.</p></body></html>",
    ]
    path = out_dir / FILE
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
