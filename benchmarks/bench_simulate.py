"""Benchmark of `simulate`: steps/s and real-time factor on one core, compilation apart.

Measures, for fp6 and fp10:
  * the full model at the spec's dt = 25 us (A-N1), the 20 s default run (20.5 s simulated),
  * the accuracy-controlled larger step (integrator.step_control=period_error: 250 us at the default 2 %
    period-error bound, 125 us at 1 %), with the head RMS difference against the dt = 25 us run printed
    next to the speed,
  * a plain-Python baseline of the same kernel (NUMBA_DISABLE_JIT=1) on a short run,
  * the kernel alone (--kernel): RotorIntegrator.feed over 2 s of loads in one call, CPU time
    (time.process_time), ns per step, best of --repeat; the figure to compare two versions of the kernel by
    (run them interleaved on a shared machine and compare minima).
wall time covers load generation, integration and the sensor model; compilation (or the cache load) and
the one-off model assembly (static equilibrium for A-D1) are reported apart.

usage: .venv/bin/python benchmarks/bench_simulate.py [--duration 20] [--repeat 3] [--python-duration 0.02]
       .venv/bin/python benchmarks/bench_simulate.py --kernel [--repeat 15]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.warmup import compile_kernels
from roadheader_twin.core.simulate import run
from roadheader_twin.output import summary

OPTIONS = {
    "dt=25us (spec)": [],
    "step_control=period_error (2 %, -> 250 us)": ["integrator.step_control=period_error"],
    "step_control, period_error 1 % (-> 125 us)": ["integrator.step_control=period_error",
                                                   "integrator.period_error=0.01"],
}
HEAD = ("head.ax", "head.ay")


def best_run(condition: str, overrides: list[str], duration: float, repeat: int) -> dict[str, float]:
    """The fastest of `repeat` runs: wall, steps/s, real-time factor and the head RMS."""
    config = load_config(condition, overrides)
    best: dict[str, float] | None = None
    for _ in range(repeat):
        result = run(config, seed=1, duration=duration)
        data = summary(result)
        steps = round(data["simulated_s"] / result.config.integrator.dt)
        entry = {
            "wall_s": result.wall_s,
            "jit_s": result.jit_s,
            "steps_per_s": steps / result.wall_s,
            "rtf": data["real_time_factor"],
            **{name: data["channels"][name]["rms"] for name in HEAD},
        }
        if best is None or entry["wall_s"] < best["wall_s"]:
            best = entry
    assert best is not None
    return best


PYTHON_BASELINE = """
import json, sys, time
from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
config = load_config(sys.argv[1], ["integrator.warmup=0"])
result = run(config, seed=1, duration=float(sys.argv[2]))
print(json.dumps({"wall_s": result.wall_s, "steps": round(float(sys.argv[2]) / config.integrator.dt)}))
"""


def python_baseline(condition: str, duration: float) -> dict[str, float]:
    """The same kernel interpreted by CPython (NUMBA_DISABLE_JIT=1)."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run(
        [sys.executable, "-c", PYTHON_BASELINE, condition, str(duration)],
        env=env, capture_output=True, text=True, check=True,
    )
    data = json.loads(done.stdout)
    return {"wall_s": data["wall_s"], "steps_per_s": data["steps"] / data["wall_s"],
            "rtf": duration / data["wall_s"]}


def kernel_only(condition: str, seconds: float, repeat: int) -> dict[str, float]:
    """CPU ns per step of RotorIntegrator.feed over `seconds` of loads (one block), best of `repeat`."""
    config = load_config(condition, ["integrator.warmup=0"])
    generator = LoadGenerator(config, seed=1, duration=seconds)
    block = generator.next_block(generator.n_load)
    integrator = RotorIntegrator(config)
    compile_kernels(config, integrator.rotor)
    best = float("inf")
    for _ in range(repeat):
        integrator = RotorIntegrator(config, integrator.rotor)
        start = time.process_time()
        integrator.feed(block)
        best = min(best, time.process_time() - start)
    steps = integrator.step
    return {"ns_per_step": 1e9 * best / steps, "steps": steps, "rtf": seconds / best}


def main() -> int:
    """Run the benchmark and print a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--python-duration", type=float, default=0.02)
    parser.add_argument("--json", type=Path, help="also write the figures here")
    parser.add_argument("--kernel", action="store_true", help="time the kernel alone (2 s of fp6 and fp10)")
    args = parser.parse_args()
    if args.kernel:
        kernel = {condition: kernel_only(condition, 2.0, args.repeat) for condition in ("fp6", "fp10")}
        for condition, entry in kernel.items():
            print(f"{condition}: kernel {entry['ns_per_step']:.0f} ns/step ({entry['rtf']:.1f}x real time, "
                  f"CPU time, best of {args.repeat})")
        if args.json:
            args.json.write_text(json.dumps(kernel, indent=2))
        return 0
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {time.strftime('%Y-%m-%d %H:%M')}")
    print(f"run: {args.duration:g} s analysed + 0.5 s warm-up, best of {args.repeat}\n")
    print("| condition | option | steps/s | x real time | wall s | JIT s | head.ax RMS diff | head.ay RMS diff |")
    print("|---|---|---|---|---|---|---|---|")
    figures: dict[str, dict[str, dict[str, float]]] = {}
    for condition in ("fp6", "fp10"):
        figures[condition] = {}
        reference: dict[str, float] | None = None
        for label, overrides in OPTIONS.items():
            entry = best_run(condition, overrides, args.duration, args.repeat)
            reference = reference or entry
            diffs = [100.0 * (entry[name] / reference[name] - 1.0) for name in HEAD]
            figures[condition][label] = entry | {f"{n}_rms_diff_pct": d for n, d in zip(HEAD, diffs, strict=True)}
            print(f"| {condition} | {label} | {entry['steps_per_s']:,.0f} | {entry['rtf']:.1f} | "
                  f"{entry['wall_s']:.3f} | {entry['jit_s']:.2f} | {diffs[0]:+.3f} % | {diffs[1]:+.3f} % |")
        base = python_baseline(condition, args.python_duration)
        figures[condition]["plain Python"] = base
        print(f"| {condition} | plain Python (NUMBA_DISABLE_JIT=1, {args.python_duration:g} s) | "
              f"{base['steps_per_s']:,.0f} | {base['rtf']:.4f} | {base['wall_s']:.2f} | - | - | - |")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
