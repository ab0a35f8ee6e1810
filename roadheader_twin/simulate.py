"""The offline driver: LoadGenerator -> RotorIntegrator -> VirtualAccelerometer over blocks.

The ROS nodes run the very same three objects with the same block sizes (ARCHITECTURE.md), so a fast-mode
DDS run reproduces this driver's numbers exactly. The run simulates warm-up + duration seconds; the warm-up
(A-N5, 0.5 s by default) is discarded from the statistics.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from roadheader_twin.analysis.stats import array_stats
from roadheader_twin.blocks import LoadBlock, SensorBlock, StateBlock
from roadheader_twin.config import TwinConfig
from roadheader_twin.errors import SimulationDivergedError
from roadheader_twin.model.integrator import RotorIntegrator, concatenate_states
from roadheader_twin.model.loads import LoadGenerator
from roadheader_twin.model.rotor import Rotor, build_rotor
from roadheader_twin.model.step_control import resolve_step
from roadheader_twin.records import acceleration_channels
from roadheader_twin.sensor import VirtualAccelerometer, concatenate_sensor

FloatArray = npt.NDArray[np.float64]

LOAD_BLOCK_SAMPLES = 400  # 0.1 s of loads at 0.25 ms per CuttingLoad message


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

    @property
    def warmup(self) -> float:
        """Discarded warm-up in s (A-N5)."""
        return self.config.integrator.warmup

    def state(self) -> StateBlock:
        """Every recorded rotor state as one block."""
        period = self.config.integrator.dt * self.config.integrator.output_every
        return concatenate_states(self.states, period, 0)

    def sensor_block(self) -> SensorBlock | None:
        """Every sensor sample as one block (None if the run produced none)."""
        return concatenate_sensor(self.sensor) if self.sensor else None

    def simulated_time(self) -> float:
        """Sim time reached in s."""
        state = self.state()
        return (state.first_index + len(state) - 1) * state.period if len(state) else 0.0


def compile_kernels(config: TwinConfig, rotor: Rotor) -> float:
    """Run every compiled kernel on a tiny problem so that compilation (or the cache load) is timed apart.

    Returns the seconds it took.
    """
    start = time.perf_counter()
    probe = LoadGenerator(config, seed=0, duration=4 * config.load.dt)
    with contextlib.suppress(SimulationDivergedError):  # compiled all the same; the run reports it
        RotorIntegrator(config, rotor).feed(probe.next_block(probe.n_load))
    return time.perf_counter() - start


def run(
    config: TwinConfig,
    seed: int,
    duration: float,
    random: bool = True,
    progress: Callable[[float, float], None] | None = None,
) -> SimulationResult:
    """Simulate warm-up + duration seconds; progress(sim_time, total) is called after every block.

    A diverging run stops at the failing step: the result keeps everything computed until then and
    carries the error in `diverged`.
    """
    rotor = build_rotor(config)
    config = resolve_step(config, rotor)
    result = SimulationResult(config=config, seed=seed, duration=duration, random=random)
    result.jit_s = compile_kernels(config, rotor)
    total = config.integrator.warmup + duration
    start = time.perf_counter()  # wall_s covers everything but compilation: load generation included
    generator = LoadGenerator(config, seed, total, random=random)
    integrator = RotorIntegrator(config, rotor)
    sensor = VirtualAccelerometer(config.sensor, seed, integrator.output_period)
    while not generator.finished:
        loads = generator.next_block(LOAD_BLOCK_SAMPLES)
        result.loads.append(loads)
        try:
            states = integrator.feed(loads)
        except SimulationDivergedError as error:
            partial = getattr(error, "partial", None)
            if partial is not None and len(partial):
                result.states.append(partial)
                result.sensor.extend(sensor.feed(partial))
            result.diverged = error
            break
        result.states.append(states)
        result.sensor.extend(sensor.feed(states))
        if progress is not None:
            progress(integrator.time, total)
    result.sensor.extend(sensor.flush())
    result.wall_s = time.perf_counter() - start
    return result


def channel_statistics(values: FloatArray) -> dict[str, float]:
    """max |a|, variance and RMS of a record (Table 2; E-T7: the 'valid value' is the RMS); NaN if empty."""
    if values.size == 0:
        return {"max": float("nan"), "variance": float("nan"), "rms": float("nan")}
    stats = array_stats(values)
    return {"max": stats.max_abs, "variance": stats.variance, "rms": stats.rms}


def summary(result: SimulationResult) -> dict[str, Any]:
    """The content of summary.json."""
    channels = acceleration_channels(result.state(), result.warmup)
    simulated = result.simulated_time()
    analysed = max(simulated - result.warmup, 0.0)
    state = result.state()
    iterations = state.newton_iterations[1:] if len(state) > 1 else state.newton_iterations
    out: dict[str, Any] = {
        "condition": result.config.condition,
        "seed": result.seed,
        "random_loads": result.random,
        "duration_s": result.duration,
        "warmup_s": result.warmup,
        "simulated_s": simulated,
        "dt": result.config.integrator.dt,
        "output_period_s": state.period,
        "channels": {channel.name: channel_statistics(channel.data) for channel in channels},
        "newton_iterations": {
            "max": int(iterations.max()) if iterations.size else 0,
            "histogram": np.bincount(iterations).tolist() if iterations.size else [],
        },
        "wall_s": result.wall_s,
        "jit_s": result.jit_s,
        "real_time_factor": (simulated / result.wall_s) if result.wall_s > 0 else float("nan"),
        "analysed_s": analysed,
        "config": result.config.to_dict(),
    }
    if result.diverged is not None:
        out["diverged"] = str(result.diverged)
    return out
