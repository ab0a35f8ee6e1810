"""Compilation of the model's kernels ahead of a run, so that its cost (or the cache load) is timed apart.

Used by the offline driver (simulate.run), the sweep tasks and the rotor_simulator node: a node compiles
here, in the model package, without importing the offline driver. compile_kernels compiles what one
configuration runs (the 9-DOF time loop of MODEL.md's rotor, or the generic one of the shell option, S-H1);
compile_all_kernels every variant, for a set-up that warms numba's cache once (tools/setup_env.sh).
"""

from __future__ import annotations

import contextlib
import time

from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.rotor import Rotor, build_rotor
from roadheader_twin.errors import SimulationDivergedError

# The configurations whose kernels differ in compiled code: the default rotor and the shell's (S-H1).
ALL_VARIANTS = ((), ("shell.enabled=true",))


def compile_kernels(config: TwinConfig, rotor: Rotor) -> float:
    """Run every compiled kernel `config` uses on a tiny problem (4 load samples); returns the seconds it took."""
    start = time.perf_counter()
    probe = LoadGenerator(config, seed=0, duration=4 * config.load.dt)
    with contextlib.suppress(SimulationDivergedError):  # compiled all the same; the run reports it
        RotorIntegrator(config, rotor).feed(probe.next_block(probe.n_load))
    return time.perf_counter() - start


def compile_all_kernels(condition: str = "fp6") -> float:
    """compile_kernels for every variant of ALL_VARIANTS (faults share the default kernels); returns seconds."""
    start = time.perf_counter()
    for overrides in ALL_VARIANTS:
        config = load_config(condition, list(overrides))
        compile_kernels(config, build_rotor(config))
    return time.perf_counter() - start
