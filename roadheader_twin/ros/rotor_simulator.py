"""rotor_simulator node: CuttingLoad -> RotorIntegrator.feed -> RotorState (+ /clock, the sim time).

One RotorState answers each CuttingLoad (it may hold no sample; the load generator's fast-mode flow control
counts them). /clock: one tick every 1 / clock_rate s of sim time that the states have reached; in fast mode
published as soon as computed, in paced mode released by a steady wall-clock timer at start + t_sim /
real_time_factor, so sim time advances smoothly rather than in 0.1 s steps.

Faults switch on while it runs through the parameter `faults` (a string array of faults.* overrides, e.g.
`ros2 param set /roadheader/rotor_simulator faults "['faults.lost_picks.picks=[0, 19]']"`, any faults.* key): a bad
request is refused with its one-line reason; an accepted one takes effect at the next load block (lost picks on
the load blocks, the other faults in the integrator: RotorIntegrator.set_faults) and is published as JSON on
/roadheader/fault_events, which the recorder records (model.fault_switch, docs/faults.md). A `faults` value
given at start (`-p "faults:=['faults.unbalance.mass_eccentricity=50']"`, a params file, the output of
`ros2 param dump`) is the first request, switched on at the first load block; a bad one exits 2.

Operating point (docs/sync.md): the `scenario` parameter's changes, and the live changes the load generator
announces on operating_point/applied (transient local, so none is missed); a CuttingLoad made with more live
changes than this node has seen (its frame id says how many) waits for their events.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from typing import Any

from rcl_interfaces.msg import SetParametersResult  # type: ignore[import-untyped]
from rclpy.parameter import Parameter
from roadheader_twin_msgs.msg import CuttingLoad, OperatingPoint, RotorState
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from roadheader_twin import topics
from roadheader_twin.core.blocks import LoadBlock, StateBlock
from roadheader_twin.core.model.fault_switch import FaultSwitch
from roadheader_twin.core.model.integrator import RotorIntegrator, concatenate_states
from roadheader_twin.core.model.scenario import apply_scenario
from roadheader_twin.core.model.schedule import ScheduleError
from roadheader_twin.core.model.warmup import compile_kernels
from roadheader_twin.errors import ConfigError, SimulationDivergedError
from roadheader_twin.io.wire.messages import clock_fields, load_block_from_msg, rotor_state_fields
from roadheader_twin.io.wire.operating import event_from_msg, live_changes_of
from roadheader_twin.ros import qos
from roadheader_twin.ros.common import POLL_S, BlockStage, StageFailedError, run_node
from roadheader_twin.ros.params import ParameterError, ParamSpec, positive

NAME = "rotor_simulator"
FAULTS_TEXT = "faults.* overrides switched on at the next load block (docs/faults.md)"


class RotorSimulatorNode(BlockStage):
    """Integrates the rotor over the received load blocks."""

    OWN_PARAMS = (
        ParamSpec("clock_rate", 100.0, "Hz (sim time) of /clock ticks", positive),
        ParamSpec("faults", [], FAULTS_TEXT, read_only=False),
    )

    def __init__(self) -> None:
        super().__init__(NAME, topics.CUTTING_LOAD, CuttingLoad, load_block_from_msg)
        self.integrator = RotorIntegrator(self.settings.config)
        self.fault_switch = FaultSwitch(self.integrator.config)
        start_faults = _fault_overrides(self.settings.node["faults"])
        try:
            if start_faults:  # checked before the kernels load: a bad one exits 2 at once
                self.fault_switch.request(start_faults)
        except ConfigError as error:
            raise ParameterError(f"parameter faults: {error}") from None
        apply_scenario(self.integrator.schedule, self.settings.scenario)
        self.live_changes = 0  # live operating-point changes taken from operating_point/applied
        self.create_subscription(
            OperatingPoint, topics.relative(topics.OPERATING_POINT_APPLIED), self._on_change,
            qos.topic_profile(topics.OPERATING_POINT_APPLIED, self.fast),
        )
        jit_s = compile_kernels(self.settings.config, self.integrator.rotor)  # before any reader can wait on us
        self.get_logger().info(f"kernels ready in {jit_s:.2f} s")
        self.tick_ns = round(1e9 / self.settings.node["clock_rate"])
        self._next_tick = 0  # index of the next /clock tick
        self._ticks: deque[int] = deque()  # computed, not yet published tick times in ns (paced mode)
        self._clock_start: float | None = None
        self._clock_done = False
        self._next_out = 0  # index of the next rotor output sample
        self.add_output(topics.ROTOR_STATE, 2 if self.fast else 1)
        self.add_output(topics.CLOCK)
        self.add_output(topics.FAULT_EVENTS)
        self.add_on_set_parameters_callback(self._on_fault_request)
        if not self.fast:
            self.poll_timer(POLL_S, self._release_ticks)  # no ticks before the first state: sleeps while waiting

    def _on_change(self, msg: Any) -> None:
        """An accepted live change of the load generator: the same change in this node's schedule."""
        first, point, ramp_s, source, request_id, accepted = event_from_msg(msg)
        if not accepted or source == "scenario":  # refused, or one of the run's own scenario changes
            return
        try:
            self.integrator.schedule.add(first, point, ramp_s, source, request_id)
        except ScheduleError as error:
            self.fail(StageFailedError(f"operating_point/applied: load sample {first}: {error}"))
            return
        self.live_changes += 1
        self.pump()

    def can_take(self, msg: Any) -> bool:
        """A CuttingLoad waits until the live changes it was made with have arrived."""
        return live_changes_of(str(msg.header.frame_id)) <= self.live_changes

    def check_first(self, block: LoadBlock) -> None:
        """The rotor starts from rest at load sample 0: it cannot join a run in progress."""
        if block.first_index != 0:
            raise StageFailedError(
                f"{self._input_name}: the first CuttingLoad starts at load sample {block.first_index}, not 0: "
                "the rotor cannot join a run in progress (its state at that time is unknown); "
                "restart the whole pipeline"
            )

    def process(self, block: LoadBlock) -> None:
        """Integrate one load block and publish its states (the partial block, then the error, if it diverges)."""
        if abs(block.period - self.integrator.config.load.dt) > 1e-15:
            raise StageFailedError(
                f"{self.input_topic}: sample_period {block.period:g} s, this node's load.dt is "
                f"{self.integrator.config.load.dt:g} s (same condition/overrides on every node?)"
            )
        event = self.fault_switch.apply(self.integrator.time, self.integrator)
        if event is not None:
            self.publish(topics.FAULT_EVENTS, String, {"data": event})
            self.get_logger().info(f"faults switched at sim time {self.integrator.time:.4f} s: {event}")
        try:
            states = self.integrator.feed(self.fault_switch.loads(block))
        except SimulationDivergedError as error:
            partial = getattr(error, "partial", None)
            self.emit(partial if partial is not None else self._empty())
            self.fail(error)
            self.ending = True
            self.finish(self._next_out)
            self.end_run()
            return
        self.emit(states)

    def _on_fault_request(self, params: list[Parameter[Any]]) -> SetParametersResult:
        """The `faults` parameter: check the request now, apply it at the next block boundary."""
        for param in params:
            if param.name != "faults":
                continue
            try:
                if _fault_overrides(param.value):  # [] or [''] asks for nothing
                    self.fault_switch.request(_fault_overrides(param.value))
            except ConfigError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def emit(self, states: StateBlock) -> None:
        """Publish a RotorState and queue the /clock ticks the states reached."""
        self.publish(topics.ROTOR_STATE, RotorState, rotor_state_fields(states))
        self._next_out = states.first_index + len(states)
        if len(states) == 0:
            return
        self.sim_time_s = (states.first_index + len(states) - 1) * states.period
        reached_ns = round(self.sim_time_s * 1e9)
        while self._next_tick * self.tick_ns <= reached_ns:
            self._ticks.append(self._next_tick * self.tick_ns)
            self._next_tick += 1
        if self.fast or self.interrupted:
            self._flush_ticks()

    def _flush_ticks(self) -> None:
        while self._ticks:
            self.publish(topics.CLOCK, Clock, clock_fields(self._ticks.popleft()))

    def _release_ticks(self) -> None:
        """Paced mode: publish the ticks whose wall time has come; end the run once drained."""
        if self._ticks and self._clock_start is None:
            self._clock_start = time.monotonic()
        if self._clock_start is not None:
            now_ns = (time.monotonic() - self._clock_start) * self.settings.real_time_factor * 1e9
            while self._ticks and self._ticks[0] <= now_ns:
                self.publish(topics.CLOCK, Clock, clock_fields(self._ticks.popleft()))
        if self._clock_done and not self._ticks and not self.done:
            self.end_run()

    def finish(self, next_index: int) -> None:
        """Forward the end-of-run marker (an empty RotorState at the next output index)."""
        self.publish(topics.ROTOR_STATE, RotorState, rotor_state_fields(self._empty()))
        self.get_logger().info(f"end of run at sim time {self.sim_time_s:.4f} s")

    def end_run(self) -> None:
        """Paced mode: let the pending /clock ticks drain at their pace first (the timer ends the run)."""
        if not self.fast and self._ticks and not self._clock_done and not self.interrupted:
            self._clock_done = True
            return
        super().end_run()

    def interrupt(self) -> None:
        """SIGINT: from now on publish /clock ticks as soon as computed; end as every stage does."""
        super().interrupt()
        self._flush_ticks()

    def _empty(self) -> StateBlock:
        return concatenate_states([], self.integrator.output_period, self._next_out, self.integrator.dofs.n)

    def summary(self) -> dict[str, Any]:
        """Base summary + load samples received and states published."""
        return {**super().summary(), "load_samples": self.received}


def _fault_overrides(value: list[str]) -> list[str]:
    """The non-blank faults.* overrides of a `faults` value (its type is checked by the declaration)."""
    return [text for text in value if text.strip()]


def main(args: list[str] | None = None) -> int:
    """Console script / `ros2 run roadheader_twin rotor_simulator`."""
    return run_node(RotorSimulatorNode, NAME, sys.argv if args is None else args)


if __name__ == "__main__":
    sys.exit(main())
