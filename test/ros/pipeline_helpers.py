"""Helpers for the node tests: start the twin's node processes, collect every topic in this process.

Import as `import pipeline_helpers` (pytest puts test/ros on sys.path).
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import dds_helpers
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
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


class Collector:
    """Subscribes to topics in its own rclpy context and keeps (arrival monotonic s, message) per topic."""

    def __init__(self, domain_id: int, wanted: Sequence[str], fast: bool) -> None:
        self.messages: dict[str, list[tuple[float, Any]]] = defaultdict(list)
        self._lock = threading.Lock()
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain_id)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(f"test_collector_{os.getpid()}", context=self.context, namespace=topics.NAMESPACE)
        self.handshake = Handshake(self.node)  # confirms its subscriptions: it counts as an extra subscriber
        for topic in wanted:
            msg_type, kind = TOPIC_TYPES[topic]
            profile = qos.profile(kind, fast)
            self.handshake.watch(self.node.create_subscription(msg_type, topic, self._callback(topic), profile))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._stop = False
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _callback(self, topic: str) -> Any:
        def store(msg: Any) -> None:
            with self._lock:
                self.messages[topic].append((time.monotonic(), msg))

        return store

    def _spin(self) -> None:
        while not self._stop:
            self.executor.spin_once(timeout_sec=0.05)
            self.handshake.poll()

    def count(self, topic: str) -> int:
        """Messages received on `topic` so far."""
        with self._lock:
            return len(self.messages[topic])

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._stop = True
        self._thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextmanager
def collector(domain_id: int, wanted: Sequence[str], fast: bool) -> Iterator[Collector]:
    """A Collector for the duration of a with-block."""
    c = Collector(domain_id, wanted, fast)
    try:
        yield c
    finally:
        c.close()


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
