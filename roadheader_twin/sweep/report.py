"""report.html of a sweep: self-contained (PNG figures as base64 data URIs, inline CSS), opens offline.

Sections: the runs (counts, failures with their reasons), histograms of each channel's RMS, each statistic vs
each swept parameter (point mean with 95 % error bars, 1.96 SEM), the running Monte Carlo mean of the head RMS
over the seeds with its 95 % band, and with --sensitivity the Sobol indices with their confidence intervals.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from roadheader_twin.sweep.design import RunTable
from roadheader_twin.sweep.summary import rows_by_point
from roadheader_twin.sweep.task import Row, stat_column

Z95 = 1.96
MAX_HISTOGRAM_POINTS = 6
MAX_RUNNING_POINTS = 4
MAX_LISTED_FAILURES = 50
STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:1em auto;color:#222}"
    "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
    "th{background:#eee}figure{margin:1em 0}img{max-width:100%}figcaption{font-size:13px;color:#555}"
)


def _unit(table: RunTable, channel: str) -> str:
    return next((c.unit for c in table.design.channels if c.name == channel), "")


def _panels(count: int) -> tuple[Any, Any]:
    """A figure with one panel per channel and a last one for the legend, four panels a row."""
    rows = max(2, math.ceil((count + 1) / 4))
    fig, axes = _subplots(rows, 4, (13, 3 * rows))
    for ax in axes.flat[count:-1]:
        ax.axis("off")
    return fig, axes


# Fixed margins instead of layout="constrained" and bbox_inches="tight": those drew every figure two to three
# times and were half of a 48-run sweep's report time (2.6 -> 1.2 s CPU), the serial tail of every sweep.
MARGIN_IN = {"left": 0.9, "right": 0.15, "bottom": 0.65, "top": 0.35}  # inches: tick labels, axis labels, titles


def _subplots(rows: int, cols: int, figsize: tuple[float, float], squeeze: bool = True) -> tuple[Any, Any]:
    """A figure of rows x cols panels with the report's fixed margins (in inches, whatever its size)."""
    fig, axes = plt.subplots(rows, cols, figsize=figsize, squeeze=squeeze)
    width, height = figsize
    fig.subplots_adjust(left=MARGIN_IN["left"] / width, right=1 - MARGIN_IN["right"] / width,
                        bottom=MARGIN_IN["bottom"] / height, top=1 - MARGIN_IN["top"] / height,
                        wspace=0.35, hspace=0.5)
    return fig, axes


