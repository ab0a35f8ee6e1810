"""`roadheader-twin up`: the ROS 2 twin's nodes as supervised processes (roadheader_twin.ros.bringup).

`--duration inf` (paced mode only) runs until Ctrl-C, which ends it the way it ends any run: the nodes drain,
the bag (--record) is closed, the report gives the sim time reached, and the exit code is 130 (interrupted).

Exit codes: 0 the run completed (the sim time asked for was reached); 1 a node failed or stopped responding,
the run ended short of its sim time, or a fast run passed --timeout; 2 bad input (configuration, an
existing --record bag, a parameter a node refused); 3 the simulation diverged; 130 interrupted.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from roadheader_twin.commands.common import (
    add_config_options,
    add_scenario_option,
    check_out_dir,
    domain_id,
    out_path,
    positive_float,
    ros_namespace,
    seed,
    tcp_port,
)
from roadheader_twin.topics import NAMESPACE


def duration_or_unbounded(text: str) -> float:
    """argparse type of up --duration: a finite number > 0, or inf (until Ctrl-C; paced mode only)."""
    try:
        if float(text) == math.inf:
            return math.inf
    except ValueError:
        pass  # positive_float words the error
    return positive_float(text)


def baseline_param(path: str, dashboard: bool) -> str:
    """`up --baseline FILE` as the monitor's `baseline` parameter (the file read now: a bad one is exit 2)."""
    import json

    from roadheader_twin.errors import ArgumentError
    from roadheader_twin.monitor.baseline import load_baseline

    if not dashboard:
        raise ArgumentError("--baseline: only with --dashboard (the monitor it configures runs with it)")
    load_baseline(path)
    return f"baseline={json.dumps(str(Path(path).resolve()))}"  # a YAML string, whatever the path holds


def check_machine_pairs(pairs: list[str], baseline: str | None) -> None:
    """`up --machine-pairs`: needs --baseline, and every TWIN of TWIN=MEASURED in it (exit 2 otherwise)."""
    from roadheader_twin.errors import ArgumentError
    from roadheader_twin.monitor.baseline import load_baseline
    from roadheader_twin.monitor.residuals import ResidualMonitor, parse_pairs

    if baseline is None:
        raise ArgumentError("--machine-pairs: needs --baseline (the residuals are judged against its scatter)")
    loaded = load_baseline(baseline)
    ResidualMonitor(parse_pairs(pairs or [f"{c}={c}" for c in loaded.points[0].channels]), loaded)


