"""The estimate's output folder: estimate.npz, summary.json and a self-contained report.html (PSDs, and
estimate against truth where a twin run gives it)."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt
from scipy.signal import welch

from roadheader_twin.estimation.offline import Estimate
from roadheader_twin.output import write_json

FloatArray = npt.NDArray[np.float64]
ESTIMATE_NPZ = "estimate.npz"
SUMMARY_JSON = "summary.json"
REPORT_HTML = "report.html"
LOAD_LABELS = ("Fx on x_h [N]", "Fy on y_h [N]", "M [N*m]")
BEARING_LABELS = ("Fx1 [N]", "Fy1 [N]", "Fx2 [N]", "Fy2 [N]")


def write_npz(estimate: Estimate, out: Path, rock: tuple[FloatArray, FloatArray] | None = None) -> Path:
    """estimate.npz: t (s), force and force_std (n, 3), bearing_force and bearing_force_std (n, 4), rock_f and
    rock_f_std (n; NaN where the rock estimator did not run)."""
    path = out / ESTIMATE_NPZ
    tmp = out / (ESTIMATE_NPZ + ".tmp.npz")
    n = len(estimate.t)
    rock_f, rock_std = rock if rock is not None else (np.full(n, np.nan), np.full(n, np.nan))
    np.savez(tmp, t=estimate.t, force=estimate.force, force_std=estimate.force_std,
             bearing_force=estimate.bearing_force, bearing_force_std=estimate.bearing_force_std,
             rock_f=rock_f, rock_f_std=rock_std, channels=np.array(estimate.channels))
    tmp.replace(path)
    return path


def _png(fig: Any) -> str:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _figure(series: list[tuple[str, FloatArray, FloatArray | None]], labels: tuple[str, ...], fs: float,
            t: FloatArray) -> tuple[str, str]:
    """(time plot, PSD plot) PNGs of estimated (and true) histories."""
    n = len(labels)
    fig_t, axes_t = plt.subplots(n, 1, figsize=(9, 1.9 * n), sharex=True, squeeze=False)
    fig_p, axes_p = plt.subplots(n, 1, figsize=(9, 1.9 * n), sharex=True, squeeze=False)
    window = slice(0, min(len(t), int(2.0 * fs)))
    for j, label in enumerate(labels):
        for name, est, true in series:
            del name
            axes_t[j, 0].plot(t[window], est[window, j], lw=0.8, label="estimate")
            f, p = welch(est[:, j] - est[:, j].mean(), fs=fs, nperseg=min(len(t), 4096))
            axes_p[j, 0].semilogy(f, p, lw=0.8, label="estimate")
            if true is not None:
                axes_t[j, 0].plot(t[window], true[window, j], lw=0.8, label="true")
                f, p = welch(true[:, j] - true[:, j].mean(), fs=fs, nperseg=min(len(t), 4096))
                axes_p[j, 0].semilogy(f, p, lw=0.8, label="true")
        axes_t[j, 0].set_ylabel(label, fontsize=8)
        axes_p[j, 0].set_ylabel(label.replace("]", "]^2/Hz"), fontsize=8)
        axes_p[j, 0].set_xlim(0.0, 100.0)
    axes_t[0, 0].legend(fontsize=8)
    axes_p[0, 0].legend(fontsize=8)
    axes_t[-1, 0].set_xlabel("t [s] (first 2 s)")
    axes_p[-1, 0].set_xlabel("f [Hz]")
    fig_t.tight_layout()
    fig_p.tight_layout()
    return _png(fig_t), _png(fig_p)


def write_report(estimate: Estimate, summary: dict[str, Any], out: Path, fs: float,
                 truth: tuple[FloatArray, FloatArray] | None) -> Path:
    """report.html with the loads' and bearing forces' histories and PSDs (and truth where known)."""
    true_f, true_b = truth if truth is not None else (None, None)
    parts = [f"<h1>roadheader-twin estimate</h1><p>channels: {html.escape(', '.join(estimate.channels))}; "
             f"{len(estimate.t)} samples at {fs:g} Hz</p>"]
    for title, est, true, labels in (("Head loads", estimate.force, true_f, LOAD_LABELS),
                                     ("Bearing forces", estimate.bearing_force, true_b, BEARING_LABELS)):
        time_png, psd_png = _figure([("estimate", est, true)], labels, fs, estimate.t)
        parts.append(f"<h2>{title}</h2><img alt='{title} time' src='data:image/png;base64,{time_png}'>"
                     f"<img alt='{title} PSD' src='data:image/png;base64,{psd_png}'>")
    parts.append("<h2>Summary</h2><pre>" + html.escape(_pretty(summary)) + "</pre>")
    path = out / REPORT_HTML
    path.write_text("<!doctype html><html><head><meta charset='utf-8'><title>estimate</title>"
                    "<style>body{font-family:sans-serif;max-width:960px;margin:auto}img{max-width:100%}</style>"
                    "</head><body>" + "".join(parts) + "</body></html>", encoding="utf-8")
    return path


def _pretty(summary: dict[str, Any]) -> str:
    import json

    return json.dumps(summary, indent=2, default=str)


def write_summary(out: Path, summary: dict[str, Any]) -> Path:
    """summary.json (NaN written as null)."""
    path = out / SUMMARY_JSON
    write_json(path, summary)
    return path