def _png(fig: Any) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _figure(fig: Any, caption: str) -> str:
    return (
        f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{_png(fig)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
    )


def _values(rows: Sequence[Row], column: str) -> np.ndarray[Any, Any]:
    x = np.asarray([r[column] for r in rows if r["status"] == "ok" and r[column] is not None], dtype=np.float64)
    return x[np.isfinite(x)]


def _label(params: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items()) or "all"


def histograms(table: RunTable, grouped: list[list[Row]]) -> str:
    """One panel per channel: the RMS over the seeds, per design point overlaid (all runs pooled when there are
    more than MAX_HISTOGRAM_POINTS points)."""
    if len(grouped) <= MAX_HISTOGRAM_POINTS:
        groups = [(_label(dict(table.design.points[p])), rows) for p, rows in enumerate(grouped)]
        note = ""
    else:
        groups = [("all points", [r for rows in grouped for r in rows])]
        note = f", the runs of all {len(grouped)} design points pooled"
    channels = table.design.channel_names
    fig, axes = _panels(len(channels))
    for ax, channel in zip(axes.flat, channels, strict=False):
        ax.set_title(channel, fontsize=10)
        ax.set_xlabel(f"RMS [{_unit(table, channel)}]", fontsize=9)
        samples = [_values(rows, stat_column(channel, "rms")) for _, rows in groups]
        pooled = np.concatenate(samples)
        if pooled.size == 0:
            continue
        bins = np.histogram_bin_edges(pooled, bins=max(5, min(40, int(math.sqrt(pooled.size / len(groups))) + 1)))
        for (label, _), x in zip(groups, samples, strict=True):  # the same bins for every point, so they compare
            if x.size:
                ax.hist(x, bins=bins, alpha=0.5, label=label)
    axes.flat[-1].axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        axes.flat[-1].legend(handles, labels, fontsize=8, loc="center")
    return _figure(fig, f"Histograms of each channel's RMS over the ok runs{note}.")


def _point_stats(rows: Sequence[Row], column: str) -> tuple[float, float]:
    x = _values(rows, column)
    if x.size == 0:
        return math.nan, math.nan
    sem = float(np.std(x, ddof=1) / math.sqrt(x.size)) if x.size > 1 else math.nan
    return float(np.mean(x)), sem


def versus_parameter(table: RunTable, grouped: list[list[Row]], key: str, statistic: str = "rms") -> str:
    """Point mean of `statistic` vs the value of `key`, 95 % error bars (1.96 SEM), one panel per channel."""
    index = table.design.keys.index(key)
    values = [point[index][1] for point in table.design.points]
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
    categories = list(dict.fromkeys(map(str, values)))
    xs = np.asarray(values, dtype=np.float64) if numeric else np.asarray([categories.index(str(v)) for v in values])
    channels = table.design.channel_names
    fig, axes = _panels(len(channels))
    for ax, channel in zip(axes.flat, channels, strict=False):
        stats = [_point_stats(rows, stat_column(channel, statistic)) for rows in grouped]
        means = np.asarray([m for m, _ in stats])
        errors = np.nan_to_num(np.asarray([Z95 * s for _, s in stats]))
        ax.errorbar(xs, means, yerr=errors, fmt="o", ms=3, capsize=2, lw=0.8)
        ax.set_title(channel, fontsize=10)
        ax.set_xlabel(key, fontsize=9)
        ax.set_ylabel(f"{statistic} [{_unit(table, channel)}{'^2' if statistic == 'variance' else ''}]", fontsize=9)
        if not numeric:
            ax.set_xticks(range(len(categories)), categories)
    axes.flat[-1].axis("off")
    return _figure(fig, f"Mean {statistic} per design point vs {key}; error bars 95 % (1.96 SEM over the seeds).")


def running_mean(table: RunTable, grouped: list[list[Row]]) -> str:
    """Running mean of the head RMS over the seeds (seed order) with its 95 % band, for the first points (the
    first two channels where the configuration has no head.ax, head.ay)."""
    names = table.design.channel_names
    shown: list[str] = [c for c in ("head.ax", "head.ay") if c in names] or list(names[:2])
    fig, axes = _subplots(1, len(shown), (6 * len(shown), 4), squeeze=False)
    for ax, channel in zip(axes.flat, shown, strict=True):
        for p in range(min(len(grouped), MAX_RUNNING_POINTS)):
            x = _values(grouped[p], stat_column(channel, "rms"))
            if x.size < 2:
                continue
            n = np.arange(1, x.size + 1)
            mean = np.cumsum(x) / n
            var = np.maximum(np.cumsum(x * x) / n - mean**2, 0.0) * n / np.maximum(n - 1, 1)
            band = Z95 * np.sqrt(var / n)
            band[0] = np.nan
            ax.plot(n, mean, lw=1, label=_label(dict(table.design.points[p])))
            ax.fill_between(n, mean - band, mean + band, alpha=0.25)
        ax.set_xlabel("runs (seed order)")
        ax.set_ylabel(f"running mean RMS [{_unit(table, channel)}]")
        ax.set_title(channel, fontsize=10)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    return _figure(fig, "Running Monte Carlo mean of the head RMS with its 95 % band (1.96 SEM of the runs so far).")


def sensitivity_section(sensitivity: dict[str, Any]) -> str:
    """Bar chart of S1 and ST with confidence intervals, and the table."""
    if "error" in sensitivity:
        return f"<p>Sobol indices not computed: {html.escape(str(sensitivity['error']))}</p>"
    channels: dict[str, dict[str, dict[str, float]]] = sensitivity["channels"]
    keys = list(next(iter(channels.values())))
    fig, axes = _panels(len(channels))
    width = 0.38
    for ax, (channel, indices) in zip(axes.flat, channels.items(), strict=False):
        pos = np.arange(len(keys))
        for offset, name in ((-width / 2, "S1"), (width / 2, "ST")):
            ax.bar(pos + offset, [indices[k][name] for k in keys], width,
                   yerr=[indices[k][f"{name}_conf"] for k in keys], capsize=2, label=name)
        ax.set_xticks(pos, keys, rotation=20, fontsize=7)
        ax.set_title(channel, fontsize=10)
    axes.flat[0].legend(fontsize=8)
    axes.flat[-1].axis("off")
    rows = "".join(
        f"<tr><th>{html.escape(ch)}</th><th>{html.escape(k)}</th>"
        + "".join(f"<td>{v[k][n]:.3f} ± {v[k][n + '_conf']:.3f}</td>" for n in ("S1", "ST"))
        + "</tr>"
        for ch, v in channels.items()
        for k in keys
    )
    conf = int(100 * float(sensitivity["confidence"]))
    return (
        _figure(fig, f"Sobol indices of each channel's RMS (first order S1, total ST), {conf} % confidence bars.")
        + f"<table><tr><th>channel</th><th>parameter</th><th>S1</th><th>ST</th></tr>{rows}</table>"
    )


def _runs_table(table: RunTable, summary: dict[str, Any]) -> str:
    names = table.design.channel_names
    head = "".join(f"<th>{html.escape(c)} RMS</th>" for c in names)
    body = []
    for point in summary["points"][:200]:
        cells = []
        for channel in names:
            d = point["channels"][channel]["rms"]
            sem = f" ± {d['sem']:.3g}" if d["sem"] is not None else ""
            cells.append(f"<td>{d['mean']:.4g}{sem}</td>" if d["mean"] is not None else "<td>-</td>")
        body.append(
            f"<tr><td>{point['point']}</td><td style='text-align:left'>{html.escape(_label(point['params']))}</td>"
            f"<td>{point['ok']}/{point['runs']}</td>{''.join(cells)}</tr>"
        )
    return f"<table><tr><th>point</th><th>parameters</th><th>ok</th>{head}</tr>{''.join(body)}</table>"


def _failures(rows: Sequence[Row]) -> str:
    bad = [r for r in rows if r["status"] != "ok"]
    if not bad:
        return "<p>Every run finished ok.</p>"
    items = "".join(
        f"<tr><td>{r['run_id']}</td><td>{r['seed']}</td><td>{r['status']}</td>"
        f"<td style='text-align:left'>{html.escape(str(r['reason']))}</td></tr>"
        for r in bad[:MAX_LISTED_FAILURES]
    )
    more = f"<p>{len(bad) - MAX_LISTED_FAILURES} more in runs.csv.</p>" if len(bad) > MAX_LISTED_FAILURES else ""
    return f"<table><tr><th>run</th><th>seed</th><th>status</th><th>reason</th></tr>{items}</table>{more}"


def write_report(table: RunTable, rows: Sequence[Row], summary: dict[str, Any], path: Path) -> Path:
    """Write report.html (atomically) and return its path."""
    from roadheader_twin.sweep.store import atomic_write

    grouped = rows_by_point(rows, len(table.design.points))
    counts = summary["runs"]
    settings = table.settings
    parts = [
        f"<!doctype html><html><head><meta charset='utf-8'><title>sweep {html.escape(settings.condition)}</title>"
        f"<style>{STYLE}</style></head><body>",
        f"<h1>Sweep of {html.escape(settings.condition)}: {counts['total']} runs</h1>",
        f"<p>{len(table.design.points)} design points x {len(table.seeds)} seeds, {settings.duration:g} s analysed "
        f"per run; overrides: {html.escape(' '.join(settings.overrides) or 'none')}; design "
        f"{html.escape(table.design.method)}. {counts['ok']} ok, {counts['diverged']} diverged, "
        f"{counts['failed']} failed, {counts['missing']} missing. Statistics over the ok runs.</p>",
        "<h2>Per design point</h2>",
        "<p>Mean RMS ± SEM over the seeds.</p>",
        _runs_table(table, summary),
        "<h2>Histograms</h2>",
        histograms(table, grouped),
    ]
    if table.design.keys:
        parts.append("<h2>Statistics vs parameters</h2>")
        for key in table.design.keys:
            parts.append(versus_parameter(table, grouped, key))
    parts += ["<h2>Running Monte Carlo mean</h2>", running_mean(table, grouped)]
    if "sensitivity" in summary:
        parts += ["<h2>Sensitivity (Sobol indices, SALib)</h2>", sensitivity_section(summary["sensitivity"])]
    parts += ["<h2>Runs not ok</h2>", _failures(rows), "</body></html>"]
    text = "\n".join(parts)
    atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    return path

