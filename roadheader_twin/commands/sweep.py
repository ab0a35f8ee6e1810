"""`roadheader-twin sweep`: Monte Carlo runs and parameter sweeps on dask.distributed (docs/sweeps.md)."""

from __future__ import annotations

import argparse
import sys

from roadheader_twin.commands.common import (
    add_config_options,
    add_scenario_option,
    check_out_dir,
    check_run_size,
    out_path,
    positive_float,
    positive_int,
    run_scenario,
    scheduler_address,
)

DEFAULT_SEEDS = "1-10"
SWEEP_FILES = ("runs.parquet", "runs.csv", "summary.json", "report.html")  # what a sweep writes into --out


def cmd_sweep(args: argparse.Namespace) -> int:
    """Validate the whole design, then run what DIR does not hold yet and write the results."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.sweep.design import (
        STEP_DEFAULT,
        SweepSettings,
        build_design,
        build_table,
        config_digest,
        parse_seeds,
    )
    from roadheader_twin.sweep.engine import SweepEngine, default_workers
    from roadheader_twin.sweep.runner import TIMESERIES, run_sweep

    out = check_out_dir(args.out, outputs=SWEEP_FILES)
    seeds = parse_seeds(args.seeds)
    design = build_design(
        args.condition, args.overrides, args.grid, args.sample, args.samples, args.design, args.sensitivity
    )
    workers = None if args.scheduler else (args.workers or default_workers())
    check_run_size(load_config(args.condition, [STEP_DEFAULT, *args.overrides]), args.duration, processes=workers)
    settings = SweepSettings(
        condition=args.condition,
        overrides=tuple(args.overrides),
        duration=args.duration,
        random=not args.no_random,
        timeseries_dir=str((out / TIMESERIES).resolve()) if args.keep_timeseries else None,
        config_digest=config_digest(args.condition),
        scenario=run_scenario(args, load_config(args.condition, args.overrides)),
    )
    table = build_table(settings, design, seeds)
    with SweepEngine(args.workers, args.scheduler) as engine:

        def on_start(missing: int, reused: int) -> None:
            where = f"scheduler {engine.address()}" if args.scheduler else "a local Dask cluster"
            print(
                f"sweep: {len(table)} runs ({len(design.points)} points x {len(seeds)} seeds), {reused} already in "
                f"{out}, {missing} to compute on {engine.threads()} workers of {where}",
                file=sys.stderr,
            )
            if engine.dashboard_link:
                print(f"sweep: Dask dashboard {engine.dashboard_link}", file=sys.stderr)

        outcome = run_sweep(
            table, out, engine, target_sem=args.target_sem, on_start=on_start, close_engine_early=True
        )
    counts = outcome.summary["runs"]
    print(
        f"{counts['total']} runs: {counts['ok']} ok, {counts['diverged']} diverged, {counts['failed']} failed "
        f"({outcome.computed} computed now, {outcome.reused} reused) in {outcome.wall_s:.1f} s -> {out}"
    )
    for point in outcome.summary["points"][:10] if design.channels else []:
        first = design.channels[0]
        head = point["channels"][first.name]["rms"]
        where = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in point["params"].items())
        if head["n"]:
            sem = f" ± {head['sem']:.3f}" if head["sem"] is not None else ""
            print(f"  {where or 'all runs'}: {first.name} rms {head['mean']:.3f}{sem} {first.unit} (n = {head['n']})")
    if outcome.failed:
        print(
            f"roadheader-twin: error: {outcome.failed} runs failed (status/reason in {out / 'runs.csv'}); "
            "the same command runs them again",
            file=sys.stderr,
        )
        return 1
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the sweep subcommand."""
    sweep = sub.add_parser("sweep", help="Monte Carlo runs and parameter sweeps on Dask (runs.parquet, report)")
    add_config_options(sweep)
    add_scenario_option(sweep)
    sweep.add_argument("--seeds", default=DEFAULT_SEEDS, help=f"seeds, e.g. 1-1000 or 1,2,7 (default {DEFAULT_SEEDS})")
    sweep.add_argument("--grid", action="append", default=[], metavar="KEY=v1,v2,...",
                       help="full product of these values of a configuration key (repeatable)")
    sweep.add_argument("--sample", action="append", default=[], metavar="KEY=LO:HI",
                       help="sample a continuous key over [LO, HI] (repeatable; needs --samples)")
    sweep.add_argument("--samples", type=positive_int,
                       help="number of sampled points (Sobol' base N with --sensitivity)")
    sweep.add_argument("--design", default="sobol", choices=("sobol", "lhs"), help="sampling design (default sobol)")
    sweep.add_argument("--sensitivity", action="store_true", help="Sobol indices (SALib) of each channel's RMS")
    sweep.add_argument("--duration", type=positive_float, default=20.0, help="analysed time per run in s (default 20)")
    sweep.add_argument("--no-random", action="store_true", help="drive with the mean pick loads")
    engine = sweep.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=positive_int, help="local worker processes (default: the machine's cores)")
    engine.add_argument("--scheduler", type=scheduler_address, metavar="tcp://HOST:PORT",
                        help="run on an existing Dask scheduler")
    sweep.add_argument("--keep-timeseries", action="store_true", help="also write DIR/timeseries/RUN_KEY/*.npz")
    sweep.add_argument("--target-sem", type=positive_float, default=0.01,
                       help="relative standard error for the runs-needed estimate (default 0.01 = 1 %%)")
    sweep.add_argument("--out", type=out_path, required=True, help="output folder (a re-run resumes it)")
    sweep.set_defaults(handler=cmd_sweep)
