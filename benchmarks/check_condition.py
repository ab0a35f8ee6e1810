"""A condition against the paper's Table 2, measured as the calibration measures it (calibrate/check.py).

usage: .venv/bin/python benchmarks/check_condition.py [--condition fp6_paper] [--seeds 101-116] [--duration 20]
       [--set KEY=VALUE ...]

Prints per Table 2 channel the twin's RMS over the seeds and the mean of its maxima against the paper, the
relative deviations and the seed standard error of the RMS; the figures of docs/calibration.md, "The shipped
condition". Seeds 1-4 are the calibration's own (in sample); other seeds are out of sample. Then, from the same
runs, which Table 3 points the seed-mean PSD shows within one E-T8 bin (calibrate/check.py, table3_check).
"""

from __future__ import annotations

import argparse
import json
import time

from roadheader_twin.calibrate.check import channel_records, check_config, table2_check, table3_check
from roadheader_twin.calibrate.targets import PAPER, load_targets
from roadheader_twin.sweep.design import parse_seeds


def main() -> None:
    """Run the check and print its table (and one JSON line)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--condition", default="fp6_paper")
    parser.add_argument("--seeds", default="101-116")
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    seeds = parse_seeds(args.seeds)
    start = time.perf_counter()
    config = check_config(args.condition, args.set)
    names = [t.channel for t in load_targets(config, PAPER, {}, args.duration).channels]
    records = channel_records(config, seeds, args.duration, names)
    checks = table2_check(args.condition, seeds, args.duration, args.set, records)
    print(f"{args.condition}, seeds {args.seeds} ({len(seeds)}), {args.duration:g} s each, accelerated step, "
          f"{time.perf_counter() - start:.0f} s")
    print(f"{'channel':16s} {'paper':>34s} {'RMS':>7s} {'dRMS':>7s} {'+-sem':>6s} {'max':>7s} {'dmax':>7s}")
    for c in checks:
        print(f"{c.channel:16s} {c.label:>34s} {c.rms:7.3f} {c.rms_error:+7.1%} {c.sem_ln_rms:6.1%} "
              f"{c.max_abs:7.2f} {c.max_error:+7.1%}   (paper {c.paper_rms:g} / {c.paper_max:g})")
    print(json.dumps({c.channel: {"rms": c.rms, "max": c.max_abs, "sem_ln_rms": c.sem_ln_rms} for c in checks}))
    for t in table3_check(args.condition, seeds, args.duration, args.set, records):
        twin = ", ".join(f"{m.reference.frequency:g}->{m.twin.frequency:.2f}" for m in t.matches if m.twin)
        print(f"Table 3 {t.channel:16s} {len(t.explained_hz)} of {len(t.matches)} within one bin: {twin}; "
              f"unexplained {t.unexplained_hz}")


if __name__ == "__main__":
    main()
