"""Every message path of the shipped Foxglove layout (config/foxglove_layout.json) names a twin topic and
fields that exist in its message type (the twin's typestore), filters included."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from rosbags.interfaces import Nodetype

from roadheader_twin import topics
from roadheader_twin.io.bag.topics import twin_topic
from roadheader_twin.io.wire.typestore import twin_typestore

LAYOUT = Path(__file__).resolve().parents[2] / "config" / "foxglove_layout.json"
PATH = re.compile(r"^(?P<topic>/[\w/]+?)(?P<filter>\{[^}]*\})?(?P<fields>(\.\w+|\[[\d:]*\])*)$")


def message_paths(node: Any) -> Iterator[str]:
    """Every "value"/"path" string and every "topicToRender" in a layout's panel configs."""
    if isinstance(node, dict):
        for key, value in node.items():
            if (key in ("value", "path") and isinstance(value, str)) or key == "topicToRender":
                yield value
            else:
                yield from message_paths(value)
    elif isinstance(node, list):
        for item in node:
            yield from message_paths(item)


def field_type(msgtype: str, field: str) -> tuple[int, Any]:
    """(node type, detail) of a field of a message type; KeyError if there is none."""
    return dict(twin_typestore().fielddefs[msgtype][1])[field]


def check(path: str) -> None:
    match = PATH.match(path)
    assert match, f"unparsable path {path}"
    topic = match["topic"]
    if topic.startswith(topics.MACHINE_NAMESPACE + "/"):  # the machine's monitor: the same node, its namespace
        topic = topics.NAMESPACE + topic.removeprefix(topics.MACHINE_NAMESPACE)
    known = twin_topic(topic)
    assert known is not None, f"{path}: {topic} is not a twin topic"
    msgtype = known[0]
    if match["filter"]:
        name = re.match(r'\{(\w+)==', match["filter"])
        assert name and field_type(msgtype, name.group(1))[0] == Nodetype.BASE, path
    current: tuple[int, Any] = (Nodetype.NAME, msgtype)
    for part in re.findall(r"\.\w+|\[[\d:]*\]", match["fields"] or ""):
        node, detail = current
        if part.startswith("."):
            assert node == Nodetype.NAME, f"{path}: {part} of a non-message"
            current = field_type(detail, part[1:])
        else:
            assert node in (Nodetype.ARRAY, Nodetype.SEQUENCE), f"{path}: {part} of a non-array"
            current = detail[0]


def test_layout_paths_exist_in_the_message_types() -> None:
    layout = json.loads(LAYOUT.read_text())
    paths = list(message_paths(layout["configById"]))
    assert len(paths) >= 20
    for path in paths:
        if path == topics.DIAGNOSTICS:
            assert twin_topic(path) is not None
            continue
        check(path)


def test_a_wrong_path_is_caught() -> None:
    with pytest.raises((AssertionError, KeyError)):
        check('/roadheader/condition{channel=="head.ax"}.velocity_rmss')
    with pytest.raises(AssertionError):
        check("/roadheader/nothing.x")
