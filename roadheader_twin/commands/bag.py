"""`roadheader-twin record`, `play`, `bag info` and `bag repair`: the twin's rosbag2 MCAP bags.

record and play run the recorder / player node in this process (rclpy, the domain of the environment or
--domain-id); info and repair are pure Python (io.bag.reader, io.bag.repair). Every bad input - a missing,
truncated or corrupt bag, an existing output directory, a file that is not MCAP - is a BagError: one line,
exit 2. A repair that cannot make the bag readable (nothing recovered) is one line and exit 4; nothing of
the bag is replaced then.
"""

from __future__ import annotations

import argparse
import os
from typing import TYPE_CHECKING

from roadheader_twin.commands.common import (
    check_out_dir,
    domain_id,
    in_path,
    out_path,
    positive_float,
    probe,
    regex,
)

if TYPE_CHECKING:  # the bag modules load rosbags: imported by the handlers, not for the parser (`up`, --help)
    from roadheader_twin.io.bag.reader import BagInfo, TopicInfo
    from roadheader_twin.io.bag.repair import RepairReport


def non_negative_float(text: str) -> float:
    """argparse type: a number >= 0."""
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def _set_domain(domain_id: int | None) -> None:
    if domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(domain_id)


def cmd_record(args: argparse.Namespace) -> int:
    """Record twin topics from the graph into the new bag directory --out until Ctrl-C or --duration."""
    from roadheader_twin.ros.recorder import RecorderOptions, spin_recorder

    check_out_dir(args.out)  # below a file, a loop, a name too long: before the node starts
    _set_domain(args.domain_id)
    options = RecorderOptions(
        out_dir=str(args.out),
        topics=tuple(args.topics or ()),
        regex=args.regex or "",
        split_size_mb=args.split_size,
        split_duration_s=args.split_duration,
        config_file=args.config or "",
        log_time=args.log_time,
    )
    count = spin_recorder(options.parameters(), duration_s=args.duration, args=[])
    print(f"recorded {count} messages -> {args.out}")
    return 0


def cmd_play(args: argparse.Namespace) -> int:
    """Publish a bag's messages with their recorded timing (scaled by --rate) and QoS, and /clock."""
    from roadheader_twin.io.bag.reader import bag_info
    from roadheader_twin.ros.player import PlayOptions, run_player

    if args.play_as == "machine" or args.map or args.remap:  # the machine's data (docs/sync.md)
        from roadheader_twin.commands.telemetry import play_as_machine

        return play_as_machine(args)
    probe(args.bag, "BAG")
    bag_info(args.bag)  # a bad bag fails here, before any DDS traffic
    _set_domain(args.domain_id)
    options = PlayOptions(
        bag=str(args.bag),
        rate=args.rate,
        loop=args.loop,
        start_offset=args.start_offset,
        topics=tuple(args.topics or ()),
        publish_clock=not args.no_clock,
        wait_for_subscribers_s=args.wait_for_subscribers,
    )
    result = run_player(options.parameters(), args=[])
    print(
        f"played {result.messages} messages ({result.passes} pass(es), {result.bag_s:.3f} s of bag time) "
        f"in {result.wall_s:.3f} s: {result.speed:.1f}x real time"
    )
    return 0


def _qos_text(topic: TopicInfo) -> str:
    if not topic.qos:
        return "-"
    q = topic.qos[0]
    reliability = q.reliability.name.lower().replace("_", " ")
    history = {"KEEP_ALL": "keep all", "KEEP_LAST": f"keep last {q.depth}"}.get(q.history.name, "history unknown")
    more = f" (+{len(topic.qos) - 1} more)" if len(topic.qos) > 1 else ""
    return f"{reliability}, {history}, {q.durability.name.lower().replace('_', ' ')}{more}"


def format_info(info: BagInfo) -> str:
    """`bag info` as a readable table: topics, types, counts, QoS; duration, size, files."""
    lines = [
        f"bag:       {info.path}",
        f"files:     {', '.join(info.files)}",
        f"size:      {info.size_bytes / 1e6:.3f} MB ({info.size_bytes} bytes)",
        f"duration:  {info.duration_s:.3f} s (log time {info.start_ns * 1e-9:.6f} .. {info.end_ns * 1e-9:.6f} s)",
        f"messages:  {info.message_count}",
        "",
    ]
    rows = [("topic", "type", "count", "offered QoS")]
    rows += [(t.name, t.msgtype, str(t.count), _qos_text(t)) for t in sorted(info.topics, key=lambda t: t.name)]
    widths = [max(len(r[i]) for r in rows) for i in range(3)]
    for name, msgtype, count, qos in rows:
        lines.append(f"{name:<{widths[0]}}  {msgtype:<{widths[1]}}  {count:>{widths[2]}}  {qos}")
    return "\n".join(lines)


def cmd_info(args: argparse.Namespace) -> int:
    """Print a bag's topics, types, counts, duration and size."""
    from roadheader_twin.io.bag.metadata import find_bag_dir
    from roadheader_twin.io.bag.reader import bag_info

    probe(args.bag, "BAG")
    print(format_info(bag_info(find_bag_dir(args.bag))))
    return 0


