"""ros/common.ToolNode: the tool nodes' run_node hooks (SIGINT / SIGTERM: last words, summary, stop)."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
from dds_helpers import dds_overrides, environ_set, private_domain_id

from roadheader_twin.ros.common import HOUSEKEEPING_S, ToolNode


class CountingNode(ToolNode):
    def __init__(self, summary_file: str) -> None:
        super().__init__("counting_tool", "/tool_test")
        self.summary_file = summary_file
        self.said = 0

    def last_words(self) -> None:
        self.said += 1

    def summary(self) -> dict[str, Any]:
        return {"node": self.get_name(), "said": self.said}


@pytest.fixture
def ros_context() -> Iterator[None]:
    with environ_set(dds_overrides(private_domain_id())):
        rclpy.init()
        try:
            yield
        finally:
            rclpy.try_shutdown()


@pytest.mark.parametrize("stop", ["interrupt", "terminate"])
def test_a_signal_says_last_words_writes_the_summary_and_stops(ros_context: None, tmp_path: Path, stop: str) -> None:
    path = tmp_path / "logs" / "tool.json"  # the folder is made
    node = CountingNode(str(path))
    try:
        assert (node.done, node.exit_code, node.interrupted) == (False, 0, False)
        assert node.housekeeping_period() == HOUSEKEEPING_S
        getattr(node, stop)()
        assert node.done and node.interrupted and node.exit_code == 0
        assert json.loads(path.read_text()) == {"node": "counting_tool", "said": 1}
        assert not list(path.parent.glob("*.tmp"))  # written atomically
    finally:
        node.destroy_node()


def test_without_a_summary_file_nothing_is_written(
    ros_context: None, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    node = CountingNode("")
    try:
        node.interrupt()
        assert node.said == 1 and node.done
        assert list(tmp_path.iterdir()) == []
    finally:
        node.destroy_node()
