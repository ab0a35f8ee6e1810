"""A condition against the paper's Table 2, measured as the calibration measures it (calibrate/check.py).

usage: .venv/bin/python benchmarks/check_condition.py [--condition fp6_paper] [--seeds 101-116] [--duration 20]

Prints per Table 2 channel the twin's RMS over the seeds and the mean of its maxima against the paper, the
relative deviations and the seed standard error of the RMS; the figures of docs/calibration.md, "The shipped
condition". Seeds 1-4 are the calibration's own (in sample); other seeds are out of sample.
"""

from __future__ import annotations

import argparse
import json
import time

from roadheader_twin.calibrate.check import table2_check
from roadheader_twin.sweep.design import parse_seeds


def main() -> None:
    """Run the check and print its table (and one JSON line)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--condition", default="fp6_paper")
    parser.add_argument("--seeds", default="101-116")
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    start = time.perf_counter()
    checks = table2_check(args.condition, seeds, args.duration)
    print(f"{args.condition}, seeds {args.seeds} ({len(seeds)}), {args.duration:g} s each, accelerated step, "
          f"{time.perf_counter() - start:.0f} s")
    print(f"{'channel':16s} {'paper':>34s} {'RMS':>7s} {'dRMS':>7s} {'+-sem':>6s} {'max':>7s} {'dmax':>7s}")
    for c in checks:
        print(f"{c.channel:16s} {c.label:>34s} {c.rms:7.3f} {c.rms_error:+7.1%} {c.sem_ln_rms:6.1%} "
              f"{c.max_abs:7.2f} {c.max_error:+7.1%}   (paper {c.paper_rms:g} / {c.paper_max:g})")
    print(json.dumps({c.channel: {"rms": c.rms, "max": c.max_abs, "sem_ln_rms": c.sem_ln_rms} for c in checks}))


if __name__ == "__main__":
    main()
