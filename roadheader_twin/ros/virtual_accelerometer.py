"""virtual_accelerometer node: RotorState -> VirtualAccelerometer.feed -> AccelerationBlock (+ Imu per point).

AccelerationBlock: sensor.block_size samples per channel at sensor.sample_rate (SCADAS-like, 2048 Hz and 128
by default), every channel in one message, frame `cutting_head`. sensor_msgs/Imu mirrors on
/roadheader/imu/<point> at sensor.imu_rate Hz (sim time), linear acceleration in m/s^2 in the point's REP 103
frame (topics.FRAME_IDS), covariances per REP 145 (io.messages.imu_fields). At the end-of-run marker the
sensor is flushed (a last, shorter block) and an empty AccelerationBlock is forwarded as this stage's marker.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np
from roadheader_twin_msgs.msg import AccelerationBlock, RotorState
from sensor_msgs.msg import Imu

from roadheader_twin import topics
from roadheader_twin.core.blocks import SensorBlock, StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.sensor import VirtualAccelerometer
from roadheader_twin.io.wire.messages import acceleration_block_fields, imu_fields, point_axes, state_block_from_msg
from roadheader_twin.ros.common import BlockStage, StageFailedError, run_node

NAME = "virtual_accelerometer"


class VirtualAccelerometerNode(BlockStage):
    """Samples the rotor's accelerations like a SCADAS front end."""

    def __init__(self) -> None:
        super().__init__(NAME, topics.ROTOR_STATE, RotorState, state_block_from_msg)
        config = self.settings.config
        self.input_period = config.integrator.dt * config.integrator.output_every
        self.sensor = VirtualAccelerometer(
            config.sensor, self.settings.seed, self.input_period, sensor_channels(config)
        )
        self.imu_rate = config.sensor.imu_rate
        self.samples = 0  # per channel
        self.add_output(topics.ACCELERATION)
        self.imu_topics = {point: topics.imu_topic(point) for point in point_axes(self.sensor.channels)}
        for topic in self.imu_topics.values():
            self.add_output(topic)

    def check_first(self, block: StateBlock) -> None:
        """A run in progress (a restarted accelerometer): join it at the block's first sample."""
        if block.first_index != 0:
            self.sensor.resume_at(block.first_index)
            self.get_logger().warning(
                f"{self._input_name}: joining a run in progress at state sample {block.first_index} "
                f"(sim time {block.first_index * block.period:.3f} s)"
            )

    def process(self, block: StateBlock) -> None:
        """Filter and sample one state block; publish every full sensor block."""
        if abs(block.period - self.input_period) > 1e-15:
            raise StageFailedError(
                f"{self.input_topic}: sample_period {block.period:g} s, this node expects "
                f"{self.input_period:g} s (same condition/overrides on every node?)"
            )
        self.emit(self.sensor.feed(block))

    def emit(self, blocks: list[SensorBlock]) -> None:
        """Publish sensor blocks and their Imu mirror samples."""
        for block in blocks:
            self.publish(topics.ACCELERATION, AccelerationBlock, acceleration_block_fields(block))
            for point, _, fields in imu_fields(block, self.imu_rate):
                self.publish(self.imu_topics[point], Imu, fields)
            self.samples += len(block)
            self.sim_time_s = (block.first_index + len(block) - 1) / block.sample_rate

    def finish(self, next_index: int) -> None:
        """Flush the sensor (last, shorter block), then the end-of-run marker (an empty block)."""
        self.emit(self.sensor.flush())
        channels = len(self.sensor.channels)
        marker = SensorBlock(self.samples, self.sensor.sample_rate, self.sensor.channels, np.empty((channels, 0)))
        self.publish(topics.ACCELERATION, AccelerationBlock, acceleration_block_fields(marker))
        self.get_logger().info(f"end of run: {self.samples} samples per channel")

    def summary(self) -> dict[str, Any]:
        """Base summary + samples per channel and channel names."""
        return {
            **super().summary(),
            "samples_per_channel": self.samples,
            "channels": [c.name for c in self.sensor.channels],
            "state_samples": self.received,
        }


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin virtual_accelerometer`."""
    return run_node(VirtualAccelerometerNode, NAME, sys.argv if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
