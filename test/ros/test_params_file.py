"""config/twin_params.yaml agrees with the parameters the nodes declare (no DDS: the declarations are read
from the node classes and ros/params.py, the file with PyYAML)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from roadheader_twin.ros import load_generator, monitor, rotor_simulator, virtual_accelerometer
from roadheader_twin.ros.params import COMMON
from roadheader_twin.ros.registry import NODES, STAGES

PARAMS = Path(__file__).resolve().parents[2] / "config" / "twin_params.yaml"
STAGE_CLASSES = {
    "load_generator": load_generator.LoadGeneratorNode,
    "rotor_simulator": rotor_simulator.RotorSimulatorNode,
    "virtual_accelerometer": virtual_accelerometer.VirtualAccelerometerNode,
}


@pytest.fixture(scope="module")
def document() -> dict[str, Any]:
    data: dict[str, Any] = yaml.safe_load(PARAMS.read_text())
    return data


def test_every_stage_of_the_registry_has_its_class() -> None:
    """The table drives `up` and the launch file; each stage row is a node class here."""
    assert set(STAGES) == set(STAGE_CLASSES)
    assert [n.name for n in NODES if n.role == "stage"] == list(STAGES)


def test_shared_section_is_last_and_holds_the_common_parameters(document: dict[str, Any]) -> None:
    """`/**` comes last (so `-p` wins over the file) and lists every common parameter with its default."""
    assert list(document)[-1] == "/**"
    shared = document["/**"]["ros__parameters"]
    assert shared == {spec.name: spec.default for spec in COMMON}


def test_node_sections_hold_each_node_own_parameters(document: dict[str, Any]) -> None:
    """Each `/**/<node>` section lists exactly that node's own parameters, with their defaults."""
    sections = {key.removeprefix("/**/"): value["ros__parameters"] for key, value in document.items() if key != "/**"}
    assert all(key.startswith("/**/") for key in document if key != "/**"), list(document)
    for name, cls in STAGE_CLASSES.items():
        own = {spec.name: spec.default for spec in cls.OWN_PARAMS}
        assert sections.get(name, {}) == own, name
    assert sections["monitor"] == {name: default for name, (default, _) in monitor.MONITOR_PARAMS.items()}
    assert set(sections) <= {*STAGES, "monitor"}


def test_the_registry_names_every_node_own_parameters() -> None:
    """registry.NodeEntry.parameters (what a node leaves alone when another node's key reaches it) lists
    exactly each node's own parameters: the stages' OWN_PARAMS, the monitor's, the recorder's and player's."""
    from dataclasses import fields

    from roadheader_twin.ros import (
        load_estimator,
        machine_follower,
        machine_player,
        machine_telemetry,
        player,
        recorder,
        residual_monitor,
    )
    from roadheader_twin.telemetry.follower import FollowerSettings

    declared = {name: tuple(spec.name for spec in cls.OWN_PARAMS) for name, cls in STAGE_CLASSES.items()}
    declared["monitor"] = tuple(monitor.MONITOR_PARAMS)
    declared["recorder"] = tuple(f.name for f in fields(recorder.RecorderOptions))
    declared["player"] = tuple(f.name for f in fields(player.PlayOptions))
    declared["machine_telemetry"] = tuple(machine_telemetry.PARAMS)
    declared["machine_follower"] = (*(f.name for f in fields(FollowerSettings)), *machine_follower.OWN)
    declared["machine_emulator"] = ()  # the common twin parameters only
    declared["machine_player"] = tuple(machine_player.PARAMS)
    declared["residual_monitor"] = tuple(residual_monitor.PARAMS)
    declared["load_estimator"] = tuple(load_estimator.ESTIMATOR_PARAMS)
    assert {node.name: node.parameters for node in NODES} == declared
