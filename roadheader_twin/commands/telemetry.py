"""`roadheader-twin telemetry csv|parquet|opcua`: the machine's state onto /machine/state (docs/sync.md).

csv / parquet FILE: a PLC log export, its columns mapped by `--map FIELD=COLUMN[:UNIT][*FACTOR]`, replayed at
its timestamps (`--time-column`, `--time-unit`; `--rate`). opcua: the bridge to the controller
(`--endpoint opc.tcp://HOST:PORT --node FIELD=NODEID ...`), until Ctrl-C. The file, the map, the endpoint and
the node ids are checked before anything is published: one line, exit 2. Ctrl-C: exit 130.
The work is done by the machine_telemetry node (ros/machine_telemetry.py), run in this process.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from roadheader_twin.commands.common import check_input_file, positive_float

SOURCES = ("csv", "parquet")


def non_negative(text: str) -> float:
    """argparse type: a finite number >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return value


def _domain(domain_id: int | None) -> None:
    if domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(domain_id)


def cmd_log(args: argparse.Namespace) -> int:
    """Replay a CSV / Parquet PLC log onto /machine/state."""
    from rclpy.parameter import Parameter

    from roadheader_twin.ros.machine_telemetry import log_samples, run_telemetry
    from roadheader_twin.telemetry.column_map import parse_map
    from roadheader_twin.telemetry.plc_log import LogFormat, read_plc_log

    path = check_input_file(Path(args.file), "FILE")
    specs = parse_map(args.map)
    fmt = LogFormat(args.time_column, args.time_unit, args.delimiter, args.decimal)
    samples = read_plc_log(path, args.source, specs, fmt)  # every defect before any DDS traffic
    print(f"{path}: {log_samples(samples)}; replaying at {args.rate:g}x onto /machine/state")
    _domain(args.domain_id)
    parameters = [
        Parameter("source", value=args.source),
        Parameter("rate", value=float(args.rate)),
        Parameter("wait_for_subscribers_s", value=float(args.wait_for_subscribers)),
    ]
    counts = run_telemetry(parameters, args=[], samples=samples)
    print(f"published {counts.samples} MachineState, {counts.joint_states} JointState")
    return 0


def cmd_opcua(args: argparse.Namespace) -> int:
    """Bridge the controller's OPC UA variables onto /machine/state until Ctrl-C (or --duration)."""
    from rclpy.parameter import Parameter

    from roadheader_twin.ros.machine_telemetry import bridge_settings, run_telemetry

    values = {"endpoint": args.endpoint, "nodes": args.node, "publishing_interval_ms": args.publishing_interval_ms,
              "republish_s": args.republish}
    bridge_settings(values)  # the syntax of endpoint and node ids, before DDS
    _domain(args.domain_id)
    parameters = [
        Parameter("source", value="opcua"),
        Parameter("endpoint", value=args.endpoint),
        Parameter("nodes", value=list(args.node)),
        Parameter("publishing_interval_ms", value=float(args.publishing_interval_ms)),
        Parameter("republish_s", value=float(args.republish)),
    ]
    counts = run_telemetry(parameters, args=[], log=lambda text: print(f"roadheader-twin telemetry: {text}",
                                                                       flush=True))
    print(f"published {counts.samples} MachineState, {counts.joint_states} JointState")
    return 0


def play_as_machine(args: argparse.Namespace) -> int:
    """`play FILE --as machine`: a recording as /machine/acceleration, or a bag into the machine namespace."""
    from roadheader_twin.errors import ArgumentError

    path = Path(args.bag)
    if args.play_as != "machine":
        raise ArgumentError("--map and --remap: only with --as machine")
    if path.is_dir():
        return _play_bag_as_machine(args, path)
    if args.remap:
        raise ArgumentError(f"--remap {args.remap[0]}: only for a bag; {path} is a recording")
    from rclpy.parameter import Parameter

    from roadheader_twin.ros.machine_player import parse_pairs, run_machine_player
    from roadheader_twin.telemetry.recording import recording_blocks

    recording = recording_blocks(check_input_file(path, "FILE"), parse_pairs(args.map))  # before any DDS
    print(f"{path}: {len(recording.names)} channels ({', '.join(recording.names)}) at {recording.sample_rate:g} Hz, "
          f"{recording.duration:.3f} s from {recording.start_time:g} s -> /machine/acceleration at {args.rate:g}x")
    _domain(args.domain_id)
    parameters = [Parameter("rate", value=float(args.rate)),
                  Parameter("wait_for_subscribers_s", value=float(args.wait_for_subscribers))]
    result = run_machine_player(parameters, args=[], recording=recording)
    print(f"played {result.blocks} blocks ({result.samples} samples per channel) in {result.wall_s:.3f} s; "
          f"{result.lateness}")
    return 0