def cmd_up(args: argparse.Namespace) -> int:
    """Start the nodes, supervise them until the run ends (or Ctrl-C), print the run report."""
    from roadheader_twin.ros.bringup import run_bringup
    from roadheader_twin.ros.bringup_options import BringupOptions

    if args.dashboard:  # before anything starts: a port in use is one line, exit 2
        from roadheader_twin.commands.dashboard import check_port

        check_port("127.0.0.1", args.dashboard_port, "ws")
        check_port("127.0.0.1", args.http_port, "http")
    monitor_params = list(args.monitor_params)
    if args.baseline is not None:
        monitor_params.append(baseline_param(args.baseline, args.dashboard))
    if args.machine_pairs is not None:
        check_machine_pairs(args.machine_pairs, args.baseline)

    if math.isfinite(args.duration):  # a finite run's pick loads are drawn at once by the load generator
        from roadheader_twin.checks import check_memory
        from roadheader_twin.core.config import load_config
        from roadheader_twin.core.config.sizing import factor_bytes

        check_memory(factor_bytes(load_config(args.condition, args.overrides), args.duration),
                     f"--duration {args.duration:g}", "the load generator draws a finite run's pick loads at "
                     "once; --duration inf (paced) streams them")
    if args.record:  # before any node starts: an unusable place must not cost the run
        check_out_dir(args.record, "--record")
    if args.log_dir:
        check_out_dir(args.log_dir, "--log-dir")
    options = BringupOptions(
        condition=args.condition,
        duration=args.duration,
        seed=args.seed,
        mode=args.mode,
        overrides=list(args.overrides),
        random=not args.no_random,
        record_dir=Path(args.record) if args.record else None,
        log_dir=Path(args.log_dir) if args.log_dir else None,
        domain_id=args.domain_id,
        run_timeout=args.timeout,
        silence_timeout=args.silence_timeout,
        dashboard=args.dashboard,
        dashboard_ports=(args.dashboard_port, args.http_port),
        monitor_params=monitor_params,
        namespace=args.namespace,
        follow=args.follow,
        estimator=args.estimator,
        machine_emulator=args.machine_emulator,
        machine_seed=args.machine_seed,
        machine_overrides=list(args.machine_overrides),
        machine_pairs=args.machine_pairs,
        scenario=args.scenario,
    )
    return run_bringup(options).exit_code


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the `up` subcommand."""
    up = sub.add_parser(
        "up",
        help="run the ROS 2 twin: load_generator, rotor_simulator, virtual_accelerometer",
        epilog="exit codes: 0 complete, 1 a node failed / stopped responding / run short of its sim time, "
        "2 bad input, 3 diverged, 130 interrupted",
    )
    add_config_options(up)
    add_scenario_option(up)
    up.add_argument(
        "--duration",
        type=duration_or_unbounded,
        default=20.0,
        help="analysed sim time in s (default 20); inf: run paced until Ctrl-C (exit 130)",
    )
    up.add_argument("--seed", type=seed, default=1, help="random seed >= 0 (A-N5, default 1)")
    up.add_argument("--namespace", type=ros_namespace, default=NAMESPACE,
                    help=f"namespace of every node and topic (default {NAMESPACE}; /machine: the machine emulator)")
    up.add_argument(
        "--mode",
        choices=("paced", "fast"),
        default="paced",
        help="paced: sim time at 1.0x wall clock; fast: lock-step, as fast as possible (default paced)",
    )
    up.add_argument("--record", type=out_path, metavar="DIR",
                    help="also record every twin topic into DIR/bag (logs in DIR/logs)")
    up.add_argument("--log-dir", type=out_path, metavar="DIR",
                    help="node logs and summaries (default DIR/logs or a temp dir)")
    up.add_argument(
        "--domain-id", type=domain_id,
        help="ROS_DOMAIN_ID of the nodes (default: inherited, else 1 + pid %% 101)",
    )
    up.add_argument("--no-random", action="store_true", help="drive with the mean pick loads")
    up.add_argument(
        "--timeout",
        type=positive_float,
        help="fast mode: wall-clock s after which an unfinished run is stopped and reported failed "
        "(default max(600, 10 x sim time))",
    )
    up.add_argument(
        "--silence-timeout",
        type=positive_float,
        default=10.0,
        help="s without a heartbeat after which a node counts as stopped (SIGSTOP, hung): it is killed and the "
        "run fails (default 10)",
    )
    up.add_argument(
        "--dashboard", action="store_true",
        help="also run the monitor node and the dashboard (Foxglove ws://localhost:8765, page http://localhost:8080)",
    )
    up.add_argument("--dashboard-port", type=tcp_port, default=8765, help="with --dashboard: WebSocket port (8765)")
    up.add_argument("--http-port", type=tcp_port, default=8080, help="with --dashboard: port of the page (8080)")
    up.add_argument(
        "--monitor-param", metavar="NAME=VALUE", action="append", default=[], dest="monitor_params",
        help="with --dashboard: a monitor parameter from the start, e.g. alert_mm_s=30 (repeatable; "
        "docs/monitoring.md)",
    )
    up.add_argument(
        "--estimator", action="store_true",
        help="also run the load_estimator node: estimated head loads, bearing loads and life, rock strength "
             "from the accelerations (docs/estimation.md)",
    )
    up.add_argument(
        "--follow", action="store_true",
        help="also run the machine_follower: the machine's /machine/state (telemetry csv|parquet|opcua, a bag) "
        "becomes operating-point requests of the twin (docs/sync.md)",
    )
    up.add_argument(
        "--machine-emulator", metavar="CONDITION",
        help="also run a second twin as the machine in /machine (its telemetry on /machine/state, its "
        "accelerations on /machine/acceleration) and the follower (paced only; docs/sync.md)",
    )
    up.add_argument("--machine-seed", type=seed, help="with --machine-emulator: the machine's seed (default seed + 1)")
    up.add_argument(
        "--machine-set", dest="machine_overrides", action="append", default=[], metavar="KEY=VALUE",
        help="with --machine-emulator: a configuration override of the machine (repeatable)",
    )
    up.add_argument(
        "--baseline", metavar="FILE",
        help="with --dashboard: the monitor's alert/trip levels from a baseline (roadheader-twin baseline; "
        "docs/sync.md)",
    )
    up.add_argument(
        "--machine-pairs", nargs="*", metavar="TWIN=MEASURED",
        help="with --dashboard --baseline: also monitor the machine's namespace (/machine) and publish the "
        "residuals machine - twin of these pairs (none given: every channel with its namesake; docs/sync.md)",
    )
    up.set_defaults(handler=cmd_up)
