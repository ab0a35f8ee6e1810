"""Options shared by several subcommands."""

from __future__ import annotations

import argparse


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


def positive_float(text: str) -> float:
    """argparse type: a number > 0."""
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value
