"""`roadheader-twin calibrate`: fit the twin to the paper or a measurement on the sweep engine (docs/calibration.md)."""

from __future__ import annotations

import argparse
import sys

from roadheader_twin.commands.common import (
    add_config_options,
    add_scenario_option,
    nonempty,
    out_path,
    positive_float,
    positive_int,
    run_scenario,
    scheduler_address,
)
from roadheader_twin.commands.compare import channel_map

DEFAULT_SEEDS = 4


def cmd_calibrate(args: argparse.Namespace) -> int:
    """Validate everything, fit, write DIR/calibrated.yaml, DIR/calibration.json and DIR/report.html."""
    from roadheader_twin.calibrate.outcome import CalibrationRequest
    from roadheader_twin.calibrate.session import calibrate
    from roadheader_twin.core.config import load_config

    request = CalibrationRequest(
        condition=args.condition, reference=args.reference, out=args.out, overrides=tuple(args.overrides),
        mapping=tuple(args.map), fits=tuple(args.fit), seeds=args.seeds, duration=args.duration,
        workers=args.workers, scheduler=args.scheduler, starts=args.starts, max_steps=args.max_steps,
        scenario=run_scenario(args, load_config(args.condition, args.overrides)),
    )
    outcome = calibrate(request)
    summary = outcome.files["summary"]
    for e in outcome.estimates:
        verdict = "identifiable" if e.identifiable else "not identifiable: " + "; ".join(e.reasons)
        print(f"  {e.key} = {e.value:.5g}  95 % [{e.ci95[0]:.4g}, {e.ci95[1]:.4g}]  {verdict}")
    evaluations = len(outcome.history)
    print(f"calibrated {args.condition} to {outcome.problem.targets.name}: objective {outcome.start.chi2:.4g} -> "
          f"{outcome.fit.best.chi2:.4g} in {evaluations} evaluations ({evaluations * len(outcome.problem.seeds)} "
          f"runs), {outcome.wall_s:.1f} s")
    print(f"overlay: {outcome.files['overlay'].resolve()}")
    print(f"summary: {summary.resolve()}")
    print(f"report:  {outcome.files['report'].resolve()}")
    sys.stdout.flush()
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the calibrate subcommand."""
    cal = sub.add_parser("calibrate", help="fit the twin's parameters to the paper or a measurement (Dask)")
    add_config_options(cal)
    add_scenario_option(cal)
    cal.add_argument("--reference", type=nonempty, required=True, help="paper (Tables 2-3 of the fp6 wall test) "
                     "or a measurement file compare reads (.uff .unv .58 .mat .csv)")
    cal.add_argument("--map", type=channel_map, action="append", default=[], metavar="TWIN=MEASURED",
                     help="pair a twin channel with a measured channel or spectrum by name (repeatable); with "
                     "--reference paper: TWIN=cutting_head.x|cutting_head.y|cutting_head.z|cutting_arm.y")
    cal.add_argument("--fit", action="append", default=[], metavar="KEY[=LO:HI]",
                     help="fit this configuration key, optionally in [LO, HI] (repeatable; default: load.V_Z, "
                     "load.V_Y, load.alpha, rotor.xi_h, load.P_cut)")
    cal.add_argument("--seeds", type=positive_int, default=DEFAULT_SEEDS,
                     help=f"runs per candidate, seeds 1..N, the same for every candidate (default {DEFAULT_SEEDS})")
    cal.add_argument("--duration", type=positive_float, default=20.0, help="analysed time per run in s (default 20)")
    engine = cal.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=positive_int, help="local worker processes (default: the machine's cores)")
    engine.add_argument("--scheduler", type=scheduler_address, metavar="tcp://HOST:PORT",
                        help="run on an existing Dask scheduler")
    cal.add_argument("--starts", type=positive_int, default=1,
                     help="local fits from this many start points (1 = the configured values; more: Sobol' points)")
    cal.add_argument("--max-steps", type=positive_int, default=30, help="objective evaluations per local fit")
    cal.add_argument("--out", type=out_path, required=True,
                     help="output folder: calibrated.yaml, calibration.json, report.html")
    cal.set_defaults(handler=cmd_calibrate)
