"""Fault detectability study (docs/faults.md): each fault's indicator against its severity over seeds.

Runs one `roadheader-twin sweep` per fault kind (random loads, --keep-timeseries, the accelerated step),
computes each run's indicator from the virtual accelerometer's record (noise included), and writes one small
PNG per kind into docs/faults/ plus a Markdown table on stdout. A severity "stands out" when every seed's
indicator lies above the largest healthy (severity 0) value of the same seeds.

    PYTHONPATH=$PWD /work/main/.venv/bin/python tools/fault_detectability.py --out /tmp/fault_study --seeds 1-5
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import signatures
from roadheader_twin.sweep.store import read_runs

FloatArray = npt.NDArray[np.float64]
REVOLUTIONS = 8
CONFIG = load_config("fp6")
F_R = signatures.rotation_hz(CONFIG)


def line(x: FloatArray, rate: float, frequency: float) -> float:
    """|X| of x ~ Re(X e^{i 2 pi f t}) by a Hann-windowed DFT at exactly `frequency` (whole revolutions)."""
    n = x.shape[0]
    t = np.arange(n) / rate
    w = np.hanning(n + 1)[:n]
    return float(abs(2.0 * np.sum(w * (x - x.mean()) * np.exp(-2j * math.pi * frequency * t)) / np.sum(w)))


def record(path: Path, channels: tuple[str, ...]) -> tuple[FloatArray, float]:
    """The sensor channels' whole-revolution record after the warm-up (rows: channels) and its rate in Hz."""
    data = np.load(path)
    names = [str(n) for n in data["sensor_channels"]]
    t = data["sensor_t"]
    rate = 1.0 / float(t[1] - t[0])
    first = int(np.searchsorted(t, float(data["warmup_s"])))
    count = round(REVOLUTIONS / F_R * rate)
    rows = np.array([data["sensor_data"][names.index(c), first:first + count] for c in channels])
    return rows, rate


def defect_line(path: Path, f_d: float) -> float:
    """The line at f_d of the spindle2 acceleration, sqrt(|X|^2 + |Y|^2), m/s^2."""
    rows, rate = record(path, ("spindle2.ax", "spindle2.ay"))
    return math.hypot(*(line(r, rate, f_d) for r in rows))


def bpfo_line(path: Path) -> float:
    """BPFO b2 line (also the healthy varying-compliance line, A-B1: an outer dent changes its level)."""
    return defect_line(path, signatures.bpfo_hz(CONFIG.bearings.b2, F_R))


def bpfi_line(path: Path) -> float:
    """BPFI b2 line (no healthy line there)."""
    return defect_line(path, signatures.bpfi_hz(CONFIG.bearings.b2, F_R))


def unbalance_line(path: Path) -> float:
    """1 x f_r line of the head acceleration, sqrt(|X|^2 + |Y|^2), m/s^2."""
    rows, rate = record(path, ("head.ax", "head.ay"))
    return math.hypot(*(line(r, rate, F_R) for r in rows))


def mesh_line(path: Path) -> float:
    """f_m = z f_r line of head.alpha, rad/s^2."""
    rows, rate = record(path, ("head.alpha",))
    return line(rows[0], rate, CONFIG.rotor.spline_teeth * F_R)


def x2_mode(path: Path) -> float:
    """Centroid in Hz of the spindle2.ax PSD over 85-125 Hz (the x2-dominated mode, 104 Hz linearised)."""
    rows, rate = record(path, ("spindle2.ax",))
    from scipy import signal

    f, p = signal.welch(rows[0], rate, nperseg=int(2 * rate))
    band = (f >= 85.0) & (f <= 125.0)
    return float(np.sum(f[band] * p[band]) / np.sum(p[band]))


@dataclass(frozen=True)
class Study:
    """One fault kind: the swept key and its values, the indicator, labels."""

    kind: str  # also the sweep's folder and the PNG's name
    key: str
    values: tuple[float, ...]
    indicator: Callable[[Path], float]
    label: str
    unit: str
    scale: float  # key value -> plotted severity
    severity_label: str
    extra: tuple[str, ...] = ()


STUDIES = (
    Study("unbalance", "faults.unbalance.mass_eccentricity", (0, 10, 30, 100, 300), unbalance_line,
          "head 1×f_r acceleration", "mm/s²", 1.0, "m·e (kg·m)"),
    Study("race_defect_outer", "faults.race_defect.depth", (0, 5e-6, 1e-5, 2e-5, 5e-5), bpfo_line,
          "spindle2 BPFO b2 line", "mm/s²", 1e6, "dent depth (µm), b2 outer race, 4°"),
    Study("race_defect_inner", "faults.race_defect.depth", (0, 2e-5, 5e-5, 1e-4, 2e-4), bpfi_line,
          "spindle2 BPFI b2 line", "mm/s²", 1e6, "dent depth (µm), b2 inner race, 4°",
          ("faults.race_defect.race=inner",)),
    Study("spline_wear", "faults.spline_wear.eps_gc", (0, 0.02, 0.05, 0.1, 0.2), mesh_line,
          "head.alpha f_m line", "rad/s²", 1.0, "ε_gc growth (healthy ε_gc = 0.1)"),
    Study("bearing_wear", "faults.bearing_wear.clearance_final", (0, 5e-5, 1e-4, 2e-4, 4e-4), x2_mode,
          "spindle2.ax PSD centroid 85–125 Hz", "Hz", 1e6, "b2 clearance (µm; 0 = healthy 20 µm)"),
)
INDICATOR_SCALE = {"mm/s²": 1e3, "rad/s²": 1.0, "Hz": 1.0}


