"""The files of a comparison (see compare.py): the plots (matplotlib, Agg), stats.json and report.html.

`write_report(result, out_dir)` writes them all from a ComparisonResult.

The HTML embeds every PNG as a base64 data URI and uses inline CSS only, so it opens offline.
Numbers are printed as: statistics 4 significant digits, frequencies 3 decimals (Hz), levels 1 decimal (dB).
Every numeric cell carries data-key="<section>.<field>" so that tests and tools can read the tables back.
"""

from __future__ import annotations

import base64
import html
import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from roadheader_twin.analysis.peaks import UNLABELLED
from roadheader_twin.analysis.poincare import PhaseSection
from roadheader_twin.analysis.results import ChannelComparison, ComparisonResult
from roadheader_twin.analysis.spectra import db_reference_text, to_db

STATS_JSON = "stats.json"
REPORT_HTML = "report.html"

PSD_XLIM = (0.25, 500.0)
N_PEAK_ANNOTATIONS = 6


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")


def fmt_stat(x: float | None) -> str:
    """Statistics: 4 significant digits."""
    return "—" if x is None else f"{x:.4g}"


def fmt_hz(x: float | None) -> str:
    """Frequencies in Hz: 3 decimals."""
    return "—" if x is None else f"{x:.3f}"


def fmt_db(x: float | None) -> str:
    """Levels in dB: 1 decimal."""
    return "—" if x is None else f"{x:.1f}"


def _save(fig: Any, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


def plot_time(cmp: ChannelComparison, path: Path) -> str:
    """Time history of the twin channel, with the measured one below it on the same scale."""
    rows = 2 if cmp.ref_channel is not None else 1
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.6 * rows), sharey=True, squeeze=False)
    series = [("twin", cmp.twin)] + ([("measured", cmp.ref_channel)] if cmp.ref_channel is not None else [])
    for ax, (who, ch) in zip(axes[:, 0], series, strict=True):
        ax.plot(ch.times(), ch.data, lw=0.4, color="C0" if who == "twin" else "C3")
        ax.set_title(f"{who}: {ch.name} ({ch.point} {ch.direction})", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"[{ch.unit}]")
        ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_psd(cmp: ChannelComparison, path: Path) -> str:
    """Twin PSD in dB with the measured PSD and/or the paper's Table-3 points overlaid; top peaks labelled."""
    fig, ax = plt.subplots(figsize=(9, 4))
    s = cmp.twin_spectrum
    ax.semilogx(s.frequencies[1:], to_db(s.values[1:]), lw=0.8, color="C0",
                label=f"twin {s.name} (Δf = {s.resolution:.3g} Hz)")
    if cmp.ref_spectrum is not None:
        r = cmp.ref_spectrum
        ax.semilogx(r.frequencies[1:], to_db(r.values[1:]), lw=0.8, color="C3", alpha=0.8,
                    label=f"measured {r.name} (Δf = {r.resolution:.3g} Hz)")
    pts = [(p.frequency, p.level_db) for p in cmp.ref_peaks if np.isfinite(p.level_db)]
    if pts and cmp.ref_spectrum is None:
        f, db = zip(*pts, strict=True)
        ax.plot(f, db, "r*", ms=9, label="reference points (Table 3)")
    elif not pts and cmp.ref_peaks:
        for p in cmp.ref_peaks:
            ax.axvline(p.frequency, color="C3", ls=":", lw=0.8)
        ax.plot([], [], color="C3", ls=":", label="reference peak frequencies")
    labelled = [p for p in cmp.twin_peaks if p.label != UNLABELLED] or cmp.twin_peaks
    for p in labelled[:N_PEAK_ANNOTATIONS]:
        ax.annotate(f"{p.frequency:.2f} Hz\n{p.label}", (p.frequency, p.level_db), fontsize=6,
                    xytext=(0, 6), textcoords="offset points", ha="center")
    ax.set_xlim(*PSD_XLIM)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"PSD [dB], {db_reference_text(cmp.twin.unit)}", fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="lower left")
    return _save(fig, path)


def plot_phase(name: str, sec: PhaseSection, path: Path) -> str:
    """Phase portrait (x, dx/dt) and once-per-revolution Poincaré section (paper Figs 5-6)."""
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.8))
    a1.plot(sec.x, sec.v, lw=0.3, color="C0")
    a1.set_title(f"phase portrait {name}", fontsize=9)
    a2.plot(sec.xk, sec.vk, "k*", ms=5)
    a2.set_title(f"Poincaré section, 1/rev ({sec.tk.size} points)", fontsize=9)
    for ax in (a1, a2):
        ax.set_xlabel(f"{name}")
        ax.set_ylabel(f"d{name}/dt")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(style="sci", scilimits=(-3, 3))
    a2.set_xlim(a1.get_xlim())  # same scale as the portrait: a period-1 motion shows as one point
    a2.set_ylim(a1.get_ylim())
    return _save(fig, path)


