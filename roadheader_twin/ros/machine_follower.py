"""machine_follower node: /machine/state -> operating-point requests on the twin's `operating_point` (S-T2, S-T3).

A thin adapter over telemetry.follower.Follower: each MachineState is judged there (rate limits, range,
order, confirmation of jumps); a request is published as roadheader_twin_msgs/OperatingPoint (source
"telemetry", header.stamp the wall time it was sent, NaN = keep) on `operating_point` in the twin's namespace
(/roadheader/operating_point), which the load generator applies at its next block boundary. Telemetry that
stops (`stale_after_s` wall s) or jumps implausibly is held - no request, the twin keeps its point - and
reported on /diagnostics as STALE with the reason and the counts (one status "machine_follower: telemetry",
every `diagnostic_period_s` and at each change of level).

Parameters: the FollowerSettings fields (speed_range_rpm as [lo, hi]), `state_topic` (/machine/state),
`diagnostic_period_s` (1.0), `summary_file`. A bad value stops the node with one line, exit 2.
"""

from __future__ import annotations

import sys
import time
from dataclasses import fields
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock
from rclpy.clock_type import ClockType
from rclpy.node import Node
from roadheader_twin_msgs.msg import MachineState, OperatingPoint

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import header_fields
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import ToolNode, run_node
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.params import ParameterError, declare_value, refuse_undeclared
from roadheader_twin.telemetry.follower import (
    LEVEL_NAMES,
    Follower,
    FollowerSettings,
    operating_point_request_fields,
)
from roadheader_twin.telemetry.sample import sample_from_msg

NAME = "machine_follower"
CHECK_PERIOD_S = 0.05  # wall s between two stale checks
OWN: dict[str, tuple[Any, str]] = {
    "state_topic": (topics.MACHINE_STATE, "the machine's MachineState topic"),
    "diagnostic_period_s": (1.0, "wall s between two DiagnosticArray messages"),
    "summary_file": ("", "write counts as JSON here at the end (and every second)"),
}


def follower_settings(node: Node) -> FollowerSettings:
    """Declare FollowerSettings' fields as parameters and build the settings (ParameterError if bad)."""
    defaults = FollowerSettings()
    values: dict[str, Any] = {}
    for f in fields(FollowerSettings):
        default = getattr(defaults, f.name)
        given = declare_value(node, f.name, list(default) if isinstance(default, tuple) else default, f.name)
        if isinstance(default, tuple):
            if isinstance(given, str) or len(given) != 2:
                raise ParameterError(f"parameter {f.name} = {given!r}: expected [low, high]")
            given = (float(given[0]), float(given[1]))
        elif isinstance(default, float) and isinstance(given, int) and not isinstance(given, bool):
            given = float(given)
        elif type(given) is not type(default):
            raise ParameterError(f"parameter {f.name} = {given!r}: expected {type(default).__name__}")
        values[f.name] = given
    settings = FollowerSettings(**values)
    try:
        settings.check()
    except ValueError as error:
        raise ParameterError(f"parameter {error}") from None
    return settings


class MachineFollowerNode(ToolNode):
    """Thin node over Follower (module text)."""

    def __init__(self) -> None:
        super().__init__(NAME, topics.NAMESPACE)
        self.follower = Follower(follower_settings(self))
        self.values = {name: declare_value(self, name, d, text) for name, (d, text) in OWN.items()}
        refuse_undeclared(self)
        period = self.values["diagnostic_period_s"]
        if not (isinstance(period, float | int) and period > 0):
            raise ParameterError(f"parameter diagnostic_period_s = {period!r}: expected a number > 0")
        self.summary_file = str(self.values["summary_file"])
        profile = qos.profile("block", False)
        self.pub_request = self.create_publisher(OperatingPoint, topics.relative(topics.OPERATING_POINT), profile)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, profile)
        self.create_subscription(MachineState, self.values["state_topic"], self._on_state, profile)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(CHECK_PERIOD_S, self._check, clock=self.steady)
        self.create_timer(float(period), self._publish_diagnostics, clock=self.steady)
        self.level = self.follower.level(time.monotonic())
        self.get_logger().info(
            f"following {self.resolve_topic_name(self.values['state_topic'])} -> "
            f"{self.pub_request.topic_name} (stale after {self.follower.settings.stale_after_s:g} s)"
        )

    def _on_state(self, msg: MachineState) -> None:
        request = self.follower.offer(sample_from_msg(msg), time.monotonic())
        if request is not None:
            self.pub_request.publish(to_msg(OperatingPoint, operating_point_request_fields(request, time.time_ns())))
        self._check()

    def _check(self) -> None:
        level = self.follower.level(time.monotonic())
        if level != self.level:
            reason = self.follower.reason or "following the machine"
            self.get_logger().info(f"telemetry {LEVEL_NAMES[self.level]} -> {LEVEL_NAMES[level]}: {reason}")
            self.level = level
            self._publish_diagnostics()

    def _publish_diagnostics(self) -> None:
        status = self.follower.status_fields(time.monotonic())
        status["level"] = bytes([status["level"]])  # a `byte` field: rclpy wants bytes
        array = {"header": header_fields(time.time_ns(), ""), "status": [status]}
        self.pub_diagnostics.publish(to_msg(DiagnosticArray, array))
        self.write_summary()

    def summary(self) -> dict[str, Any]:
        """The follower's counts and its last request."""
        last = self.follower.last_request
        return {"node": NAME, "counts": dict(self.follower.counts.__dict__),
                "last_request": None if last is None else dict(last.__dict__),
                "level": LEVEL_NAMES[self.level], "reason": self.follower.reason}

    def last_words(self) -> None:
        """SIGINT / SIGTERM: the last diagnostics."""
        self._publish_diagnostics()


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin machine_follower`."""
    return run_node(MachineFollowerNode, NAME, sys.argv if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
