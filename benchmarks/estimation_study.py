"""Validation study of the inverse twin (docs/estimation.md): the twin as the machine, unseen seeds, random
loads, 2 % sensor noise, only the named channels; the same with the model's boom stiffness off by 10 %.

    python benchmarks/estimation_study.py --seeds 21,22,23 --duration 8 [--channels shell.ax,shell.ay]

Prints one JSON line per seed and model: correlation and RMS error per load axis (0.5-50 Hz), bearing-force
RMS ratio, L10 consumption ratio.
"""

from __future__ import annotations

import argparse
import json

from roadheader_twin.core.config import load_config
from roadheader_twin.estimation.study import seed_study


def main() -> None:
    """Run the study."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", default="21,22,23")
    parser.add_argument("--duration", type=float, default=8.0)
    parser.add_argument("--channels", default="shell.ax,shell.ay")
    parser.add_argument("--noise", type=float, default=0.02)
    args = parser.parse_args()
    names = tuple(args.channels.split(","))
    config = load_config("fp6", ["shell.enabled=true"])
    for seed in (int(s) for s in args.seeds.split(",")):
        for label, figures in seed_study(config, seed, args.duration, names, args.noise).items():
            print(json.dumps({"seed": seed, "model": label, **figures}), flush=True)


if __name__ == "__main__":
    main()