ENVELOPE_SPAN = 1.25  # the envelope plot runs to 1.25 x the highest defect line


def plot_envelope(cmp: ChannelComparison, path: Path) -> str:
    """Fast kurtogram with the chosen band (left) and the squared-envelope spectrum of that band with the
    BPFO / BPFI ± f_r / BSF / FTF lines of both bearings labelled (right)."""
    env = cmp.envelope
    assert env is not None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [1, 1.6]})
    lo, hi = env.band.band_hz
    if env.kurtogram is not None:
        k = env.kurtogram
        a1.imshow(k.image(), aspect="auto", origin="upper", cmap="viridis", interpolation="nearest",
                  extent=(0.0, k.sample_rate / 2.0, len(k.levels) - 0.5, -0.5))
        a1.set_yticks(range(len(k.levels)), [f"{lv:.1f}" for lv in k.levels], fontsize=6)
        a1.add_patch(Rectangle((lo, k.levels.index(env.band.level) - 0.5), hi - lo, 1.0, fill=False,
                                   color="r", lw=1.2))
        a1.set_ylabel("level")
    a1.set_title(f"kurtogram: band {lo:.0f}-{hi:.0f} Hz, K = {env.band.kurtosis:.2f}", fontsize=9)
    a1.set_xlabel("frequency [Hz]")
    f, amp = env.spectrum
    top = max((lv.line.frequency_hz for lv in env.levels), default=f[-1] / ENVELOPE_SPAN) * ENVELOPE_SPAN
    sel = (f > 0) & (f <= top)
    a2.plot(f[sel], amp[sel], lw=0.7, color="C0")
    styles = {"b1": "C1", "b2": "C2"}
    for lv in env.levels:
        colour = styles.get(lv.line.bearing, "C3")
        dashed = "f_r" in lv.line.kind or lv.line.kind == "FTF"
        a2.axvline(lv.line.frequency_hz, color=colour, lw=0.6, ls=":" if dashed else "--", alpha=0.8)
        a2.annotate(f"{lv.line.label} {lv.level_db:+.1f} dB" if np.isfinite(lv.level_db) else lv.line.label,
                    (lv.line.frequency_hz, 1.0), xycoords=("data", "axes fraction"), rotation=90, fontsize=5,
                    va="top", ha="right", color=colour)
    a2.set_xlim(0.0, top)
    a2.set_xlabel("envelope frequency [Hz]")
    a2.set_ylabel(f"squared envelope [({cmp.twin.unit})^2]", fontsize=8)
    a2.set_title(f"envelope spectrum {cmp.twin.name} (Δf = {f[1] - f[0]:.3g} Hz, {env.averages} averages)",
                 fontsize=9)
    a2.grid(alpha=0.3)
    return _save(fig, path)


def write_figures(
    comparisons: Sequence[ChannelComparison], sections: Sequence[tuple[str, PhaseSection]], out: Path
) -> dict[str, str]:
    """Write every PNG into `out`; returns {figure key: file name}."""
    figs: dict[str, str] = {}
    for c in comparisons:
        figs[f"time:{c.twin.name}"] = plot_time(c, out / f"time_{_slug(c.twin.name)}.png")
        figs[f"psd:{c.twin.name}"] = plot_psd(c, out / f"psd_{_slug(c.twin.name)}.png")
        if c.envelope is not None:
            figs[f"envelope:{c.twin.name}"] = plot_envelope(c, out / f"envelope_{_slug(c.twin.name)}.png")
    for name, sec in sections:
        figs[f"phase:{name}"] = plot_phase(name, sec, out / f"phase_{_slug(name)}.png")
    return figs


# ---------------------------------------------------------------- HTML
_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:1em auto;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}"
    "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#eee}"
    "td.t{text-align:left}img{max-width:100%}.note{background:#f6f6e8;padding:0.4em 0.8em}"
)


def _cell(text: str, key: str | None = None, cls: str = "") -> str:
    attrs = (f' data-key="{html.escape(key)}"' if key else "") + (f' class="{cls}"' if cls else "")
    return f"<td{attrs}>{html.escape(text)}</td>"


