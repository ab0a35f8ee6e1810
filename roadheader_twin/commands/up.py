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

from roadheader_twin.commands.common import add_config_options, add_scenario_option, positive_float, tcp_port


def duration_or_unbounded(text: str) -> float:
    """argparse type of up --duration: a finite number > 0, or inf (until Ctrl-C; paced mode only)."""
    try:
        if float(text) == math.inf:
            return math.inf
    except ValueError:
        pass  # positive_float words the error
    return positive_float(text)


def cmd_up(args: argparse.Namespace) -> int:
    """Start the nodes, supervise them until the run ends (or Ctrl-C), print the run report."""
    from roadheader_twin.ros.bringup import BringupOptions, run_bringup

    if args.dashboard:  # before anything starts: a port in use is one line, exit 2
        from roadheader_twin.commands.dashboard import check_port

        check_port("127.0.0.1", args.dashboard_port, "ws")
        check_port("127.0.0.1", args.http_port, "http")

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
        monitor_params=list(args.monitor_params),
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
    up.add_argument("--seed", type=int, default=1, help="random seed (A-N5, default 1)")
    up.add_argument(
        "--mode",
        choices=("paced", "fast"),
        default="paced",
        help="paced: sim time at 1.0x wall clock; fast: lock-step, as fast as possible (default paced)",
    )
    up.add_argument("--record", metavar="DIR", help="also record every twin topic into DIR/bag (logs in DIR/logs)")
    up.add_argument("--log-dir", metavar="DIR", help="node logs and summaries (default DIR/logs or a temp dir)")
    up.add_argument(
        "--domain-id", type=int, help="ROS_DOMAIN_ID of the nodes (default: inherited, else 1 + pid %% 101)"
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
    up.set_defaults(handler=cmd_up)
