"""A subscriber in the test process, on a private localhost domain, spinning in its own thread (tests only).

`Listener(domain, {topic: msg_class})` is test/ros/dds_peer.DdsPeer under the telemetry tests' name: it
collects (monotonic receive s, message) per topic, reliable keep-all (best effort for the topics
`best_effort` names, such as a paced twin's AccelerationBlock); `wait(topic, test, timeout)` returns the first
message satisfying `test` and the time it arrived.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from rclpy.qos import QoSProfile

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ros"))
import dds_helpers  # noqa: F401  (re-exported: `from ros_listener import Listener, dds_helpers`)
from dds_peer import DdsPeer


class Listener(DdsPeer):
    """DdsPeer with the telemetry tests' default node name."""

    def __init__(self, domain: int, subscriptions: dict[str, type[Any]], name: str = "telemetry_listener",
                 best_effort: tuple[str, ...] = (), profiles: dict[str, QoSProfile] | None = None) -> None:
        super().__init__(domain, name, subscriptions, best_effort=best_effort, profiles=profiles)