def format_repair(report: RepairReport) -> str:
    """`bag repair` output: one line per file (messages readable before -> in the result, what was skipped)."""
    lines = []
    for f in report.files:
        if not f.rewritten:
            lines.append(f"  {f.file}: intact, {f.after} messages (left as it was)")
            continue
        kept = f"original kept as {f.backup}" if f.backup else "original not kept (--no-backup)"
        if report.out_dir != report.path:
            kept = "original untouched"
        lines.append(f"  {f.file}: rewritten, {f.after} messages ({f.before} were readable before); {kept}")
        lines += [f"    {what}" for what in (*f.damages, *f.notes)]
    where = str(report.out_dir) if report.out_dir == report.path else f"{report.out_dir} (from {report.path})"
    if report.metadata_backup:
        meta = f"metadata.yaml rewritten (old one kept as {report.metadata_backup})"
    else:
        meta = "metadata.yaml rewritten" if report.metadata_rewritten else "metadata.yaml unchanged"
    if not report.metadata_rewritten and not any(f.rewritten for f in report.files):
        lines.append(f"nothing to repair: {report.messages} messages in {where}, every file intact")
    else:
        lines.append(f"repaired {where}: {report.messages} messages ({report.messages_before} were readable "
                     f"before); {meta}")
    return "\n".join(lines)


def cmd_repair(args: argparse.Namespace) -> int:
    """Recover a bag whose recorder was killed or whose files were damaged, never losing a readable message."""
    from roadheader_twin.io.bag.repair import repair_bag

    probe(args.dir, "DIR")
    if args.out is not None:
        check_out_dir(args.out)
    report = repair_bag(args.dir, out_dir=args.out, backup=not args.no_backup)
    print(format_repair(report))
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the subcommands of this module."""
    record = sub.add_parser("record", help="record twin topics into a rosbag2 MCAP bag (runs the recorder node)")
    which = record.add_mutually_exclusive_group()
    which.add_argument("--topics", nargs="+", metavar="TOPIC", help="topics to record (default: every twin topic)")
    which.add_argument("--regex", type=regex, help="record every topic whose name matches this regular expression")
    record.add_argument("--out", type=out_path, required=True, help="bag directory to create (must not exist)")
    record.add_argument("--split-size", type=int, default=0, metavar="MB", help="new file every MB (10^6 bytes)")
    record.add_argument("--split-duration", type=non_negative_float, default=0.0, metavar="S",
                        help="new file every S seconds of log time")
    record.add_argument("--duration", type=positive_float, metavar="S", help="stop after S s (wall clock)")
    record.add_argument("--config", metavar="YAML", help="resolved twin config to store in the bag's custom_data")
    record.add_argument("--log-time", choices=("stamp", "receive"), default="stamp",
                        help="log time: message sim-time stamp (default) or wall-clock receive time")
    record.add_argument("--domain-id", type=domain_id, help="ROS domain (default: $ROS_DOMAIN_ID)")
    record.set_defaults(handler=cmd_record)

    play = sub.add_parser("play", help="replay a bag onto its topics with the recorded timing and QoS")
    play.add_argument("bag", type=in_path, help="bag directory")
    play.add_argument("--rate", type=non_negative_float, default=1.0, help="speed factor (0 = unpaced; default 1)")
    play.add_argument("--loop", action="store_true", help="play again and again until Ctrl-C")
    play.add_argument("--start-offset", type=non_negative_float, default=0.0, metavar="S",
                      help="skip the first S s of the bag")
    play.add_argument("--topics", nargs="+", metavar="TOPIC", help="play only these topics")
    play.add_argument("--no-clock", action="store_true", help="do not publish /clock (replay a recorded one)")
    play.add_argument("--wait-for-subscribers", type=non_negative_float, default=0.0, metavar="S",
                      help="wait up to S s for a subscriber on every topic before playing")
    play.add_argument("--domain-id", type=domain_id, help="ROS domain (default: $ROS_DOMAIN_ID)")
    play.add_argument("--as", dest="play_as", choices=("twin", "machine"), default="twin",
                      help="machine: onto the machine namespace (/machine/...), no /clock; FILE may then also be "
                      "an LMS recording (.uff .unv .58 .mat .csv) played as /machine/acceleration (docs/sync.md)")
    play.add_argument("--map", action="append", default=[], metavar="TWIN=MEASURED",
                      help="with --as machine and a recording: play channel MEASURED as twin channel TWIN")
    play.add_argument("--remap", action="append", default=[], metavar="FROM:=TO",
                      help="with --as machine and a bag: a topic remap, e.g. /daq/accel:=/machine/acceleration")
    play.set_defaults(handler=cmd_play)

    bag = sub.add_parser("bag", help="inspect or repair a bag")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True)
    info = bag_sub.add_parser("info", help="topics, types, counts, duration, size")
    info.add_argument("bag", type=in_path, help="bag directory, or a run folder holding bag/")
    info.set_defaults(handler=cmd_info)
    repair = bag_sub.add_parser(
        "repair",
        help="recover a bag whose recorder was killed or whose files are damaged (exit 4: could not)",
    )
    repair.add_argument("dir", type=in_path, help="bag directory, or a run folder holding bag/ (up --record DIR)")
    where = repair.add_mutually_exclusive_group()
    where.add_argument("--out", type=out_path, metavar="DIR",
                       help="write the repaired bag to this new directory instead")
    where.add_argument("--no-backup", action="store_true",
                       help="do not keep replaced files as <name>.orig (default: keep them)")
    repair.set_defaults(handler=cmd_repair)
    from roadheader_twin.commands.bag_scenario import register as register_scenario

    register_scenario(bag_sub)
