"""The offline driver: LoadGenerator -> RotorIntegrator -> VirtualAccelerometer over blocks.

The ROS nodes run the very same three objects with the same block sizes (ARCHITECTURE.md), so a fast-mode
DDS run reproduces this driver's numbers exactly. The run simulates warm-up + duration seconds; the warm-up
(A-N5, 0.5 s by default) is discarded from the statistics.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from roadheader_twin.core.blocks import LOAD_BLOCK_SAMPLES, LoadBlock, SensorBlock, StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import TwinConfig, output_period
from roadheader_twin.core.dofs import dofs_of
from roadheader_twin.core.model.integrator import RotorDivergedError, RotorIntegrator, concatenate_states
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.scenario import ScenarioStep, apply_scenario
from roadheader_twin.core.model.step_control import resolve_step
from roadheader_twin.core.model.warmup import compile_kernels
from roadheader_twin.core.sensor import VirtualAccelerometer, concatenate_sensor
from roadheader_twin.errors import SimulationDivergedError


@dataclass
class SimulationResult:
    """A whole run: loads, rotor states and sensor samples (warm-up included), with timing."""

    config: TwinConfig
    seed: int
    duration: float  # s, analysed time
    random: bool
    loads: list[LoadBlock] = field(default_factory=list, repr=False)
    states: list[StateBlock] = field(default_factory=list, repr=False)
    sensor: list[SensorBlock] = field(default_factory=list, repr=False)
    wall_s: float = 0.0  # s of integration, compilation excluded
    jit_s: float = 0.0  # s of JIT compilation or cache load
    diverged: SimulationDivergedError | None = None
    scenario: tuple[ScenarioStep, ...] = ()  # the operating-point changes of the run (S-O6)

    @property
    def warmup(self) -> float:
        """Discarded warm-up in s (A-N5)."""
        return self.config.integrator.warmup

    def state(self) -> StateBlock:
        """Every recorded rotor state as one block."""
        period = self.config.integrator.dt * self.config.integrator.output_every
        return concatenate_states(self.states, period, 0, dofs_of(self.config).n)

    def sensor_block(self) -> SensorBlock | None:
        """Every sensor sample as one block (None if the run produced none)."""
        return concatenate_sensor(self.sensor) if self.sensor else None

    def simulated_time(self) -> float:
        """Sim time reached in s."""
        state = self.state()
        return (state.first_index + len(state) - 1) * state.period if len(state) else 0.0


STATE_COPIES = 3  # a run's states live as blocks, as their concatenation (SimulationResult.state) and in np.savez
FACTOR_BYTES = 16  # per pick and load sample: the z and y factors (float32) and their float64 intermediates
LOAD_SAMPLE_BYTES = 64  # per load sample: Ra, Rb, Rc, M, engaged and the two factor columns of the LoadBlocks
RUN_BASE_BYTES = 50e6  # what any run holds besides its records (traced: ~19 MB for fp6)


def run_memory_bytes(config: TwinConfig, duration: float) -> float:
    """Peak bytes a finite run of warm-up + `duration` s holds (an upper estimate: 50 MB + ~11 MB per s of fp6,
    where a traced run holds ~19 MB + ~4 MB per s and the process ~9 MB more per s while it writes): rotor
    states at the output rate (A-N7), pick-load factors at load.dt (A-N4) and the sensor samples."""
    total = config.integrator.warmup + duration
    n_dof = dofs_of(config).n
    state_bytes = (3 * n_dof + 9) * 8 * STATE_COPIES  # q, qd, qdd, 4 bearing forces, 4 head loads, iterations
    sensor_bytes = config.sensor.sample_rate * len(sensor_channels(config)) * 8 * 2
    per_s = state_bytes / output_period(config) + LOAD_SAMPLE_BYTES / config.load.dt + sensor_bytes
    return RUN_BASE_BYTES + total * per_s + factor_bytes(config, duration)


def factor_bytes(config: TwinConfig, duration: float) -> float:
    """Bytes of the random pick-load factors a finite run of warm-up + `duration` s draws at once (A-N4, A-N5):
    what the load generator holds, offline and in the load_generator node."""
    total = config.integrator.warmup + duration
    return total / config.load.dt * config.head.lines * config.head.helices * FACTOR_BYTES


def run(
    config: TwinConfig,
    seed: int,
    duration: float,
    random: bool = True,
    progress: Callable[[float, float], None] | None = None,
    scenario: Sequence[ScenarioStep] = (),
    keep_states: bool = True,
) -> SimulationResult:
    """Simulate warm-up + duration seconds; progress(sim_time, total) is called after every block.

    scenario: operating-point changes during the run (S-O5, S-O6; ConfigError if the model cannot run one);
    the load generator and the integrator each hold the same changes, as the nodes do.

    A diverging run stops at the failing step, in whichever block: the result keeps everything computed
    until then (the initial state at least) and carries the error in `diverged`.
    keep_states False: the rotor states go to the sensor and are then dropped (`states` stays empty), for runs
    whose record is fast (the high-frequency path's 40 kHz, S-HF4) and only the sensor is wanted.
    """
    rotor = build_rotor(config)
    config = resolve_step(config, rotor)
    result = SimulationResult(config=config, seed=seed, duration=duration, random=random)
    integrator = RotorIntegrator(config, rotor)
    # checks the rate first
    sensor = VirtualAccelerometer(config.sensor, seed, integrator.output_period, sensor_channels(config))
    result.jit_s = compile_kernels(config, rotor)
    total = config.integrator.warmup + duration
    start = time.perf_counter()  # wall_s covers everything but compilation: load generation included
    generator = LoadGenerator(config, seed, total, random=random)
    apply_scenario(generator.schedule, scenario)
    apply_scenario(integrator.schedule, scenario)
    result.scenario = tuple(scenario)
    while not generator.finished:
        loads = generator.next_block(LOAD_BLOCK_SAMPLES)
        result.loads.append(loads)
        try:
            states = integrator.feed(loads)
        except RotorDivergedError as error:
            if len(error.partial):
                result.states.append(error.partial)
                result.sensor.extend(sensor.feed(error.partial))
            result.diverged = error
            break
        if keep_states:
            result.states.append(states)
        result.sensor.extend(sensor.feed(states))
        if progress is not None:
            progress(integrator.time, total)
    result.sensor.extend(sensor.flush())
    result.wall_s = time.perf_counter() - start
    return result
