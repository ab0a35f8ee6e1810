"""Options shared by several subcommands: configuration, argparse types (numbers, seeds, ports, paths,
scheduler addresses), and the checks of roadheader_twin.checks (outputs, inputs, the size of a run).

Everything here runs before any work starts: an unusable argument never costs a run.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from roadheader_twin.checks import (
    MIN_ANALYSED_SAMPLES,
    check_input_file,
    check_out_dir,
    check_out_file,
    check_run_size,
    prepare_out_dir,
    probe,
    scheduler_problem,
)

__all__ = [  # the checks live in roadheader_twin.checks; the commands take them from here with the argparse types
    "DOMAIN_ID_MAX",
    "MIN_ANALYSED_SAMPLES",
    "SEED_MAX",
    "add_config_options",
    "bounded_int",
    "check_input_file",
    "check_out_dir",
    "check_out_file",
    "check_run_size",
    "condition_name",
    "domain_id",
    "in_path",
    "nonempty",
    "out_path",
    "positive_float",
    "positive_int",
    "prepare_out_dir",
    "probe",
    "regex",
    "scheduler_address",
    "seed",
    "tcp_port",
    "topic_name",
]

if TYPE_CHECKING:
    from roadheader_twin.core.config import TwinConfig
    from roadheader_twin.core.model.scenario import Scenario

SEED_MAX = 2**63 - 1  # numpy takes any integer >= 0; ROS 2 parameters (the nodes' seed) are int64


def add_config_options(parser: argparse.ArgumentParser) -> None:
    """--condition and --set: which configuration a command runs."""
    parser.add_argument(
        "--condition", type=condition_name, default="fp6",
        help="fp6, fp10, fp6_paper (fp6 calibrated to the paper), fp6_hf (fp6 with the high-frequency path), "
        "fp6_paper_boom (fp6_paper with the boom's modes), base or an overlay YAML file on config/xtr260.yaml "
        "(default fp6)",
    )
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one configuration value, e.g. load.V_Z=0.4 (repeatable)",
    )


def condition_name(text: str) -> str:
    """argparse type of --condition: not empty (`base` names the base file alone)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty (fp6, fp10, base or a YAML file)")
    return text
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
    from roadheader_twin.core.config.loading import resolve_condition
    from roadheader_twin.core.model.scenario import check_scenario, condition_scenario, read_scenario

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


def ros_namespace(text: str) -> str:
    """argparse type: a ROS namespace such as /roadheader or /machine (topics.check_namespace)."""
    from roadheader_twin.topics import check_namespace

    try:
        return check_namespace(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix(f"namespace {text!r}: ")) from None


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


def nonempty(text: str) -> str:
    """argparse type: any text but an empty or blank one (an empty path would silently mean `.`)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return text


def in_path(text: str) -> Path:
    """argparse type of an input path (SRC): non-empty."""
    return Path(nonempty(text))


def bounded_int(low: int, high: int, what: str = "") -> Callable[[str], int]:
    """argparse type: a whole number in [low, high] (`what` says why the bound)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not low <= value <= high:
            why = f" ({what})" if what else ""
            raise argparse.ArgumentTypeError(f"must lie in [{low}, {high}]{why}, got {text}")
        return value

    return parse


def scheduler_address(text: str) -> str:
    """argparse type of --scheduler: SCHEME://HOST:PORT of a running Dask scheduler (checks.scheduler_problem)."""
    problem = scheduler_problem(text)
    if problem is not None:
        raise argparse.ArgumentTypeError(problem)
    return text.strip()


ROS_TOKEN = r"[A-Za-z_][A-Za-z0-9_]*"


ROS_TOPIC = re.compile(rf"/?{ROS_TOKEN}(/{ROS_TOKEN})*")


def topic_name(text: str) -> str:
    """argparse type of a ROS 2 topic name (a/b or /a/b): tokens of letters, digits and _, not starting with a
    digit, joined by single slashes (a namespace is checked by topics.check_namespace: ros_namespace)."""
    if not ROS_TOPIC.fullmatch(text):
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a ROS 2 topic name (e.g. acceleration or /diagnostics: letters, digits, _ and /)"
        )
    return text


DOMAIN_ID_MAX = 232  # the largest ROS_DOMAIN_ID the DDS port mapping allows


def domain_id(text: str) -> int:
    """argparse type of --domain-id: a ROS_DOMAIN_ID, 0 to DOMAIN_ID_MAX."""
    return bounded_int(0, DOMAIN_ID_MAX, "the DDS port mapping")(text)


def regex(text: str) -> str:
    """argparse type: a Python regular expression that compiles."""
    try:
        re.compile(text)
    except re.error as error:
        raise argparse.ArgumentTypeError(f"{text!r} is not a regular expression ({error})") from None
    return text
