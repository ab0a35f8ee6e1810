"""`roadheader-twin`: the twin's one command. Subcommands are thin; the work lives in the core modules.

Errors the user can fix (bad configuration, bad file, diverged run) print one line and exit non-zero:
2 for bad input, 3 for a diverged simulation, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence

from roadheader_twin.commands import COMMAND_MODULES
from roadheader_twin.errors import TwinError

Handler = Callable[[argparse.Namespace], int]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = argparse.ArgumentParser(prog="roadheader-twin", description=(__doc__ or "").splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    args = build_parser().parse_args(argv)
    handler: Handler = args.handler
    try:
        return handler(args)
    except TwinError as error:
        print(f"roadheader-twin: error: {error}", file=sys.stderr)
        return error.exit_code
    except KeyboardInterrupt:
        print("roadheader-twin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
