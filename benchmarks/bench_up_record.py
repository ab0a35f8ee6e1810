"""A/B of `roadheader-twin up --mode fast --record` as a whole command, with where its wall time goes.

usage: .venv/bin/python benchmarks/bench_up_record.py [--rounds 5] [--duration 20] TREE [TREE ...]

Each round runs, for every source tree in turn (interleaved, so that a changing load hits every tree alike),
`python -m roadheader_twin.cli up --condition fp6 --duration D --seed 1 --mode fast --record DIR` with the tree
first on PYTHONPATH, in a fresh interpreter, on a private ROS_DOMAIN_ID, and splits the command's wall time
(from before the interpreter starts to its exit) with the nodes' summary files and the recorder's log:
  * start-up  command start -> first block published (interpreter, CLI, recorder and stages importing,
              set-up, numba cache load, discovery, handshake)
  * streaming first block -> last block published (report.json stream_wall_s)
  * tail      last block -> command exit (nodes flush and exit, the recorder closes the bag, the report)
and `cpu`: user + system CPU s of the whole process tree (the command, the recorder and the three stages:
getrusage of the waited-for children), the figure that stays meaningful on a loaded machine.
Medians over the rounds per tree; the load average before each run is printed (a shared machine: compare the
trees' medians, not the absolute figures).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

STAGES = ("load_generator", "rotor_simulator", "virtual_accelerometer")


def one_run(tree: Path, duration: float, domain: int) -> dict[str, Any]:
    """One `up --record` of `tree`; its phases in s."""
    with tempfile.TemporaryDirectory(prefix="bench_up_") as tmp:
        out = Path(tmp) / "run"
        env = {**os.environ, "PYTHONPATH": str(tree), "ROS_DOMAIN_ID": str(domain),
               "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        load = os.getloadavg()[0]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.time()
        proc = subprocess.run(
            [sys.executable, "-m", "roadheader_twin.cli", "up", "--condition", "fp6", "--duration", str(duration),
             "--seed", "1", "--mode", "fast", "--record", str(out)],
            env=env, capture_output=True, text=True, check=False, cwd=tree,
        )
        t_end = time.time()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if proc.returncode != 0:
            raise RuntimeError(f"{tree}: exit {proc.returncode}: {proc.stdout[-500:]} {proc.stderr[-500:]}")
        logs = out / "logs"
        summaries = {n: json.loads((logs / f"{n}.json").read_text()) for n in STAGES}
        first = min(s["wall_first_publish"] for s in summaries.values())
        last = max(s["wall_last_publish"] for s in summaries.values())
        imported = max(s["wall_imported"] for s in summaries.values())
        return {"load": load, "total": t_end - t0, "startup": first - t0, "imports": imported - t0,
                "streaming": last - first, "tail": t_end - last, "cpu": cpu}


def main() -> None:
    """Interleaved rounds over the trees, then the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    results: dict[Path, list[dict[str, Any]]] = {t: [] for t in args.trees}
    domain = 150 + os.getpid() % 50
    for r in range(args.rounds):
        for tree in args.trees:
            row = one_run(tree.resolve(), args.duration, domain)
            results[tree].append(row)
            print(f"round {r + 1} {tree}: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items()), flush=True)
    print(f"\nmedians over {args.rounds} rounds (s):")
    keys = ("total", "startup", "imports", "streaming", "tail", "cpu", "load")
    print(f"  {'tree':40s} " + " ".join(f"{k:>9s}" for k in keys))
    for tree, rows in results.items():
        print(f"  {tree!s:40s} " + " ".join(f"{statistics.median(r[k] for r in rows):9.2f}" for k in keys))


if __name__ == "__main__":
    main()
