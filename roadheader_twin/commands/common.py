"""Options and checks shared by several subcommands: configuration, numbers, output paths.

Outputs are checked before any work starts (`prepare_out_dir`, `check_out_file`), so an unusable --out never
costs a run.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from roadheader_twin.errors import PathError

if TYPE_CHECKING:
    from roadheader_twin.config import TwinConfig
    from roadheader_twin.model.scenario import Scenario

SEED_MAX = 2**63 - 1  # numpy takes any integer >= 0; ROS 2 parameters (the nodes' seed) are int64


def add_config_options(parser: argparse.ArgumentParser) -> None:
    """--condition and --set: which configuration a command runs."""
    parser.add_argument(
        "--condition", default="fp6", help="fp6, fp10 or an overlay YAML file on config/xtr260.yaml (default fp6)"
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one configuration value, e.g. load.V_Z=0.4 (repeatable)",
    )


def add_scenario_option(parser: argparse.ArgumentParser) -> None:
    """--scenario: operating-point changes during the run (docs/sync.md)."""
    parser.add_argument(
        "--scenario",
        type=Path,
        default=None,
        metavar="FILE",
        help="YAML list of timed operating points, e.g. [{t: 10, ramp_s: 1, speed_rpm: 27, rock_f: 10}] "
        "(t: analysed s; default: the condition's scenario: section, if any)",
    )


def run_scenario(args: argparse.Namespace, config: TwinConfig) -> Scenario:
    """The run's scenario: --scenario FILE, else the condition's `scenario:` section; checked against the
    configuration before any work (ConfigError, one line)."""
    from roadheader_twin.config.loading import resolve_condition
    from roadheader_twin.model.scenario import check_scenario, condition_scenario, read_scenario

    path = getattr(args, "scenario", None)
    if path is not None:
        scenario = read_scenario(path)
        source = f"--scenario {path}"
    else:
        scenario = condition_scenario(resolve_condition(args.condition)[1:])
        source = f"--condition {args.condition}"
    check_scenario(config, scenario, source)
    return scenario


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def positive_int(text: str) -> int:
    """argparse type: a whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text}")
    return value


def tcp_port(text: str) -> int:
    """argparse type: a TCP port, 0 (any free port) to 65535."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port lies in [0, 65535], got {text}")
    return value


def seed(text: str) -> int:
    """argparse type: a random seed, a whole number in [0, 2^63 - 1]."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value <= SEED_MAX:
        raise argparse.ArgumentTypeError(f"must lie in [0, {SEED_MAX}], got {text}")
    return value


def out_path(text: str) -> Path:
    """argparse type of --out: a non-empty path."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return Path(text)


def _first_existing(path: Path) -> Path:
    """`path` or its nearest existing ancestor."""
    probe = path.absolute()
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return probe


def _check_parent(path: Path, option: str) -> None:
    """The folder that will hold `path` exists as a folder (or can be made) and is writable."""
    ancestor = _first_existing(path.parent)
    if not ancestor.is_dir():
        raise PathError(path, f"{option}: {ancestor} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise PathError(path, f"{option}: {ancestor} is not writable")


def prepare_out_dir(path: Path, option: str = "--out") -> Path:
    """Check an output folder before the work and create it: refuse a file, a path below a file, an
    unwritable place."""
    if path.exists() and not path.is_dir():
        raise PathError(path, f"{option}: exists and is not a folder")
    _check_parent(path, option)
    if path.is_dir() and not os.access(path, os.W_OK | os.X_OK):
        raise PathError(path, f"{option}: folder is not writable")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PathError(path, f"{option}: cannot create the folder ({exc.strerror})") from None
    return path


def check_out_file(path: Path, option: str = "--out") -> Path:
    """Check an output file before the work (overwritten if it exists): refuse a folder, a path below a
    file, an unwritable place. Creates the missing parent folders."""
    if path.is_dir():
        raise PathError(path, f"{option}: is a folder, expected a file name")
    if path.exists() and not path.is_file():
        raise PathError(path, f"{option}: exists and is not a regular file")
    if path.exists() and not os.access(path, os.W_OK):
        raise PathError(path, f"{option}: file is not writable")
    _check_parent(path, option)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PathError(path, f"{option}: cannot create {path.parent} ({exc.strerror})") from None
    return path


def check_input_file(path: Path, option: str) -> Path:
    """An input file that must be a readable regular file (a FIFO or a device would block the run)."""
    if not path.exists():
        raise PathError(path, f"{option}: not found")
    if not path.is_file():
        raise PathError(path, f"{option}: not a regular file")
    if not os.access(path, os.R_OK):
        raise PathError(path, f"{option}: not readable")
    return path
