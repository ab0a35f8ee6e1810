"""`up --machine-emulator CONDITION`: a second twin as the machine, and the follower (docs/sync.md, S-T7).

The machine is the twin's three stages again, with their own parameters (CONDITION, `--machine-seed`, default
the twin's seed + 1, `--machine-set`) in the `machine` namespace (-r __ns:=/machine), plus the
machine_emulator node, its controller: /machine/acceleration (its accelerometers), /machine/rotor_state and
/machine/state (its telemetry). Its /clock is remapped to /machine/clock (one clock per graph: the twin's).
The twin gets a machine_follower, which turns /machine/state into requests on /roadheader/operating_point.
Paced mode only (two twins in lock-step would not be a machine and its twin): fast is refused before anything
starts. The follower and then the machine's nodes are started before the twin's and stopped after them (the
machine streams from its own start, not waiting for the follower: a follower that is slower to start misses
the machine's first blocks, as it would a real machine's); their logs and summaries
are <log_dir>/machine.<node>.log / .json, the follower's machine_follower.log / .json. `up --follow` starts
the follower alone, for a real machine whose telemetry comes from a bag, a PLC log or the OPC UA bridge.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from roadheader_twin import topics
from roadheader_twin.core.config import load_config
from roadheader_twin.errors import ArgumentError, ConfigError
from roadheader_twin.ros.bringup_options import BringupOptions, NodeStarter
from roadheader_twin.ros.registry import STAGES

RUN_MODULE = "roadheader_twin.ros.run"
EMULATOR = "machine_emulator"
FOLLOWER = "machine_follower"
MACHINE_PARAMS = "machine_params.yaml"
MACHINE_NODES: tuple[str, ...] = (*(f"machine.{n}" for n in (EMULATOR, *STAGES)), FOLLOWER)  # stop order


def check_machine_options(options: BringupOptions) -> None:
    """Before anything starts: paced mode, and a machine configuration that loads (ConfigError: exit 2)."""
    if options.machine_emulator is None:
        return
    if options.mode != "paced":
        raise ArgumentError("--machine-emulator: paced mode only (the machine and its twin run on the wall clock)")
    try:
        load_config(options.machine_emulator, options.machine_overrides)
    except ConfigError as error:  # named as the user gave it: the machine's options, not the twin's
        text = str(error).replace("--condition", "--machine-emulator").replace("--set", "--machine-set")
        raise ConfigError(text) from None


def machine_seed(options: BringupOptions) -> int:
    """The machine twin's seed: --machine-seed, else the twin's + 1 (its own random loads)."""
    return options.machine_seed if options.machine_seed is not None else options.seed + 1


def machine_params_document(options: BringupOptions) -> dict[str, Any]:
    """The machine twin's run parameters (as the twin's, with its own condition, seed and overrides)."""
    shared = {
        "condition": options.machine_emulator,
        "seed": machine_seed(options),
        "duration": float(options.duration),
        "random": options.random,
        "mode": options.mode,
        "overrides": list(options.machine_overrides),
        "extra_subscribers": 0,
        "wait_timeout": float(options.ready_timeout),
    }
    return {"/**": {"ros__parameters": shared}}


def start_follower(sup: NodeStarter) -> None:
    """The twin's machine_follower (`up --follow`, and first of `--machine-emulator`)."""
    sup.start(FOLLOWER, [], command=["-m", RUN_MODULE, FOLLOWER, "--ros-args",
                                     "-p", f"summary_file:={sup.log_dir / f'{FOLLOWER}.json'}"])
    sup.echo(f"roadheader-twin up: {FOLLOWER} {topics.MACHINE_STATE} -> {topics.OPERATING_POINT}")


def start_machine(sup: NodeStarter, options: BringupOptions, shipped_params: Path | None) -> None:
    """Start the twin's follower (first: it hears the machine's start), the machine twin and its emulator."""
    start_follower(sup)
    params = sup.log_dir / MACHINE_PARAMS
    params.write_text(yaml.safe_dump(machine_params_document(options), sort_keys=False))
    remaps = ["-r", f"__ns:={topics.MACHINE_NAMESPACE}", "-r", f"{topics.CLOCK}:={topics.MACHINE_NAMESPACE}/clock"]
    for node in (EMULATOR, *STAGES):
        name = f"machine.{node}"
        files = ["--params-file", str(shipped_params)] if shipped_params is not None and node != EMULATOR else []
        args = ["-m", RUN_MODULE, node, "--ros-args", *files, "--params-file", str(params),
                "-p", f"summary_file:={sup.log_dir / f'{name}.json'}", *remaps]
        sup.start(name, [], command=args)
    seed = machine_seed(options)
    sup.echo(f"roadheader-twin up: machine emulator {options.machine_emulator} (seed {seed}) in "
             f"{topics.MACHINE_NAMESPACE}")
