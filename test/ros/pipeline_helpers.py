"""Helpers for the node tests: start the twin's node processes, collect every topic in this process.

Import as `import pipeline_helpers` (pytest puts test/ros on sys.path).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import dds_helpers
from dds_peer import DdsPeer
from geometry_msgs.msg import WrenchStamped
from roadheader_twin_msgs.msg import AccelerationBlock, CuttingLoad, OperatingPoint, RotorState
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu
from std_msgs.msg import String

from roadheader_twin import topics
from roadheader_twin.ros import qos
from roadheader_twin.ros.handshake import Handshake
from roadheader_twin.ros.registry import STAGES

NODES = STAGES  # started downstream first
FASTDDS_XML = dds_helpers.REPO / "config" / "fastdds_twin.xml"
IMU_POINTS = ("head", "spindle2", "spindle1", "shell", "cutting_arm", "mid")  # shell.enabled and an added point

TOPIC_TYPES: dict[str, tuple[type[Any], str]] = {
    topics.CUTTING_LOAD: (CuttingLoad, "block"),
    topics.CUTTING_LOAD_WRENCH: (WrenchStamped, "mirror"),
    topics.ROTOR_STATE: (RotorState, "block"),
    topics.ACCELERATION: (AccelerationBlock, "stream"),
    topics.CLOCK: (Clock, "clock"),
    topics.FAULT_EVENTS: (String, "block"),  # the rotor simulator waits for a reader of its fault events too
    topics.OPERATING_POINT_APPLIED: (OperatingPoint, "block"),  # the load generator's events (docs/sync.md)
    **{topics.imu_topic(p): (Imu, "mirror") for p in IMU_POINTS},
}


def node_env(domain_id: int) -> dict[str, str]:
    """A node process environment: private localhost domain, the twin's Fast DDS profile."""
    env = dds_helpers.dds_env(domain_id)
    env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(FASTDDS_XML)
    return env


def node_args(node: str, params: dict[str, Any], extra: Sequence[str] = ()) -> list[str]:
    """`python -m roadheader_twin.ros.<node> --ros-args -p k:=v ...`."""
    args = [sys.executable, "-m", f"roadheader_twin.ros.{node}", "--ros-args"]
    for key, value in params.items():
        text = str(value).lower() if isinstance(value, bool) else str(value)
        args += ["-p", f"{key}:={text}"]
    return [*args, *extra]


class Collector(DdsPeer):
    """A DdsPeer in the twin's namespace on the pipeline's topics (each with the profile its publisher uses);
    its handshake confirms its subscriptions, so it counts as an extra subscriber of the stages."""

    def __init__(self, domain_id: int, wanted: Sequence[str], fast: bool) -> None:
        super().__init__(domain_id, f"test_collector_{os.getpid()}", namespace=topics.NAMESPACE, start=False)
        self.handshake = Handshake(self.node)
        for topic in wanted:
            msg_type, kind = TOPIC_TYPES[topic]
            self.handshake.watch(self.subscribe(topic, msg_type, qos.profile(kind, fast)))
        self.start()

    def spin_once(self) -> None:
        """Spin, then answer the stages' handshake."""
        super().spin_once()
        self.handshake.poll()


@contextmanager
def collector(domain_id: int, wanted: Sequence[str], fast: bool) -> Iterator[Collector]:
    """A Collector for the duration of a with-block."""
    c = Collector(domain_id, wanted, fast)
    try:
        yield c
    finally:
        c.close()


def published_counts(summaries: Mapping[str, Mapping[str, Any]], topics_heard: Iterable[str]) -> dict[str, int]:
    """topic -> messages the nodes' summary files say they published, for the topics a collector hears."""
    heard = set(topics_heard)
    return {topic: int(n) for summary in summaries.values() for topic, n in summary.get("published", {}).items()
            if topic in heard}


def run_pipeline(
    domain_id: int, params: dict[str, Any], out_dir: Path, timeout: float = 90.0
) -> dict[str, tuple[int, str]]:
    """Start the three nodes (downstream first), wait for them to exit; node -> (exit code, output)."""
    procs = {}
    for node in NODES:
        node_params = {**params, "summary_file": str(out_dir / f"{node}.json")}
        procs[node] = dds_helpers.spawn_node_process(node_args(node, node_params), node_env(domain_id))
    results: dict[str, tuple[int, str]] = {}
    deadline = time.monotonic() + timeout
    try:
        for node, proc in procs.items():
            try:
                output, _ = proc.communicate(timeout=max(deadline - time.monotonic(), 0.1))
                results[node] = (proc.returncode, output)
            except Exception:
                results[node] = (-999, dds_helpers.stop_process_group(proc))
    finally:
        for proc in procs.values():
            dds_helpers.stop_process_group(proc, timeout=2.0)
    return results
