"""`roadheader-twin compare` (twin vs the paper or a measurement: report.html + stats.json) and `export-uff`.

SRC is a simulate output folder, a bag directory or a folder with bag/ (commands.sources.load_twin_channels);
the condition (speed, mesh, bearings, modes for the peak labels) comes from the run's own configuration.
Every argument and the output place are checked before the analysis starts.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from roadheader_twin.commands.common import (
    check_input_file,
    check_out_dir,
    check_out_file,
    in_path,
    nonempty,
    out_path,
    prepare_out_dir,
)
from roadheader_twin.core.channels import Channel
from roadheader_twin.errors import ArgumentError


def _is_paper(spec: str) -> bool:
    return spec == "paper" or spec.startswith("paper:")


def check_reference(spec: str, pairs: Sequence[tuple[str, str]] = ()) -> None:
    """--reference: paper, paper:<case> or a readable regular file (a FIFO would block the read); --map only
    with a file."""
    from roadheader_twin.analysis.reference import PAPER_CASES

    if pairs and _is_paper(spec):
        raise ArgumentError(f"--map {pairs[0][0]}={pairs[0][1]}: only with a measurement file as --reference")
    if _is_paper(spec):
        case = spec.partition(":")[2] or PAPER_CASES[0]
        if case not in PAPER_CASES:
            raise ArgumentError(f"--reference {spec}: unknown paper case (one of {', '.join(PAPER_CASES)})")
        return
    check_input_file(Path(spec), "--reference")


def check_map(pairs: Sequence[tuple[str, str]], channels: Sequence[Channel]) -> dict[str, str]:
    """--map TWIN=MEASURED: each TWIN is a channel of the run, mapped once (check_reference refuses --map with
    the paper; the measured side is checked against the file when it is read)."""
    names = [c.name for c in channels]
    mapping: dict[str, str] = {}
    for twin, measured in pairs:
        if twin not in names:
            raise ArgumentError(f"--map {twin}={measured}: the run has no channel {twin!r} ({', '.join(names)})")
        if twin in mapping:
            raise ArgumentError(f"--map {twin}={measured}: {twin} is already mapped to {mapping[twin]}")
        mapping[twin] = measured
    return mapping


def cmd_compare(args: argparse.Namespace) -> int:
    """Compare a twin run with --reference; write DIR/report.html, DIR/*.png and DIR/stats.json."""
    from roadheader_twin.analysis.compare import run_compare
    from roadheader_twin.analysis.report import REPORT_HTML, STATS_JSON, write_report
    from roadheader_twin.commands.sources import load_twin_channels

    check_reference(args.reference, args.map)
    check_out_dir(args.out, outputs=(REPORT_HTML, STATS_JSON))  # before reading; created once the data holds
    run = load_twin_channels(args.src)
    mapping = check_map(args.map, run.channels)
    result = run_compare(run.channels, run.states or None, args.reference, run.condition, mapping=mapping or None,
                         envelope=not args.no_envelope)
    out = prepare_out_dir(args.out, outputs=(REPORT_HTML, STATS_JSON))
    write_report(result, out)
    first, condition = run.channels[0], run.condition
    print(
        f"compared {len(run.channels)} channels of {args.src} ({condition.name}, {condition.speed_rpm:g} r/min, "
        f"{first.duration:.2f} s at {first.sample_rate:g} Hz) with {result.summary['reference']['name']}"
    )
    print(f"report: {(out / REPORT_HTML).resolve()}")
    print(f"stats:  {(out / STATS_JSON).resolve()}")
    return 0


def cmd_export_uff(args: argparse.Namespace) -> int:
    """Write a twin run's acceleration channels as UFF 58 time records (and Welch PSDs)."""
    from roadheader_twin.analysis.spectra import welch_psd
    from roadheader_twin.commands.sources import load_twin_channels
    from roadheader_twin.io.lms.uff import write_uff

    out = check_out_file(args.out)
    channels = load_twin_channels(args.src).channels
    spectra = [] if args.no_psd else [welch_psd(channel) for channel in channels]  # A-N8 options
    path = write_uff(out, channels, spectra, binary=args.binary)
    kind = "58b (binary)" if args.binary else "58 (ASCII)"
    psd = "" if args.no_psd else " + PSD"
    print(f"wrote {len(channels)} channels (time{psd}) as UFF {kind} -> {path}")
    return 0


def channel_map(text: str) -> tuple[str, str]:
    """argparse type of --map: TWIN=MEASURED, e.g. head.ax=CH03_shell_x."""
    twin, sep, measured = text.partition("=")
    if not sep or not twin.strip() or not measured.strip():
        raise argparse.ArgumentTypeError(f"expected TWIN=MEASURED (e.g. head.ax=CH03), got {text!r}")
    return twin.strip(), measured.strip()


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the subcommands of this module."""
    compare = sub.add_parser("compare", help="twin vs paper / measurement: report.html, PNGs, stats.json")
    compare.add_argument("src", type=in_path, help="simulate output folder, bag directory, or a folder with bag/")
    compare.add_argument(
        "--reference",
        type=nonempty,
        default="paper",
        help="paper (Tables 2-3), paper:<case>, or a measurement file (.uff .unv .58 .mat .csv); default paper",
    )
    compare.add_argument(
        "--out", type=out_path, required=True, help="output folder for report.html, the plots and stats.json"
    )
    compare.add_argument(
        "--map",
        type=channel_map,
        action="append",
        default=[],
        metavar="TWIN=MEASURED",
        help="pair a twin channel with a measured channel or spectrum by name (repeatable); default: by point "
        "and direction",
    )
    compare.add_argument(
        "--no-envelope",
        action="store_true",
        help="skip the envelope analysis (kurtogram, envelope spectra, bearing defect-line levels)",
    )
    compare.set_defaults(handler=cmd_compare)

    export = sub.add_parser("export-uff", help="twin accelerations as UFF 58 time series (+ PSDs)")
    export.add_argument("src", type=in_path, help="simulate output folder, bag directory, or a folder with bag/")
    export.add_argument(
        "--out", type=out_path, required=True, metavar="FILE.uff", help="UFF file to write (overwritten)"
    )
    export.add_argument("--no-psd", action="store_true", help="time records only, no type-9 PSD records")
    export.add_argument("--binary", action="store_true", help="UFF 58b (binary doubles) instead of ASCII")
    export.set_defaults(handler=cmd_export_uff)