def run_sweep(study: Study, out: Path, seeds: str, workers: int) -> None:
    values = ",".join(f"{v:g}" for v in study.values)
    command = [
        str(Path(sys.executable).parent / "roadheader-twin"), "sweep", "--condition", "fp6", "--seeds", seeds,
        "--grid", f"{study.key}={values}", "--set", "integrator.step_control=period_error",
        *[arg for extra in study.extra for arg in ("--set", extra)],
        "--duration", f"{REVOLUTIONS / F_R + 0.05:.3f}", "--keep-timeseries", "--workers", str(workers),
        "--out", str(out / study.kind),
    ]
    subprocess.run(command, check=True)


def evaluate(study: Study, out: Path) -> dict[float, list[float]]:
    """Indicator values per severity (key value), one per seed."""
    by_value: dict[float, list[float]] = {}
    folder = out / study.kind
    for row in read_runs(folder):
        if row["status"] != "ok":
            continue
        value = float(row[f"param.{study.key}"])
        by_value.setdefault(value, []).append(study.indicator(folder / row["timeseries"]))
    return dict(sorted(by_value.items()))


def plot(study: Study, values: dict[float, list[float]], docs: Path) -> float | None:
    """docs/faults/<kind>.png; the smallest severity whose every seed lies beyond the healthy scatter."""
    scale = INDICATOR_SCALE[study.unit]
    healthy = np.array(values[0.0]) * scale
    rising = study.kind != "bearing_wear"  # wear lowers the mode frequency
    threshold = None
    fig, ax = plt.subplots(figsize=(4.8, 3.2))
    for value, seeds in values.items():
        y = np.array(seeds) * scale
        x = np.full(y.shape, value * study.scale)
        ax.plot(x, y, "o", color="tab:blue" if value else "tab:green", ms=4, alpha=0.7)
        beyond = np.all(y > healthy.max()) if rising else np.all(y < healthy.min())
        if value and beyond and threshold is None:
            threshold = value
    edge = healthy.max() if rising else healthy.min()
    ax.axhline(edge, color="tab:green", lw=0.8, ls="--", label="healthy extreme")
    means = [np.mean(v) * scale for v in values.values()]
    ax.plot([v * study.scale for v in values], means, "-", color="tab:blue", lw=0.8, label="mean")
    if threshold is not None:
        ax.axvline(threshold * study.scale, color="tab:red", lw=0.8, ls=":", label="stands out")
    ax.set_xlabel(study.severity_label)
    ax.set_ylabel(f"{study.label} ({study.unit})")
    ax.set_title(f"{study.kind}: {len(values[0.0])} seeds per severity, fp6, random loads", fontsize=8)
    ax.legend(fontsize=7)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(docs / f"{study.kind}.png", dpi=80)
    plt.close(fig)
    return threshold


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="sweep folders (large: time series)")
    parser.add_argument("--seeds", default="1-5")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--docs", type=Path, default=Path("docs/faults"))
    parser.add_argument("--only", nargs="*", default=None, help="fault kinds (default: all)")
    parser.add_argument("--no-run", action="store_true", help="evaluate existing sweep folders")
    args = parser.parse_args()
    args.docs.mkdir(parents=True, exist_ok=True)
    print("| fault | indicator | healthy (mean ± sd) | per severity (mean) | stands out from |")
    print("|---|---|---|---|---|")
    for study in STUDIES:
        if args.only and study.kind not in args.only:
            continue
        if not args.no_run:
            run_sweep(study, args.out, args.seeds, args.workers)
        values = evaluate(study, args.out)
        threshold = plot(study, values, args.docs)
        scale = INDICATOR_SCALE[study.unit]
        healthy = np.array(values[0.0]) * scale
        means = ", ".join(f"{v * study.scale:g}: {np.mean(s) * scale:.3g}" for v, s in values.items() if v)
        out = "not within the grid" if threshold is None else f"{threshold * study.scale:g}"
        print(f"| {study.kind} | {study.label} ({study.unit}) | {healthy.mean():.3g} ± {healthy.std(ddof=1):.2g} "
              f"| {means} | {out} |", flush=True)


if __name__ == "__main__":
    main()