def _stats_table(rows: list[dict[str, Any]]) -> str:
    head = ("<tr><th>twin channel</th><th>unit</th><th>reference</th>"
            + "".join(f"<th>{w} {q}</th>" for w in ("twin", "ref", "twin/ref")
                      for q in ("max", "variance", "RMS"))
            + "<th>twin RMS, low-passed</th></tr>")
    body = []
    for r in rows:
        cells = [_cell(r["channel"], cls="t"), _cell(r["unit"], cls="t"),
                 _cell(r["reference_label"] or "—", cls="t")]
        for sect in ("twin", "reference", "ratio"):
            vals = r[sect] or {}
            cells += [_cell(fmt_stat(vals.get(k)), f"{sect}.{k}") for k in ("max_abs", "variance", "rms")]
        lp = r["twin_lowpass"] or {}
        cells.append(_cell(fmt_stat(lp.get("rms")), "twin_lowpass.rms"))
        body.append(f'<tr data-channel="{html.escape(r["channel"])}">' + "".join(cells) + "</tr>")
    return f'<table id="stats-table">{head}{"".join(body)}</table>'


def _peak_tables(row: dict[str, Any]) -> str:
    ch = html.escape(row["channel"])
    head = ("<tr><th>ref f [Hz]</th><th>ref level [dB]</th><th>ref label</th><th>twin f [Hz]</th>"
            "<th>twin level [dB]</th><th>Δf [Hz]</th><th>ΔdB</th><th>twin level at ref f [dB]</th>"
            "<th>twin label</th></tr>")
    body = []
    for m in row["matches"]:
        ref, tw = m["reference"], m["twin"] or {}
        body.append("<tr>" + "".join([
            _cell(fmt_hz(ref["frequency_hz"]), "reference.frequency_hz"),
            _cell(fmt_db(ref["level_db"]), "reference.level_db"), _cell(ref["label"], cls="t"),
            _cell(fmt_hz(tw.get("frequency_hz")), "twin.frequency_hz"),
            _cell(fmt_db(tw.get("level_db")), "twin.level_db"),
            _cell(fmt_hz(m["df_hz"]), "df_hz"), _cell(fmt_db(m["ddb"]), "ddb"),
            _cell(fmt_db(m["twin_level_at_reference_db"]), "twin_level_at_reference_db"),
            _cell(tw.get("label", "unmatched"), cls="t"),
        ]) + "</tr>")
    out = (f"<h3>{ch}: reference points (matched within {fmt_hz(row['tolerance_hz'])} Hz)</h3>"
           f'<table id="peaks-{_slug(row["channel"])}">{head}{"".join(body)}</table>') if body else ""
    thead = ("<tr><th>rank</th><th>f [Hz]</th><th>level [dB]</th><th>prominence [dB]</th><th>label</th>"
             "<th>other candidates in tolerance</th></tr>")
    tbody = "".join(
        "<tr>" + "".join([
            _cell(str(i + 1)), _cell(fmt_hz(p["frequency_hz"]), "frequency_hz"),
            _cell(fmt_db(p["level_db"]), "level_db"), _cell(fmt_db(p["prominence_db"]), "prominence_db"),
            _cell(p["label"], cls="t"), _cell(", ".join(p["alternatives"][1:]), cls="t"),
        ]) + "</tr>"
        for i, p in enumerate(row["twin"])
    )
    return out + (f"<h3>{ch}: twin characteristic points (Δf = {fmt_hz(row['twin_resolution_hz'])} Hz, "
                  f"{row['n_averages']} averages, labels within one twin bin; a mode within its load band ± ζf)</h3>"
                  f'<table id="twin-peaks-{_slug(row["channel"])}">{thead}{tbody}</table>')


def _envelope_table(row: dict[str, Any]) -> str:
    """One channel's defect lines: label, frequency, peak amplitude, level above the median (dB)."""
    ch = html.escape(row["channel"])
    lo, hi = row["band_hz"]
    head = "<tr><th>line</th><th>f [Hz]</th><th>amplitude</th><th>level [dB]</th></tr>"
    body = "".join(
        "<tr>" + "".join([
            _cell(ln["label"], cls="t"), _cell(fmt_hz(ln["frequency_hz"]), "frequency_hz"),
            _cell(fmt_stat(ln["amplitude"]), "amplitude"), _cell(fmt_db(ln["level_db"]), "level_db"),
        ]) + "</tr>"
        for ln in row["lines"]
    )
    return (f"<h3>{ch}: band {fmt_hz(lo)}-{fmt_hz(hi)} Hz (kurtogram level {fmt_stat(row['kurtogram_level'])}, "
            f"K = {fmt_stat(row['kurtosis'])}), Δf = {fmt_hz(row['resolution_hz'])} Hz, {row['averages']} averages,"
            f" amplitude in {html.escape(row['unit'])}</h3>"
            f'<table id="envelope-{_slug(row["channel"])}">{head}{body}</table>')


def _img(out: Path, name: str, alt: str) -> str:
    data = base64.b64encode((out / name).read_bytes()).decode("ascii")
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"><figcaption>' \
           f"{html.escape(alt)}</figcaption></figure>"


