"""Race-dent detection with the high-frequency path (docs/faults.md, "Detection with the high-frequency path").

Three studies on `--condition fp6_hf` (the shell, the housings, the 28 kHz mount, 25.6 kHz acquisition), random
fp6 loads, 8 whole revolutions (8.73 s) after the 0.5 s warm-up, the virtual accelerometer's record (noise,
mount and anti-alias filter included):

* detection: seeds 1-10 healthy, with a 20 um outer-race dent on b2 and with a 20 um inner-race dent on b2 (4 deg,
  load zone): the envelope indicator (analysis/detection.py: fast-kurtogram band above 1 kHz, squared-envelope
  spectrum, line amplitude and level) of BPFO b2, BPFI b2 and BPFI b2 +- f_r at the housing2 (shell over b2) and
  shell channels; ROC AUC of each indicator and the margin of the faulty lines over the healthy ones;
* severity: docs/faults.md's detectability grid of the two dents (outer 5, 10, 20, 50 um; inner 20, 50, 100,
  200 um), seeds 1-6, with the new path;
* step: seed 1, the 20 um outer dent, integrator.dt = 25, 12.5 and 6.25 us: the channel RMS, the housing band's
  RMS and the BPFO envelope line must not move with the smaller step (S-HF4).

The seeds of the study are fixed here, and nothing is tuned on them: the band comes from each record's own
kurtogram, the condition's parameters from their documented ranges (docs/model.md S-HF1..S-HF3).

usage: PYTHONPATH=. .venv/bin/python benchmarks/hf_detection.py --out DIR [--study detection severity step]
       [--workers 2] [--seeds 1-10] [--duration 8.7273]
Writes DIR/<study>.json and, with --figures DIR, the figures of docs/faults/.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from roadheader_twin.analysis.detection import (
    bearing_lines,
    envelope_indicator,
    margin_db,
    roc_auc,
    sensor_record,
)
from roadheader_twin.core.config import load_config

CONDITION = "fp6_hf"
CHANNELS = ("housing2.ay", "housing2.ax", "shell.ay")
HOUSING_BAND = (2000.0, 4000.0)  # Hz, around b2's housing (3 kHz, S-HF1): the band a fixed-band monitor uses
DENT = ["faults.race_defect.bearing=b2", "faults.race_defect.width_deg=4"]
OUTER, INNER = "faults.race_defect.race=outer", "faults.race_defect.race=inner"
SPECTRUM_MAX_HZ = 60.0


def depth(um: float) -> str:
    return f"faults.race_defect.depth={um * 1e-6:g}"


def one_run(task: tuple[str, list[str], int, float]) -> dict[str, Any]:
    """Indicators of one run: per channel, the lines of b2 in the kurtogram band and in HOUSING_BAND."""
    case, overrides, seed, duration = task
    config = load_config(CONDITION, overrides)
    start = time.process_time()
    record = sensor_record(config, seed, duration, CHANNELS)
    lines = bearing_lines(config, "b2")
    f_r = config.drive.speed_rpm / 60.0
    targets = {"BPFO": lines.bpfo, "BPFI": lines.bpfi, "BPFI-f_r": lines.bpfi - f_r, "BPFI+f_r": lines.bpfi + f_r}
    out: dict[str, Any] = {"case": case, "seed": seed, "overrides": overrides, "channels": {}}
    for name, x in record.channels.items():
        entry: dict[str, Any] = {"rms": float(np.sqrt(np.mean(x * x)))}
        for band_name, band in (("kurtogram", None), ("housing", HOUSING_BAND)):
            first = envelope_indicator(x, record.sample_rate, lines.bpfo, band)
            values = {"band_hz": list(first.band_hz)}
            for label, f_line in targets.items():
                ind = first if label == "BPFO" else envelope_indicator(x, record.sample_rate, f_line, first.band_hz)
                values[label] = {"amplitude": ind.amplitude, "level_db": ind.level_db}
            f, a = first.spectrum
            keep = f <= SPECTRUM_MAX_HZ
            values["spectrum"] = {"freq_hz": f[keep].tolist(), "amplitude": a[keep].tolist()}
            entry[band_name] = values
        lo, hi = HOUSING_BAND
        spec = np.fft.rfft(x)
        freq = np.fft.rfftfreq(x.size, 1.0 / record.sample_rate)
        band = (freq >= lo) & (freq < hi)
        entry["band_rms"] = float(np.sqrt(2.0 * np.sum(np.abs(spec[band]) ** 2)) / x.size)
        out["channels"][name] = entry
    out["cpu_s"] = time.process_time() - start
    return out


def run_all(tasks: Sequence[tuple[str, list[str], int, float]], workers: int) -> list[dict[str, Any]]:
    results = []
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for i, res in enumerate(pool.map(one_run, tasks), 1):
            print(f"[{i}/{len(tasks)}] {res['case']} seed {res['seed']}: cpu {res['cpu_s']:.1f} s", flush=True)
            results.append(res)
    return results


def values(results: Sequence[dict[str, Any]], case: str, channel: str, line: str, band: str = "kurtogram",
           key: str = "amplitude") -> list[float]:
    return [r["channels"][channel][band][line][key] for r in results if r["case"] == case]


def summarise(results: Sequence[dict[str, Any]], pairs: Sequence[tuple[str, str]]) -> dict[str, Any]:
    """AUC and margin of every (faulty case, line) against the healthy runs, per channel and band."""
    out: dict[str, Any] = {}
    for case, line in pairs:
        for channel in CHANNELS:
            for band in ("kurtogram", "housing"):
                healthy = values(results, "healthy", channel, line, band)
                faulty = values(results, case, channel, line, band)
                h_db = values(results, "healthy", channel, line, band, "level_db")
                f_db = values(results, case, channel, line, band, "level_db")
                out[f"{case} {line} {channel} {band}"] = {
                    "healthy_mean": float(np.mean(healthy)), "faulty_mean": float(np.mean(faulty)),
                    "margin_db": margin_db(healthy, faulty),
                    "mean_ratio_db": 20.0 * math.log10(float(np.mean(faulty)) / float(np.mean(healthy))),
                    "auc_amplitude": roc_auc(healthy, faulty), "auc_level": roc_auc(h_db, f_db),
                    "level_db_healthy": [float(np.min(h_db)), float(np.max(h_db))],
                    "level_db_faulty": [float(np.min(f_db)), float(np.max(f_db))],
                }
    return out


def seeds_of(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def detection(args: argparse.Namespace) -> dict[str, Any]:
    seeds = seeds_of(args.seeds)
    cases = {"healthy": [], "outer 20um": [*DENT, OUTER, depth(20)], "inner 20um": [*DENT, INNER, depth(20)]}
    tasks = [(case, sets, s, args.duration) for case, sets in cases.items() for s in seeds]
    results = run_all(tasks, args.workers)
    pairs = [("outer 20um", "BPFO"), ("inner 20um", "BPFI"), ("inner 20um", "BPFI-f_r"), ("inner 20um", "BPFI+f_r")]
    return {"seeds": seeds, "duration_s": args.duration, "summary": summarise(results, pairs), "runs": results}


def severity(args: argparse.Namespace) -> dict[str, Any]:
    seeds = seeds_of(args.severity_seeds)
    cases: dict[str, list[str]] = {"healthy": []}
    for um in (5, 10, 20, 50):
        cases[f"outer {um}um"] = [*DENT, OUTER, depth(um)]
    for um in (20, 50, 100, 200):
        cases[f"inner {um}um"] = [*DENT, INNER, depth(um)]
    tasks = [(case, sets, s, args.duration) for case, sets in cases.items() for s in seeds]
    results = run_all(tasks, args.workers)
    pairs = [(c, "BPFO" if c.startswith("outer") else "BPFI") for c in cases if c != "healthy"]
    return {"seeds": seeds, "duration_s": args.duration, "summary": summarise(results, pairs), "runs": results}


def step(args: argparse.Namespace) -> dict[str, Any]:
    dent = [*DENT, OUTER, depth(20)]
    tasks = [(f"dt {2.5e-4 / k * 1e6:g}us", [*dent, f"integrator.dt={2.5e-4 / k!r}"], 1, args.duration)
             for k in (10, 20, 40)]
    results = run_all(tasks, args.workers)
    table = []
    for r in results:
        ch = r["channels"]["housing2.ay"]
        table.append({"case": r["case"], "rms": ch["rms"], "band_rms": ch["band_rms"],
                      "bpfo_amplitude": ch["housing"]["BPFO"]["amplitude"],
                      "bpfo_level_db": ch["housing"]["BPFO"]["level_db"], "cpu_s": r["cpu_s"]})
    return {"seed": 1, "duration_s": args.duration, "table": table, "runs": results}


def figures(results: dict[str, Any], out: Path) -> None:
    """docs/faults/hf_detection.png (detection) and hf_severity.png (severity)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    config = load_config(CONDITION)
    lines = bearing_lines(config, "b2")
    if "detection" in results:
        runs = results["detection"]["runs"]
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
        for case, colour in (("healthy", "0.4"), ("outer 20um", "C3"), ("inner 20um", "C0")):
            for r in (r for r in runs if r["case"] == case):
                spec = r["channels"]["housing2.ay"]["kurtogram"]["spectrum"]
                axes[0].semilogy(spec["freq_hz"], spec["amplitude"], color=colour, lw=0.6, alpha=0.5)
            axes[0].plot([], [], color=colour, label=case)
        for f_line, label in ((lines.bpfo, "BPFO b2"), (lines.bpfi, "BPFI b2")):
            axes[0].axvline(f_line, color="k", ls=":", lw=0.8)
            axes[0].text(f_line, axes[0].get_ylim()[1], label, rotation=90, va="top", ha="right", fontsize=8)
        axes[0].set(xlim=(0, 40), xlabel="Hz", ylabel="squared-envelope amplitude (m/s²)²",
                    title="housing2.ay envelope spectra, kurtogram band, 10 seeds each")
        axes[0].legend(fontsize=8)
        for i, (case, line) in enumerate((("outer 20um", "BPFO"), ("inner 20um", "BPFI"))):
            for j, (who, colour) in enumerate((("healthy", "0.4"), (case, "C3" if i == 0 else "C0"))):
                v = values(runs, who, "housing2.ay", line, key="level_db")
                axes[1].plot(np.full(len(v), 2 * i + j + 1.0), v, "o", color=colour, alpha=0.7)
        axes[1].set_xticks([1, 2, 3, 4], ["healthy\nBPFO", "outer 20 µm\nBPFO", "healthy\nBPFI", "inner 20 µm\nBPFI"])
        axes[1].set(ylabel="line level over the local floor (dB)", title="indicator per seed (housing2.ay)")
        fig.tight_layout()
        fig.savefig(out / "hf_detection.png", dpi=110)
        plt.close(fig)
    if "severity" in results:
        runs = results["severity"]["runs"]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for ax, race, line in ((axes[0], "outer", "BPFO"), (axes[1], "inner", "BPFI")):
            cases = [c for c in dict.fromkeys(r["case"] for r in runs) if c.startswith(race)]
            healthy = values(runs, "healthy", "housing2.ay", line, key="level_db")
            ax.axhspan(min(healthy), max(healthy), color="0.85", label="healthy range")
            for k, case in enumerate(cases):
                v = values(runs, case, "housing2.ay", line, key="level_db")
                ax.plot(np.full(len(v), k), v, "o", color="C3" if race == "outer" else "C0", alpha=0.7)
            ax.set_xticks(range(len(cases)), [c.split()[1] for c in cases])
            ax.set(xlabel=f"{race}-race dent depth on b2", ylabel=f"{line} b2 envelope line level (dB)",
                   title=f"{race} dent, housing2.ay, 6 seeds")
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "hf_severity.png", dpi=110)
        plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--study", nargs="+", default=["detection"], choices=("detection", "severity", "step"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", default="1-10")
    parser.add_argument("--severity-seeds", default="1-6")
    parser.add_argument("--duration", type=float, default=8.0 / (55.0 / 60.0))
    parser.add_argument("--figures", type=Path)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    done: dict[str, Any] = {}
    for name in args.study:
        start = time.time()
        done[name] = {"study": globals()[name](args), "wall_s": time.time() - start}
        (args.out / f"{name}.json").write_text(json.dumps(done[name]["study"], indent=1))
        print(f"{name}: {time.time() - start:.0f} s -> {args.out / (name + '.json')}", flush=True)
    if args.figures is not None:
        figures({k: v["study"] for k, v in done.items()}, args.figures)


if __name__ == "__main__":
    main()
