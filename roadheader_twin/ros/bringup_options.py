"""What `roadheader-twin up` runs (BringupOptions), and the part of the supervisor that helpers starting extra
nodes need (NodeStarter: ros/machine_bringup.py), apart from ros/bringup.py so that neither imports the other."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from roadheader_twin import topics


@dataclass
class BringupOptions:
    """What `roadheader-twin up` runs. Times in s."""

    condition: str = "fp6"
    duration: float = 20.0
    seed: int = 1
    mode: str = "paced"
    overrides: list[str] = field(default_factory=list)
    random: bool = True
    record_dir: Path | None = None
    log_dir: Path | None = None
    domain_id: int | None = None
    drain_timeout: float = 10.0  # s for the nodes to end by themselves after Ctrl-C or a failure
    stop_timeout: float = 5.0  # s per escalation step (SIGINT, SIGTERM, SIGKILL)
    ready_timeout: float = 60.0  # s for the recorder's ready file / the nodes' readers / a first heartbeat
    silence_timeout: float = 10.0  # s without a heartbeat (summary file rewrite) before a node counts as stopped
    run_timeout: float | None = None  # s of wall time for a fast run (None: max(600, 10 x sim time))
    dashboard: bool = False  # also run the monitor node and `roadheader-twin dashboard` (docs/monitoring.md)
    dashboard_ports: tuple[int, int] = (8765, 8080)  # WebSocket, page
    monitor_params: list[str] = field(default_factory=list)  # NAME=VALUE of the monitor node (up --monitor-param)
    namespace: str = topics.NAMESPACE  # of every node and topic (/clock, /diagnostics stay global); a bag keeps
    # the canonical names, so a twin run in /machine (the machine emulator) records like the twin
    follow: bool = False  # also run the machine_follower (/machine/state -> operating_point)
    machine_emulator: str | None = None  # CONDITION of a second twin as the machine (ros/machine_bringup.py)
    machine_seed: int | None = None  # its seed (None: seed + 1)
    machine_overrides: list[str] = field(default_factory=list)  # its --set items
    machine_pairs: list[str] | None = None  # up --machine-pairs: the machine's monitor and the residuals too
    scenario: Path | None = None  # YAML of timed operating points (up --scenario, docs/sync.md)
    estimator: bool = False  # also run the load_estimator node (up --estimator, docs/estimation.md)


class NodeStarter(Protocol):
    """What starting an extra node needs of the supervisor (ros/bringup.py's Supervisor)."""

    log_dir: Path
    echo: Callable[[str], None]

    def start(
        self, name: str, extra_args: list[str], command: list[str] | None = None, node: str | None = None
    ) -> Any:
        """Start one node in its own session (its NodeProcess)."""
        ...
