"""load_generator node: LoadGenerator.next_block(load_block_size) -> CuttingLoad (+ WrenchStamped mirror).

Paced mode: block k (load_block_size x load.dt s of loads, 0.1 s by default) is published at wall time
start + k * block duration / real_time_factor (steady clock, no drift). Fast mode: lock-step, at most
`max_blocks_ahead` blocks published beyond the last RotorState seen (one RotorState answers each CuttingLoad).
After the last block (warm-up + duration s of loads) it sends the end-of-run marker (an empty CuttingLoad).

Operating point (docs/sync.md): the `scenario` parameter's changes, and live requests - on the topic
`operating_point` (roadheader_twin_msgs/OperatingPoint, NaN keeps a value) or through the parameter
`operating_point` (YAML text, `ros2 param set ... operating_point "{speed_rpm: 27, rock_f: 10, ramp_s: 1}"`) -
applied at the next block boundary. Every change, and every refusal with its reason, is an event on
`operating_point/applied` (transient local), stamped in sim time at the load sample it applies from; the
rotor simulator takes the live ones from there, and each CuttingLoad's frame id counts the live changes it
was made with (io.wire.operating), so the rotor waits for an event it has not seen yet.
duration = inf (paced only, ros/params.py refuses it in fast mode): the loads are streamed chunk by chunk
(model.loads.FactorStream, A-N5s) and the run goes on until SIGINT, which sends the marker.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from typing import Any

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult  # type: ignore[import-untyped]
from rclpy.parameter import Parameter
from roadheader_twin_msgs.msg import CuttingLoad, OperatingPoint, RotorState

from roadheader_twin import topics
from roadheader_twin.core.blocks import LOAD_BLOCK_SAMPLES, LoadBlock
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.scenario import apply_scenario, parse_request
from roadheader_twin.core.model.schedule import Change, OperatingRequest, ScheduleError
from roadheader_twin.errors import ConfigError
from roadheader_twin.io.wire.messages import cutting_load_fields, wrench_fields
from roadheader_twin.io.wire.operating import (
    change_event_fields,
    event_fields,
    frame_with_changes,
    request_from_msg,
)
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import POLL_S, TwinNode, run_node
from roadheader_twin.ros.params import ParamSpec, positive

NAME = "load_generator"


def _at_least_one(value: Any) -> str | None:
    return None if value >= 1 else "expected an integer >= 1"


class LoadGeneratorNode(TwinNode):
    """Publishes the run's cutting loads block by block."""

    OWN_PARAMS = (
        ParamSpec("load_block_size", LOAD_BLOCK_SAMPLES, "load samples per CuttingLoad message", _at_least_one),
        ParamSpec("wrench_rate", 50.0, "Hz (sim time) of the WrenchStamped mirror", positive),
        ParamSpec("max_blocks_ahead", 4, "fast mode: blocks published beyond the last RotorState", _at_least_one),
    )

    def __init__(self) -> None:
        super().__init__(NAME)
        s = self.settings
        self.generator = LoadGenerator(s.config, s.seed, s.total_time, random=s.random)
        self._announce: list[Change] = apply_scenario(self.generator.schedule, s.scenario)  # events still due
        self._requests: list[OperatingRequest] = []  # live requests, applied at the next block boundary
        self.live_changes = 0
        self.refused = 0
        self.generator.block(0, 1)  # compile (or load) the head-load kernel now, not in the first paced block
        if self.generator.unbounded:
            self.get_logger().info("unbounded run (duration inf): loads streamed (A-N5s) until SIGINT")
        self.block_size: int = s.node["load_block_size"]
        self.block_wall_s = self.block_size * self.generator.period / s.real_time_factor
        self.sent = 0  # CuttingLoad messages, the end-of-run marker included
        self.answered = 0  # RotorState messages seen
        self._paced_start: float | None = None
        self.add_output(topics.CUTTING_LOAD, 1)
        self.add_output(topics.CUTTING_LOAD_WRENCH)
        if self.fast:  # flow control: count the rotor's answers without deserialising them
            answers = self.create_subscription(
                RotorState, topics.relative(topics.ROTOR_STATE), self._on_state,
                qos.topic_profile(topics.ROTOR_STATE, True), raw=True,
                event_callbacks=self.wake_on_match_sub(),
            )
            self.handshake.watch(answers)  # the rotor waits for this reader too
        self.add_output(topics.OPERATING_POINT_APPLIED)  # latched: a late reader still gets every event
        requests = self.create_subscription(
            OperatingPoint, topics.relative(topics.OPERATING_POINT), self._on_request,
            qos.topic_profile(topics.OPERATING_POINT, self.fast),
        )
        self.handshake.watch(requests)  # the machine_follower holds its requests until this confirms it
        text = "YAML mapping of a live operating-point request, e.g. {speed_rpm: 27, rock_f: 10, ramp_s: 1}"
        self.declare_parameter("operating_point", "", ParameterDescriptor(description=text))
        self.add_on_set_parameters_callback(self._on_parameter)
        self.poll_timer(POLL_S, self.pump)  # paced: the blocks' wall-clock times; starting: the wait cadence

    def _on_request(self, msg: Any) -> None:
        request = request_from_msg(msg)
        if request.source == "scenario":  # "scenario" names the run's own changes, which the rotor has already
            request = replace(request, source="topic")
        self._requests.append(request)

    def _on_parameter(self, params: list[Parameter[Any]]) -> SetParametersResult:
        """The `operating_point` parameter: a malformed request is refused now, a good one queued."""
        for param in params:
            if param.name != "operating_point" or not str(param.value or "").strip():
                continue
            try:
                self._requests.append(parse_request(str(param.value), "parameter"))
            except ConfigError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def apply_requests(self) -> None:
        """Apply the queued requests at the next load sample (a block boundary), announcing each change due
        there (scenario ones included) and each refusal on operating_point/applied."""
        first = self.generator.next_index
        period = self.generator.period
        schedule = self.generator.schedule
        for request in self._requests:
            try:
                change = schedule.request(first, request)
            except ScheduleError as error:
                self.refused += 1
                point = schedule.changes[-1].target if schedule.changes else schedule.start
                fields = event_fields(first, period, point, request.ramp_s, request.source, request.request_id,
                                      str(error))
                self.publish(topics.OPERATING_POINT_APPLIED, OperatingPoint, fields)
                self.get_logger().warning(f"operating point refused ({request.source}): {error}")
                continue
            self.live_changes += 1
            self._announce.append(change)
            self.get_logger().info(f"operating point from load sample {first} ({request.source}): {change.target}")
        self._requests.clear()
        stop = first + self.block_size
        while self._announce and self._announce[0].first_index < stop:
            self.publish(topics.OPERATING_POINT_APPLIED, OperatingPoint, change_event_fields(self._announce.pop(0),
                                                                                              period))

    def _on_state(self, _raw: bytes) -> None:
        self.answered += 1
        self.pump()

    def due(self) -> int:
        """How many blocks may be published now (paced: by wall clock; fast: by the flow-control window)."""
        if self.fast:
            window: int = self.settings.node["max_blocks_ahead"]
            return window - (self.sent - self.answered)
        if self._paced_start is None:
            self._paced_start = time.monotonic()
        return int((time.monotonic() - self._paced_start) / self.block_wall_s) + 1 - self.sent

    def pump(self) -> None:
        """Publish the blocks that are due; after the last one, the marker; then end once it is answered."""
        if self.done or not self.outputs_ready():
            return
        if self.ending:
            if not self.fast or self.answered >= self.sent or self.interrupted:
                self.end_run()
            return
        for _ in range(max(self.due(), 0)):
            if self.generator.finished:
                self.send_marker()
                return
            self.apply_requests()
            self.send(self.generator.next_block(self.block_size))

    def send(self, block: LoadBlock) -> None:
        """Publish one load block and its wrench mirror samples."""
        frame = frame_with_changes(topics.ROTOR_FRAME, self.live_changes)
        self.publish(topics.CUTTING_LOAD, CuttingLoad, cutting_load_fields(block, frame))
        for _, fields in wrench_fields(block, self.settings.node["wrench_rate"]):
            self.publish(topics.CUTTING_LOAD_WRENCH, WrenchStamped, fields)
        self.sent += 1
        self.sim_time_s = (block.first_index + len(block) - 1) * block.period

    def send_marker(self) -> None:
        """The end-of-run marker: an empty CuttingLoad at the next load index."""
        picks = self.generator.model.layout.n_picks
        empty = np.empty(0)
        factors = np.empty((0, picks), dtype=np.float32)
        marker = LoadBlock(
            self.generator.next_index, self.generator.period, empty, empty, empty, empty,
            np.empty(0, dtype=np.uint16), factors, factors,
        )  # fmt: skip
        self.publish(topics.CUTTING_LOAD, CuttingLoad, cutting_load_fields(marker))
        self.sent += 1
        self.ending = True
        self.get_logger().info(f"end of run after {self.generator.next_index} load samples")

    def interrupt(self) -> None:
        """SIGINT: stop producing, send the end-of-run marker (once)."""
        if not self.ending and self._ready:
            self.send_marker()
        self.ending = True
        super().interrupt()

    def terminate(self) -> None:
        """SIGTERM: the end-of-run marker if not sent yet, then end now."""
        if not self.ending and self._ready:
            self.send_marker()
        self.ending = True
        super().terminate()

    def summary(self) -> dict[str, Any]:
        """Base summary + load samples sent."""
        return {**super().summary(), "load_samples": self.generator.next_index, "live_changes": self.live_changes,
                "refused_changes": self.refused}


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin load_generator`."""
    return run_node(LoadGeneratorNode, NAME, sys.argv if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
