"""The subcommands of `roadheader-twin`, one module per concern; each has register(subparsers)."""

from __future__ import annotations

COMMAND_MODULES = (
    "roadheader_twin.commands.simulate",
    "roadheader_twin.commands.up",
    "roadheader_twin.commands.bag",
    "roadheader_twin.commands.compare",
    "roadheader_twin.commands.dashboard",
    "roadheader_twin.commands.sweep",
    "roadheader_twin.commands.calibrate",
    "roadheader_twin.commands.telemetry",
    "roadheader_twin.commands.baseline",
    "roadheader_twin.commands.estimate",
)
