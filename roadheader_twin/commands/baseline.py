"""`roadheader-twin baseline`: the healthy twin's indicator distributions and alarm levels (docs/sync.md)."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from roadheader_twin.commands.common import add_config_options, positive_float, positive_int

DEFAULT_DURATION_S = 60.0


def quantile(text: str) -> float:
    """argparse type: a number strictly between 0 and 1."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number between 0 and 1, got {text!r}") from None
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"must be between 0 and 1 (exclusive), got {text}")
    return value


def check_out_file(out: Path) -> None:
    """PathError unless `out` can be written as a file: not a folder, its folder exists and is writable."""
    from roadheader_twin.errors import PathError

    if str(out) in ("", "."):
        raise PathError(out, "expected a file name, e.g. baseline.yaml")
    if out.is_dir():
        raise PathError(out, "is a folder; expected a file name, e.g. baseline.yaml")
    parent = out.parent if str(out.parent) else Path()
    if not parent.is_dir():
        raise PathError(parent, "no such folder (for --out)")
    if not os.access(parent, os.W_OK):
        raise PathError(parent, "not writable (for --out)")


def cmd_baseline(args: argparse.Namespace) -> int:
    """Check the request (run count against the trip quantile), run the seeds, write the baseline YAML."""
    from roadheader_twin.monitor.baseline import write_baseline
    from roadheader_twin.sweep.baseline import BaselineRequest, baseline_run, compute_baseline, describe, in_process
    from roadheader_twin.sweep.design import RunSpec, SweepSettings, build_design, parse_seeds
    from roadheader_twin.sweep.engine import SweepEngine
    from roadheader_twin.sweep.progress import SweepProgress
    from roadheader_twin.sweep.task import Row

    out = Path(args.out)
    check_out_file(out)
    seeds = parse_seeds(args.seeds)
    request = BaselineRequest(args.condition, tuple(args.overrides), args.duration, seeds,
                              args.alert_quantile, args.trip_quantile)
    request.check()  # before any run: too few seeds for the quantile is exit 2 at once
    design = build_design(args.condition, args.overrides, args.grid)
    total = len(design.points) * len(seeds)
    print(f"baseline: {total} runs ({len(design.points)} operating points x {len(seeds)} seeds x "
          f"{args.duration:g} s)", file=sys.stderr)
    with SweepProgress(total) as bar:

        def progress_rows(settings: SweepSettings, specs: Sequence[RunSpec], on_row: Callable[[Row], None]) -> None:
            def counted(row: Row) -> None:
                bar.update(str(row["status"]))
                on_row(row)

            if args.workers == 1 and args.scheduler is None:
                in_process(settings, specs, counted)
                return
            with SweepEngine(args.workers, args.scheduler, dashboard=False) as engine:
                engine.map_rows(settings, specs, counted, function=baseline_run)

        baseline = compute_baseline(request, design, progress_rows)
    write_baseline(baseline, out)
    print("\n".join(describe(baseline)))
    print(f"baseline -> {out} (alert p{100 * args.alert_quantile:g}, trip p{100 * args.trip_quantile:g}; "
          "load it with up --dashboard --baseline FILE)")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the baseline subcommand."""
    p = sub.add_parser("baseline", help="alarm levels from the healthy twin's indicator distributions (YAML)")
    add_config_options(p)
    p.add_argument("--seeds", required=True, help="seeds of the healthy runs, e.g. 1-50")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=v1,v2,...",
                   help="operating points, e.g. drive.speed_rpm=27,41,55 (repeatable; full product)")
    p.add_argument("--duration", type=positive_float, default=DEFAULT_DURATION_S,
                   help=f"analysed s per run (default {DEFAULT_DURATION_S:g})")
    p.add_argument("--alert-quantile", type=quantile, default=0.99, help="quantile of WARN (default 0.99)")
    p.add_argument("--trip-quantile", type=quantile, default=0.999, help="quantile of ERROR (default 0.999)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=positive_int,
                        help="local worker processes (default: the machine's cores; 1: in this process)")
    engine.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask scheduler")
    p.add_argument("--out", required=True, help="the baseline YAML file to write")
    p.set_defaults(handler=cmd_baseline)
