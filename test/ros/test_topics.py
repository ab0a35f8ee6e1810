"""Topic names across namespaces: relative in the nodes, canonical (/roadheader/...) in bags."""

from __future__ import annotations

from pathlib import Path

import pytest

from roadheader_twin import topics
from roadheader_twin.io.bag.topics import PACED_QOS, TWIN_TOPICS, topic_table, twin_topic

REPO = Path(__file__).resolve().parents[2]


def test_relative_names() -> None:
    assert topics.relative(topics.CUTTING_LOAD) == "cutting_load"
    assert topics.relative(topics.imu_topic("head")) == "imu/head"
    assert topics.relative(topics.CLOCK) == "/clock"  # global


def test_canonical_and_back() -> None:
    """A twin in /twin2 records /twin2/rotor_state as /roadheader/rotor_state and replays it back there."""
    assert topics.canonical("/twin2/rotor_state", "/twin2") == topics.ROTOR_STATE
    assert topics.in_namespace(topics.ROTOR_STATE, "/twin2") == "/twin2/rotor_state"
    assert topics.canonical("/clock", "/") == "/clock"
    assert topics.canonical("/cutting_load", "/") == topics.CUTTING_LOAD
    assert topics.in_namespace(topics.CLOCK, "/twin2") == "/clock"
    for name in (topics.CUTTING_LOAD, topics.ACCELERATION, topics.imu_topic("spindle1")):
        assert topics.canonical(topics.in_namespace(name, "/a/b"), "/a/b") == name
        assert topics.canonical(name, topics.NAMESPACE) == name


def _doc_table(path: Path, heading: str) -> str:
    """The Markdown table right after `heading` in a document."""
    lines = path.read_text(encoding="utf-8").splitlines()
    start = lines.index(heading) + 1
    while not lines[start].startswith("|"):
        start += 1
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return "\n".join(lines[start:end]) + "\n"


@pytest.mark.parametrize(("document", "heading"), [("README.md", "### Topics"), ("docs/ros.md", "## Topics")])
def test_the_documented_topic_table_is_the_one_of_the_code(document: str, heading: str) -> None:
    """README.md and docs/ros.md show exactly the table generated from topics.SPECS, so neither can drift
    (regenerate with `python -c "from roadheader_twin.io.bag.topics import topic_table; print(topic_table())"`)."""
    assert _doc_table(REPO / document, heading) == topic_table()
    assert f"`{topics.FAULT_EVENTS}`" in topic_table()


def test_every_spec_is_named_in_any_namespace_and_found_back() -> None:
    machine = topics.MACHINE_NAMESPACE
    for spec in topics.SPECS:
        name = topics.topic_name(spec, machine)
        assert name == (spec.relative if spec.is_global else f"{machine}/{spec.relative}")
        assert topics.spec_of(spec.name) is spec
        assert topics.canonical(name, machine) == spec.name  # a bag of the machine twin reads like the twin's
    assert topics.topic_name(topics.spec("acceleration"), machine) == topics.MACHINE_ACCELERATION
    assert topics.spec_of("/roadheader/imu/mid") is topics.IMU_SPEC and topics.spec_of("/other/x") is None
    assert topics.spec_of(topics.MACHINE_STATE) is not None
    assert topics.MACHINE_STATE in TWIN_TOPICS  # recorded beside the twin


def test_bag_table_and_node_qos_derive_from_the_specs() -> None:
    """The recorded QoS of a topic is its kind's paced QoS, the nodes' profile in paced mode is the same."""
    from roadheader_twin.ros import qos

    for spec in topics.SPECS:
        if spec.recorded and spec is not topics.IMU_SPEC:
            msgtype, offered = TWIN_TOPICS[spec.name]
            assert msgtype == spec.type and offered == PACED_QOS[spec.kind]
        profile = qos.topic_profile(topics.topic_name(spec).replace("{point}", "head"), fast=False)
        assert profile.depth == PACED_QOS[spec.kind].depth
        assert profile.reliability.name == PACED_QOS[spec.kind].reliability.name
        assert qos.topic_profile(spec.name.replace("{point}", "head"), fast=True).history.name == "KEEP_ALL"
    assert twin_topic(topics.imu_topic("mid")) == (topics.IMU_TYPE, PACED_QOS["mirror"])
    with pytest.raises(ValueError, match="unknown QoS kind"):
        topics.TopicSpec("x", "std_msgs/msg/String", "bulk", "nobody", "never")
