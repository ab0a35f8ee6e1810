"""`roadheader-twin sweep` end to end: 1 against 2 workers, and source trees against each other (A/B).

usage: .venv/bin/python benchmarks/bench_sweep_e2e.py [--rounds 3] [--runs 48] [--duration 10]
           [--workers 1 2] TREE [TREE ...]

Each round runs, for every tree and worker count in turn (interleaved, so that a changing load hits each
alike), `python -m roadheader_twin.cli sweep --seeds 1-RUNS --duration D --workers N --out DIR` in a fresh
interpreter with the tree first on PYTHONPATH, and splits its wall time with the output files' times:
  * start     command start -> DIR/sweep.json (interpreter, imports, design, cluster start)
  * compute   -> runs.parquet (the runs; the store's parts as rows arrive; runs.parquet at the end)
  * report    -> report.html (summary.json, runs.csv, the figures)
  * close     -> the command's exit (the cluster's shutdown)
Prints every run and the medians per tree and worker count, and the speed-up 1 -> 2 workers of the medians.
On a shared machine compare trees and worker counts measured in the same rounds, not absolute figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def one_sweep(tree: Path, workers: int, runs: int, duration: float) -> dict[str, Any]:
    """One sweep command of `tree`; its phases in s."""
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        out = Path(tmp) / "sweep"
        load = os.getloadavg()[0]
        t0 = time.time()
        proc = subprocess.run(
            [sys.executable, "-m", "roadheader_twin.cli", "sweep", "--seeds", f"1-{runs}", "--duration",
             str(duration), "--workers", str(workers), "--out", str(out)],
            env={**os.environ, "PYTHONPATH": str(tree)}, capture_output=True, text=True, check=False, cwd=tree,
        )
        t_end = time.time()
        if proc.returncode != 0:
            raise RuntimeError(f"{tree}: exit {proc.returncode}: {proc.stderr[-800:]}")
        at = {name: (out / name).stat().st_mtime for name in ("sweep.json", "runs.parquet", "report.html")}
        return {"load": load, "total": t_end - t0, "start": at["sweep.json"] - t0,
                "compute": at["runs.parquet"] - at["sweep.json"], "report": at["report.html"] - at["runs.parquet"],
                "close": t_end - at["report.html"]}


def main() -> None:
    """Interleaved rounds, then medians and speed-ups."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--runs", type=int, default=48)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = parser.parse_args()
    results: dict[tuple[Path, int], list[dict[str, Any]]] = {}
    for r in range(args.rounds):
        for tree in args.trees:
            for workers in args.workers:
                row = one_sweep(tree.resolve(), workers, args.runs, args.duration)
                results.setdefault((tree, workers), []).append(row)
                print(f"round {r + 1} {tree} workers {workers}: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items()),
                      flush=True)
    keys = ("total", "start", "compute", "report", "close", "load")
    print(f"\nmedians over {args.rounds} rounds (s), {args.runs} runs x {args.duration:g} s:")
    print(f"  {'tree':32s} {'workers':>7s} " + " ".join(f"{k:>8s}" for k in keys))
    medians: dict[tuple[Path, int], float] = {}
    for (tree, workers), rows in results.items():
        medians[(tree, workers)] = statistics.median(r["total"] for r in rows)
        print(f"  {tree!s:32s} {workers:7d} " + " ".join(f"{statistics.median(r[k] for r in rows):8.2f}" for k in keys))
    for tree in args.trees:
        if (tree, 1) in medians and (tree, 2) in medians:
            print(f"  {tree}: speed-up 1 -> 2 workers {medians[(tree, 1)] / medians[(tree, 2)]:.2f}x (medians)")


if __name__ == "__main__":
    main()
