"""The twin's ROS nodes: one table for setup.py (executables, console scripts), `roadheader-twin up`, the
launch file and the tests.

Each row is a node: its name (node name, executable and console script alike), the module under
roadheader_twin/ros/ whose `main()` runs it, and its role:

* `stage`: a pipeline stage, started by `up` and the launch file in table order (downstream first) and given
  config/twin_params.yaml;
* `tool`: started on demand (the recorder by `up --record` / `record:=`, the monitor by `up --dashboard` /
  `monitor:=true`, the player by hand).

This file imports nothing but the standard library: setup.py loads it by path, before the package exists.
A new node (a monitor, a dashboard bridge) is one more row and one more module.
"""

from __future__ import annotations

from dataclasses import dataclass

PACKAGE = "roadheader_twin"


@dataclass(frozen=True)
class NodeEntry:
    """One node of the package."""

    name: str
    role: str  # "stage" or "tool"
    summary: str

    @property
    def module(self) -> str:
        """The module whose main() runs the node."""
        return f"{PACKAGE}.ros.{self.name}"


NODES: tuple[NodeEntry, ...] = (
    NodeEntry("virtual_accelerometer", "stage", "RotorState -> AccelerationBlock + Imu (SCADAS-like sampling)"),
    NodeEntry("rotor_simulator", "stage", "CuttingLoad -> RotorState + /clock (Newmark-beta rotor)"),
    NodeEntry("load_generator", "stage", "-> CuttingLoad + WrenchStamped (chi-square pick loads)"),
    NodeEntry("recorder", "tool", "twin topics -> rosbag2 MCAP bag"),
    NodeEntry("monitor", "tool", "AccelerationBlock + RotorState -> ConditionIndicators, Spectrum, /diagnostics"),
    NodeEntry("player", "tool", "rosbag2 MCAP bag -> topics, /clock"),
    NodeEntry("load_estimator", "tool",
              "AccelerationBlock -> LoadEstimate, WrenchStamped, BearingLoadEstimate, BearingLife"),
)

STAGES: tuple[str, ...] = tuple(n.name for n in NODES if n.role == "stage")  # start order: downstream first
RECORDER = "recorder"


def entry(name: str) -> NodeEntry:
    """The row of node `name` (KeyError for an unknown node)."""
    for node in NODES:
        if node.name == name:
            return node
    raise KeyError(name)
