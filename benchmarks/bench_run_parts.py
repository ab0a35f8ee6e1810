"""CPU of one calibration-style run and of its model assembly (the part a sweep worker now builds once per point).

usage: .venv/bin/python benchmarks/bench_run_parts.py [--repeats 3] [--duration 20] [--set KEY=VALUE ...]

Default: `calibrate --reference paper`'s configuration (fp6, shell + impacts, the step pinned as calibrate pins
it). Prints, per repeat, the process CPU (user + system, s) of build_rotor (the cage-averaged static equilibrium)
and of a whole `simulate.run` that builds its own model, and their ratio: the share of every run's CPU that the
per-worker model cache (sweep/task.py `_rotor`) saves for each seed after a point's first. CPU times, so they
mean something on a loaded machine too (inflated alike).
"""

from __future__ import annotations

import argparse
import statistics
import time

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.step_control import resolve_step
from roadheader_twin.core.simulate import run

PAPER = ["shell.enabled=true", "load.impacts.enabled=true"]


def main() -> None:
    """Warm the kernels, then time the parts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--set", dest="overrides", action="append", default=None)
    args = parser.parse_args()
    overrides = PAPER if args.overrides is None else args.overrides
    step = resolve_step(load_config("fp6", overrides)).integrator
    pinned = [*overrides, "integrator.step_control=fixed", f"integrator.dt={step.dt!r}",
              f"integrator.output_every={step.output_every}"]
    config = load_config("fp6", pinned)
    run(config, 1, 0.5)  # kernels compiled or loaded
    shares = []
    for k in range(args.repeats):
        t0 = time.process_time()
        build_rotor(config)
        t1 = time.process_time()
        run(config, 2 + k, args.duration)
        t2 = time.process_time()
        shares.append((t1 - t0) / (t2 - t1))
        print(f"repeat {k + 1}: build_rotor {t1 - t0:.3f} s CPU, run of {args.duration:g} s {t2 - t1:.3f} s CPU "
              f"({100 * shares[-1]:.1f} %)", flush=True)
    print(f"median share of the model assembly: {100 * statistics.median(shares):.1f} %")


if __name__ == "__main__":
    main()
