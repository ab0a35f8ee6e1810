"""Docs and docstrings name the nodes as ROS resolves them: `/roadheader/rotor_simulator`, not a stale
`/rotor_simulator` (every node runs in topics.NAMESPACE)."""

from __future__ import annotations

import re
from pathlib import Path

from roadheader_twin.ros.registry import NODES

REPO = Path(__file__).resolve().parents[2]
# a node's name right after a slash that does not follow a namespace or a placeholder: " /rotor_simulator",
# "`/monitor/reset" (not "/roadheader/monitor" nor "<logs>/monitor.log")
STALE = re.compile(r"(?<![\w/*.}>])/(" + "|".join(n.name for n in NODES) + r")\b")


def test_no_node_is_named_outside_its_namespace() -> None:
    docs = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    files = [*docs, *sorted((REPO / "roadheader_twin").rglob("*.py"))]
    found = [
        f"{path.relative_to(REPO)}:{number}: {line.strip()}"
        for path in files
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if STALE.search(line)
    ]
    assert not found, found


def test_the_pattern_finds_what_it_must() -> None:
    assert STALE.search('ros2 param set /rotor_simulator faults "[]"')
    assert not STALE.search("ros2 param set /roadheader/rotor_simulator faults")
    assert not STALE.search("/**/rotor_simulator: and ros/monitor.py")
