"""`roadheader-twin simulate` and `roadheader-twin modes`: the offline physics core."""

from __future__ import annotations

import argparse
import json

from roadheader_twin.commands.common import (
    add_config_options,
    add_scenario_option,
    check_out_dir,
    check_run_size,
    out_path,
    positive_float,
    prepare_out_dir,
    run_scenario,
    seed,
)


def cmd_simulate(args: argparse.Namespace) -> int:
    """Offline simulation: time series, summary.json and a bag in --out."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.core.simulate import run
    from roadheader_twin.errors import PathError
    from roadheader_twin.output import BAG, OUTPUT_FILES, write_simulation
    from roadheader_twin.progress import Progress

    config = load_config(args.condition, args.overrides)
    scenario = run_scenario(args, config)
    check_out_dir(args.out, outputs=OUTPUT_FILES)  # before the run: an unusable --out must not cost it
    check_run_size(config, args.duration)
    out = prepare_out_dir(args.out, outputs=OUTPUT_FILES)
    if not args.no_bag and (out / BAG).exists():  # the bag writer never overwrites a bag
        raise PathError(out / BAG, "exists already (an earlier run?): choose another --out, remove it or --no-bag")
    total = config.integrator.warmup + args.duration
    with Progress("simulate", total, enabled=total >= 2.0) as progress:
        result = run(config, args.seed, args.duration, random=not args.no_random, progress=progress.update,
                     scenario=scenario)
        progress.close(failed=result.diverged is not None)  # a diverged run: its error is the one line left
    data = write_simulation(result, out, bag=not args.no_bag)
    if result.diverged is not None:
        raise result.diverged
    head = data["channels"]
    print(
        f"simulated {data['simulated_s']:.2f} s of {config.condition} in {data['wall_s']:.2f} s "
        f"({data['real_time_factor']:.1f}x real time, JIT {data['jit_s']:.1f} s) -> {args.out}"
    )
    for name, stats in head.items():
        unit = "rad/s^2" if name.endswith("alpha") else "m/s^2"
        print(
            f"  {name:12s} max {stats['max']:9.3f}  variance {stats['variance']:10.3f}  rms {stats['rms']:8.3f} {unit}"
        )
    return 0


def cmd_modes(args: argparse.Namespace) -> int:
    """Linearised natural frequencies at the mean-load equilibrium."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.core.model.modes import modal_analysis
    from roadheader_twin.core.model.rotor import build_rotor

    result = modal_analysis(build_rotor(load_config(args.condition, args.overrides)))
    if args.json:
        print(
            json.dumps(
                {"modes": [m.to_dict() for m in result.modes], "real_roots_per_s": list(result.real_roots)},
                indent=2,
            )
        )
        return 0
    print(f"{'f [Hz]':>10s} {'zeta':>8s}  dominant DOF")
    for mode in result.modes:
        print(f"{mode.frequency_hz:10.2f} {mode.damping_ratio:8.4f}  {mode.dominant_dof}")
    print("real roots [1/s]: " + ", ".join(f"{r:.4g}" for r in result.real_roots))
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the subcommands of this module."""
    simulate = sub.add_parser("simulate", help="offline simulation: time series, summary.json, bag")
    add_config_options(simulate)
    add_scenario_option(simulate)
    simulate.add_argument("--duration", type=positive_float, default=20.0, help="analysed time in s (default 20)")
    simulate.add_argument("--seed", type=seed, default=1, help="random seed >= 0 (A-N5, default 1)")
    simulate.add_argument("--out", type=out_path, required=True, help="output folder (created; files in it replaced)")
    simulate.add_argument("--no-random", action="store_true", help="drive with the mean pick loads")
    simulate.add_argument("--no-bag", action="store_true", help="skip writing DIR/bag/")
    simulate.set_defaults(handler=cmd_simulate)

    modes = sub.add_parser("modes", help="linearised natural frequencies and damping ratios")
    add_config_options(modes)
    modes.add_argument("--json", action="store_true", help="print JSON")
    modes.set_defaults(handler=cmd_modes)
