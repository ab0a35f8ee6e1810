"""machine_player node: an LMS recording (UFF 58/58b, Test.Lab .mat, CSV) as the machine's accelerations (S-T6).

Publishes the recording's blocks (telemetry.recording: 128 samples per channel, the file's start time kept)
as roadheader_twin_msgs/AccelerationBlock on `acceleration` in the machine namespace (/machine/acceleration),
paced at the file's own sample rate: block k is due at wall start + k x 128 / fs / `rate` (rate 0: as fast
as possible). QoS as the twin's AccelerationBlock (best effort, keep last 5 paced; reliable, keep all at
rate 0), so the monitor subscribes to it as to the twin. `roadheader-twin play FILE --as machine` runs it
in-process. Parameters: file, map (TWIN=MEASURED items, as compare --map), rate (1.0),
wait_for_subscribers_s (0). A bad file or map: one line, exit 2. SIGINT / SIGTERM: stop between blocks, exit 0.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from roadheader_twin_msgs.msg import AccelerationBlock

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import acceleration_block_fields, block_time_ns
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.entry import StopSignals, guarded, init_ros, stderr_line
from roadheader_twin.ros.params import ParameterError, declare_value, refuse_undeclared
from roadheader_twin.ros.player import Pacer
from roadheader_twin.telemetry.recording import Recording, recording_blocks
from roadheader_twin.topics import frame_of

NAME = "machine_player"
PARAMS: dict[str, tuple[Any, str]] = {
    "file": ("", "the LMS recording (.uff .unv .58 .mat .csv)"),
    "map": ([], "TWIN=MEASURED items: play measured channel MEASURED as twin channel TWIN"),
    "rate": (1.0, "speed factor (0 = as fast as possible)"),
    "wait_for_subscribers_s": (0.0, "s to wait for a subscriber before playing"),
}


@dataclass
class PlayedRecording:
    """What was played: blocks, samples per channel, wall s, and the paced lateness text."""

    blocks: int = 0
    samples: int = 0
    wall_s: float = 0.0
    lateness: str = ""


def parse_pairs(items: Sequence[str]) -> dict[str, str]:
    """TWIN=MEASURED items -> {twin: measured}; ParameterError naming a malformed or repeated item."""
    pairs: dict[str, str] = {}
    for item in items:
        twin, sep, measured = item.partition("=")
        if not sep or not twin.strip() or not measured.strip():
            raise ParameterError(f"map item {item!r}: expected TWIN=MEASURED, e.g. head.ax=CH03")
        if twin.strip() in pairs:
            raise ParameterError(f"map item {item!r}: {twin.strip()} is mapped twice")
        pairs[twin.strip()] = measured.strip()
    return pairs


class MachinePlayerNode(Node):
    """Thin node: Recording blocks -> AccelerationBlock on /machine/acceleration at the file's pace."""

    def __init__(self, stop: StopSignals | None = None, recording: Recording | None = None, **kwargs: Any) -> None:
        kwargs.setdefault("namespace", topics.MACHINE_NAMESPACE)
        super().__init__(NAME, **kwargs)
        self.stop = stop if stop is not None else StopSignals()
        self.values = {name: declare_value(self, name, default, text) for name, (default, text) in PARAMS.items()}
        refuse_undeclared(self)
        rate = float(self.values["rate"])
        if not (math.isfinite(rate) and rate >= 0):
            raise ParameterError(f"parameter rate = {rate}: expected a finite number >= 0")
        if recording is None:
            if not self.values["file"]:
                raise ParameterError("parameter file (the LMS recording to play) is required")
            recording = recording_blocks(Path(self.values["file"]), parse_pairs(self.values["map"]))
        self.recording = recording
        self.rate = rate
        topic = topics.relative_in(topics.MACHINE_ACCELERATION, topics.MACHINE_NAMESPACE)
        self.pub = self.create_publisher(AccelerationBlock, topic, qos.profile("stream", rate == 0))

    def running(self) -> bool:
        """False once SIGINT / SIGTERM arrived."""
        return not self.stop.requested and bool(rclpy.ok(context=self.context))

    def play(self, wait_s: float) -> PlayedRecording:
        """Wait up to wait_s for a subscriber, then publish every block when due."""
        import time

        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline and self.running() and self.pub.get_subscription_count() == 0:
            time.sleep(0.02)
        if wait_s > 0 and self.pub.get_subscription_count() > 0:
            time.sleep(0.25)  # the reader matches its side too
        result = PlayedRecording()
        pacer = Pacer(self.rate)
        blocks = self.recording.blocks
        wall0 = time.perf_counter()
        if blocks:
            pacer.restart(block_time_ns(blocks[0]))
        for block in blocks:
            if not pacer.wait(block_time_ns(block), self.running):
                break
            frame = frame_of(block.channels[0].point) if block.channels else ""
            self.pub.publish(to_msg(AccelerationBlock, acceleration_block_fields(block, frame)))
            result.blocks += 1
            result.samples += len(block)
        result.wall_s = time.perf_counter() - wall0
        result.lateness = pacer.summary()
        with suppress(Exception):
            self.pub.wait_for_all_acked(Duration(seconds=2.0))
        return result


def run_machine_player(
    parameters: Sequence[Parameter[Any]] = (), args: Sequence[str] | None = None, recording: Recording | None = None
) -> PlayedRecording:
    """Init rclpy, play the recording, shut down; KeyboardInterrupt after SIGINT / SIGTERM (CLI: 130)."""
    signals = StopSignals().install()
    node: MachinePlayerNode | None = None
    result = PlayedRecording()
    try:
        init_ros(args)
        node = MachinePlayerNode(stop=signals, recording=recording, parameter_overrides=list(parameters))
        result = node.play(float(node.values["wait_for_subscribers_s"]))
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        signals.restore()
    if signals.requested:
        raise KeyboardInterrupt
    return result


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin machine_player --ros-args -p file:=rec.uff`."""

    def body() -> int:
        with suppress(KeyboardInterrupt):
            run_machine_player(args=args if args is not None else sys.argv)
        return 0

    return guarded(NAME, body, stderr_line(NAME))


if __name__ == "__main__":
    sys.exit(main())
