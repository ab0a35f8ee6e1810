"""Interleaved A/B of the kernel across source trees: ns/step and cold numba compile, CPU time, best-of.

On a shared machine only interleaved comparisons mean anything: each round runs every tree once, in a fresh
process with PYTHONPATH=TREE (a `git archive REV | tar -x -C DIR` checkout, or a worktree), and the table
takes the minimum over the rounds. Works on trees back to 243831f (before the kernel refactor of issue 8).

  * speed (default): 2 s of fp6 and fp10 loads fed in one block to a fresh RotorIntegrator, best of --repeat
    per process: `feed` is what `bench_simulate.py --kernel` reports (it includes the initial state and the
    concatenation of the outputs, ~60 ns/step here), `kernel` the compiled time loop's call inside it;
  * --cold: compile_kernels (or 243831f's simulate.compile_kernels) with an empty numba cache
    (NUMBA_CACHE_DIR set to a new temporary folder, as after deleting __pycache__/*.nb[ic]), then warm;
    --set adds overrides (e.g. shell.enabled=true) to either.

usage: .venv/bin/python benchmarks/bench_kernel_ab.py [--rounds 5] [--repeat 15] [--set KEY=VALUE] TREE [TREE ...]
       .venv/bin/python benchmarks/bench_kernel_ab.py --cold [--rounds 2] [--set KEY=VALUE] TREE [TREE ...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

SPEED = """
import json, sys, time
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import integrator as im
from roadheader_twin.core.model import newmark
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
repeat = int(sys.argv[1])
overrides = sys.argv[2:]  # --set KEY=VALUE (e.g. shell.enabled=true)
spent = [0.0]
def timed(kernel):
    def call(*args):
        start = time.process_time()
        result = kernel(*args)
        spent[0] += time.process_time() - start
        return result
    return call
if hasattr(im, "kernel_for"):  # the per-shape time loops (issue 8 parity)
    pick = im.kernel_for
    im.kernel_for = lambda model, *rest: timed(pick(model, *rest))
elif hasattr(im, "newmark_advance"):
    im.newmark_advance = timed(im.newmark_advance)
else:  # 243831f calls it through the module
    newmark.newmark_advance = timed(newmark.newmark_advance)
figures = {}
for condition in ("fp6", "fp10"):
    config = load_config(condition, ["integrator.warmup=0", *overrides])
    generator = LoadGenerator(config, seed=1, duration=2.0)
    block = generator.next_block(generator.n_load)
    integrator = RotorIntegrator(config)
    integrator.feed(block)  # compiled or loaded from the cache
    feed = kernel = float("inf")
    for _ in range(repeat):
        integrator = RotorIntegrator(config, integrator.rotor)
        spent[0] = 0.0
        start = time.process_time()
        integrator.feed(block)
        feed = min(feed, time.process_time() - start)
        kernel = min(kernel, spent[0])
    figures[condition] = {"feed": 1e9 * feed / integrator.step, "kernel": 1e9 * kernel / integrator.step}
print(json.dumps(figures))
"""

COLD = """
import json, sys, time
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.rotor import build_rotor
try:
    from roadheader_twin.core.model.warmup import compile_kernels
except ImportError:  # 243831f
    from roadheader_twin.core.simulate import compile_kernels
config = load_config("fp6", sys.argv[1:])
rotor = build_rotor(config)
cpu = time.process_time()
wall = compile_kernels(config, rotor)
print(json.dumps({"wall": wall, "cpu": time.process_time() - cpu}))
"""


def run(tree: Path, code: str, args: list[str], env: dict[str, str]) -> dict[str, Any]:
    """Run `code` in a fresh interpreter on `tree`'s sources; returns its JSON line."""
    done = subprocess.run(
        [sys.executable, "-c", code, *args], cwd=tree, env=env | {"PYTHONPATH": str(tree)},
        capture_output=True, text=True, check=True,
    )
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def load_average() -> str:
    """The 1-minute load average (other sessions' work on the machine)."""
    return Path("/proc/loadavg").read_text().split()[0] if Path("/proc/loadavg").exists() else "?"


def main() -> int:
    """Interleave the trees for --rounds rounds; print every round and the minima."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--cold", action="store_true", help="time a cold numba compile instead")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    best: dict[str, dict[str, float]] = {}
    for round_no in range(1, args.rounds + 1):
        for tree in args.trees:
            name = f"{tree.name}{' ' + ' '.join(args.overrides) if args.overrides else ''}"
            if args.cold:
                with tempfile.TemporaryDirectory(prefix="numba-cold-") as cache:
                    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
                    cold = run(tree, COLD, args.overrides, env)
                    warm = run(tree, COLD, args.overrides, env)
                row = {"cold wall s": float(cold["wall"]), "cold CPU s": float(cold["cpu"]),
                       "warm wall s": float(warm["wall"])}
            else:
                figures = run(tree, SPEED, [str(args.repeat), *args.overrides], dict(os.environ))
                row = {f"{c} {k}": float(v) for c, entry in figures.items() for k, v in entry.items()}
            best[name] = {k: min(v, best.get(name, {}).get(k, v)) for k, v in row.items()}
            print(f"round {round_no} {name}: " + ", ".join(f"{k} {v:.2f}" if args.cold else f"{k} {v:.0f}"
                                                            for k, v in row.items()) + f" (load {load_average()})")
    print("\nminimum over the rounds:")
    for name, row in best.items():
        print(f"{name}: " + ", ".join(f"{k} {v:.2f}" if args.cold else f"{k} {v:.0f}" for k, v in row.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
