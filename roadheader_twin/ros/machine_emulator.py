"""machine_emulator node: the emulated machine's controller (S-T7) - its twin's RotorState -> /machine/state.

Runs in the machine namespace next to a second twin (`roadheader-twin up --machine-emulator CONDITION`):
subscribes to `rotor_state` (/machine/rotor_state) and publishes, per block, the MachineState a controller
would report (telemetry.emulator: head speed, motor torque x speed as power, swing, rock f of the
condition), reliable keep last 10, as every telemetry source. Takes the common twin parameters (condition,
overrides, ...; ros/params.py) of the machine twin; a bad one: one line, exit 2. SIGINT / SIGTERM: exit 0.
"""

from __future__ import annotations

import sys
from typing import Any

from roadheader_twin_msgs.msg import MachineState, RotorState

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import state_block_from_msg
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import ToolNode, run_node
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.params import declare_settings
from roadheader_twin.telemetry.emulator import MachineEmulator
from roadheader_twin.telemetry.sample import machine_state_fields

NAME = "machine_emulator"


class MachineEmulatorNode(ToolNode):
    """Thin node over MachineEmulator."""

    def __init__(self) -> None:
        super().__init__(NAME, topics.MACHINE_NAMESPACE)
        self.settings = declare_settings(self)
        self.summary_file = self.settings.summary_file
        self.emulator = MachineEmulator(self.settings.config)
        profile = qos.profile("block", False)
        state = topics.relative_in(topics.MACHINE_STATE, topics.MACHINE_NAMESPACE)
        self.pub = self.create_publisher(MachineState, state, profile)
        self.create_subscription(RotorState, topics.relative(topics.ROTOR_STATE), self._on_state, profile)
        self.published = 0
        self.get_logger().info(
            f"emulating the machine's controller: {self.resolve_topic_name('rotor_state')} -> {self.pub.topic_name}"
        )

    def _on_state(self, msg: RotorState) -> None:
        sample = self.emulator.sample(state_block_from_msg(msg))
        if sample is not None:
            self.pub.publish(to_msg(MachineState, machine_state_fields(sample)))
            self.published += 1

    def summary(self) -> dict[str, Any]:
        """Messages published (written at SIGINT / SIGTERM)."""
        return {"node": NAME, "published": {self.pub.topic_name: self.published}}


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin machine_emulator -r __ns:=/machine`."""
    return run_node(MachineEmulatorNode, NAME, sys.argv if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