def _play_bag_as_machine(args: argparse.Namespace, path: Path) -> int:
    """A bag of the machine's (or a DAQ driver's) topics into /machine: the player with __ns and remaps."""
    from roadheader_twin import topics
    from roadheader_twin.errors import ArgumentError
    from roadheader_twin.io.bag.reader import bag_info
    from roadheader_twin.ros.player import PlayOptions, run_player

    if args.map:
        raise ArgumentError(f"--map {args.map[0]}: only for a recording; {path} is a bag (use --remap)")
    for item in args.remap:
        source, sep, target = item.partition(":=")
        if not sep or not source.startswith("/") or not target.startswith("/"):
            raise ArgumentError(f"--remap {item!r}: expected /FROM:=/TO, e.g. /daq/accel:=/machine/acceleration")
    info = bag_info(path)
    wanted = [t.name for t in info.topics if t.name != topics.CLOCK and (not args.topics or t.name in args.topics)]
    _domain(args.domain_id)
    options = PlayOptions(bag=str(path), rate=args.rate, loop=args.loop, start_offset=args.start_offset,
                          topics=tuple(wanted), publish_clock=False,
                          wait_for_subscribers_s=args.wait_for_subscribers)
    ros_args = ["--ros-args", "-r", f"__ns:={topics.MACHINE_NAMESPACE}"]
    for item in args.remap:
        ros_args += ["-r", item]
    result = run_player(options.parameters(), args=ros_args)
    print(f"played {result.messages} messages into {topics.MACHINE_NAMESPACE} ({result.passes} pass(es)) in "
          f"{result.wall_s:.3f} s")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add `telemetry` and its sources."""
    telemetry = sub.add_parser("telemetry", help="the machine's state onto /machine/state: PLC log or OPC UA")
    sources = telemetry.add_subparsers(dest="source", required=True)
    for kind in SOURCES:
        log = sources.add_parser(kind, help=f"replay a {kind.upper()} PLC log export at its timestamps")
        log.add_argument("file", help=f"the {kind.upper()} file")
        log.add_argument("--map", action="append", default=[], metavar="FIELD=COLUMN[:UNIT][*FACTOR]",
                         help="which column gives which quantity, e.g. head_speed_rpm=Drehzahl "
                         "motor_power_kw=Leistung:W (repeatable; docs/sync.md)")
        log.add_argument("--time-column", default="time", help="column of the timestamps (default time)")
        log.add_argument("--time-unit", default="s", choices=("s", "ms", "us", "ns", "min"),
                         help="unit of a numeric time column (default s; date-times are read as such)")
        if kind == "csv":
            log.add_argument("--delimiter", default=None, help="field delimiter (default: sniffed , ; tab)")
            log.add_argument("--decimal", default=".", help="decimal mark (default .)")
        else:
            log.set_defaults(delimiter=None, decimal=".")
        log.add_argument("--rate", type=non_negative, default=1.0, help="replay speed (0 = unpaced; default 1)")
        log.add_argument("--wait-for-subscribers", type=non_negative, default=0.0, metavar="S",
                         help="wait up to S s for a subscriber on /machine/state before the replay")
        log.add_argument("--domain-id", type=int, help="ROS domain (default: $ROS_DOMAIN_ID)")
        log.set_defaults(handler=cmd_log, source=kind)
    opcua = sources.add_parser("opcua", help="bridge the controller's OPC UA variables (subscriptions)")
    opcua.add_argument("--endpoint", required=True, help="opc.tcp://HOST:PORT[/path] of the controller")
    opcua.add_argument("--node", action="append", default=[], metavar="FIELD=NODEID[:UNIT][*FACTOR]",
                       help="a controller variable, e.g. head_speed_rpm=ns=2;s=Machine.HeadSpeed (repeatable)")
    opcua.add_argument("--publishing-interval-ms", type=positive_float, default=20.0,
                       help="OPC UA subscription publishing interval (default 20 ms)")
    opcua.add_argument("--republish", type=non_negative, default=0.1, metavar="S",
                       help="while nothing changes, publish the last state again every S s (default 0.1; 0: "
                       "changes only), so that the follower tells a steady machine from a lost link")
    opcua.add_argument("--domain-id", type=int, help="ROS domain (default: $ROS_DOMAIN_ID)")
    opcua.set_defaults(handler=cmd_opcua)