def _imgs(out: Path, figs: dict[str, str], kind: str, caption: str) -> list[str]:
    return [
        _img(out, v, f"{caption} {k.split(':', 1)[1]}") for k, v in figs.items() if k.startswith(kind + ":")
    ]


def _provenance_section(provenance: dict[str, Any] | None) -> list[str]:
    """'How this condition was made': the condition file's provenance block (config.provenance), if any."""
    if not provenance:
        return []
    rows = "".join(
        f"<tr><th>{html.escape(str(k))}</th>"
        f"{_cell(v if isinstance(v, str) else json.dumps(v, ensure_ascii=False), cls='t')}</tr>"
        for k, v in provenance.items()
    )
    return [f'<h2>How this condition was made</h2><table id="provenance-table">{rows}</table>']


def write_html(result: dict[str, Any], out: Path) -> Path:
    """Write out/report.html from the stats.json content and the PNGs already in `out`."""
    ref, conv, cond = result["reference"], result["conventions"], result["condition"]
    cond_rows = "".join(
        f"<tr><th>{html.escape(str(k))}</th>{_cell(f'{v:.6g}' if isinstance(v, float) else str(v), cls='t')}</tr>"
        for k, v in cond.items()
    )
    notes = [*ref["notes"], f"PSD: {conv['psd']}.", f"dB reference: {conv['db_reference']}.",
             f"Peaks: {conv['peaks']}.", f"Statistics: {conv['stats']}; low-pass {conv['lowpass_hz']} Hz "
             "zero-phase (A-N8).",
             "E-T8: the paper's simulated peak lists sit on a 0.6514 Hz grid (fp = 6) / 0.3223 Hz (fp = 10), "
             "i.e. ~1.5 s and 3.1 s FFT records; at that resolution k·f_r cannot be told from nearby lines."]
    parts = [
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(result['title'])}"
        f"</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(result['title'])}</h1>",
        f"<p>Generated {html.escape(result['generated_utc'])}. Twin: {html.escape(result['twin_source'])}. "
        f"Reference: {html.escape(ref['name'])} — {html.escape(str(ref['source']))}.</p>",
        f'<h2>Condition</h2><table id="condition-table">{cond_rows}</table>',
        *_provenance_section(result.get("provenance")),
        '<h2>Notes</h2><div class="note"><ul>' + "".join(f"<li>{html.escape(n)}</li>" for n in notes)
        + "</ul></div>",
        "<h2>Time-domain statistics (Table 2 style)</h2>", _stats_table(result["stats"]),
    ]
    if ref["unmatched"]:
        parts.append("<p>Reference channels without a twin counterpart: "
                     + html.escape(", ".join(ref["unmatched"])) + ".</p>")
    parts.append("<h2>PSD characteristic points (Table 3 style)</h2>")
    parts += [_peak_tables(row) for row in result["peaks"]]
    figs = result["figures"]
    parts.append("<h2>Time histories</h2>")
    parts += _imgs(out, figs, "time", "time history")
    parts.append(f"<h2>Power spectral densities ({html.escape(conv['db_reference'])})</h2>")
    parts += _imgs(out, figs, "psd", "PSD")
    if result.get("envelope"):
        parts.append("<h2>Envelope spectra: bearing defect lines</h2>"
                     f'<div class="note">{html.escape(conv["envelope"])}.</div>')
        parts += [_envelope_table(row) for row in result["envelope"]]
        parts += _imgs(out, figs, "envelope", "kurtogram and envelope spectrum")
    if result["poincare"]:
        rows = "".join(f"<tr>{_cell(p['state'], cls='t')}{_cell(str(p['n_points']), 'n_points')}"
                       f"{_cell(fmt_stat(p['spread']), 'spread')}</tr>" for p in result["poincare"])
        parts.append("<h2>Phase portraits and Poincaré sections (1 point per revolution, t_k = t0 + k/f_r)"
                     "</h2>"
                     '<table id="poincare-table"><tr><th>state</th><th>points</th><th>spread (rel.)</th>'
                     f"</tr>{rows}</table>")
        parts += _imgs(out, figs, "phase", "phase portrait and Poincaré section")
    parts.append("</body></html>")
    path = out / REPORT_HTML
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def write_report(result: ComparisonResult, out_dir: Path) -> dict[str, Any]:
    """Write the PNGs, stats.json and report.html of `result` into `out_dir` (created); returns the stats.json
    content (result.summary plus the figure file names)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stats = {**result.summary, "figures": write_figures(result.channels, result.sections, out)}
    (out / STATS_JSON).write_text(json.dumps(stats, indent=2, ensure_ascii=False), encoding="utf-8")
    write_html(stats, out)
    return stats
