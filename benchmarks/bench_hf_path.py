"""Cost of the high-frequency path (docs/model.md S-HF1..S-HF4): kernel ns/step and real-time factors.

The kernel alone (RotorIntegrator.feed over 2 s of fp6 loads in one call, CPU time, best of --repeat) for the
default rotor, the shell (S-H1), the housings on ground (hf_path) and on the shell, and fp6_hf as it runs (the
housings on the shell, every step recorded); then `simulate.run` of fp6_hf (loads, kernel, the 25.6 kHz sensor
chain with the mount, states dropped) for --duration s: CPU s per simulated s. CPU time, so that a loaded shared
machine changes the figures less than wall time would; compare the ratios.

usage: PYTHONPATH=. .venv/bin/python benchmarks/bench_hf_path.py [--repeat 3] [--duration 5]
"""

from __future__ import annotations

import argparse
import os
import time

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.simulate import run

VARIANTS = {
    "fp6 default (MODEL.md)": ("fp6", []),
    "fp6 + shell (S-H1)": ("fp6", ["shell.enabled=true"]),
    "fp6 + housings on ground (S-HF1)": ("fp6", ["hf_path.enabled=true"]),
    "fp6 + shell + housings": ("fp6", ["shell.enabled=true", "hf_path.enabled=true"]),
    "fp6_hf (shell + housings, every step recorded)": ("fp6_hf", []),
}


def kernel_ns_per_step(condition: str, sets: list[str], repeat: int) -> tuple[float, float]:
    """(best CPU ns per step, dt in s) of RotorIntegrator.feed over 2 s of loads."""
    config = load_config(condition, sets)
    block = LoadGenerator(config, 1, 2.0).next_block(8000)
    RotorIntegrator(config).feed(block)  # compile or load the cache
    best = float("inf")
    for _ in range(repeat):
        integrator = RotorIntegrator(config)
        start = time.process_time()
        integrator.feed(block)
        best = min(best, (time.process_time() - start) / integrator.step * 1e9)
    return best, config.integrator.dt


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=5.0)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f}")
    base = None
    for label, (condition, sets) in VARIANTS.items():
        ns, dt = kernel_ns_per_step(condition, sets, args.repeat)
        base = base or ns
        print(f"{label:48s} {ns:7.0f} ns/step  x{ns / base:4.2f}  kernel {dt * 1e9 / ns:5.1f}x real time")
    config = load_config("fp6_hf")
    run(config, 1, 0.1, keep_states=False)
    start = time.process_time()
    result = run(config, 1, args.duration, keep_states=False)
    cpu = time.process_time() - start
    simulated = config.integrator.warmup + args.duration
    print(f"simulate.run fp6_hf {simulated:g} s: CPU {cpu:.2f} s = {simulated / cpu:.1f}x real time "
          f"(wall {result.wall_s:.2f} s)")


if __name__ == "__main__":
    main()
