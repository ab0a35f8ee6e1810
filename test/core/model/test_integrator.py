"""RotorIntegrator over load blocks: compiled vs plain Python, block-size invariance, divergence."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.integrator import RotorIntegrator, concatenate_states
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.errors import SimulationDivergedError

REPO = Path(__file__).resolve().parents[3]


def integrate(config, duration: float, block: int, seed: int = 1):
    generator = LoadGenerator(config, seed=seed, duration=duration)
    integrator = RotorIntegrator(config)
    blocks = []
    while not generator.finished:
        blocks.append(integrator.feed(generator.next_block(block)))
    return concatenate_states(blocks, integrator.output_period, 0)


PYTHON_RUN = """
import json, sys
import numpy as np
from roadheader_twin.core.config import load_config
sys.path.insert(0, sys.argv[1])
from test_integrator import integrate
state = integrate(load_config("fp6"), 0.01, 40)
print(json.dumps({"q": state.q.tolist(), "qdd": state.qdd.tolist(), "it": state.newton_iterations.tolist()}))
"""


def test_numba_and_plain_python_steps_agree() -> None:
    """NUMBA_DISABLE_JIT=1 runs the very same kernel source as plain Python (the reference step)."""
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(REPO))
    done = subprocess.run(
        [sys.executable, "-c", PYTHON_RUN, str(Path(__file__).parent)],
        env=env, capture_output=True, text=True, timeout=600, check=True,
    )
    plain = json.loads(done.stdout)
    compiled = integrate(load_config("fp6"), 0.01, 40)
    for key, ours in (("q", compiled.q), ("qdd", compiled.qdd)):
        theirs = np.array(plain[key])
        scale = np.abs(ours).max(axis=0)
        assert np.all(np.abs(ours - theirs) <= 1e-9 * scale), key
    assert plain["it"] == compiled.newton_iterations.tolist()


def test_newton_converges_in_two_iterations_every_step() -> None:
    state = integrate(load_config("fp6"), 0.2, 400)
    assert np.all(state.newton_iterations[1:] == 2)  # A-N1


def test_block_sizes_do_not_change_a_single_bit() -> None:
    config = load_config("fp6")
    a = integrate(config, 0.12, 400)
    b = integrate(config, 0.12, 37)
    for name in ("q", "qd", "qdd", "bearing_force", "head_load"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_the_same_seed_gives_identical_results() -> None:
    config = load_config("fp6")
    a, b = integrate(config, 0.05, 400, seed=3), integrate(config, 0.05, 400, seed=3)
    c = integrate(config, 0.05, 400, seed=4)
    assert np.array_equal(a.qdd, b.qdd)
    assert not np.array_equal(a.qdd, c.qdd)


@pytest.mark.parametrize(
    ("override", "what", "dof"),
    [
        ("integrator.max_displacement=1e-4", "non-physical", ("y1", "y2", "yh", "x1", "x2", "xh")),
        ("integrator.max_iterations=1", "Newton did not converge", None),
    ],
)
def test_divergence_names_time_and_dof_and_keeps_the_states(override: str, what: str, dof) -> None:
    config = load_config("fp6", [override])
    generator = LoadGenerator(config, seed=1, duration=0.05)
    integrator = RotorIntegrator(config)
    with pytest.raises(SimulationDivergedError) as caught:
        while not generator.finished:
            integrator.feed(generator.next_block(400))
    error = caught.value
    assert what in str(error) and "\n" not in str(error)
    assert error.time_s >= 0.0 and f"t = {error.time_s:.6f} s" in str(error)
    if dof is not None:
        assert error.dof in dof
    partial = error.partial  # type: ignore[attr-defined]
    assert np.all(np.isfinite(partial.q))


def test_divergence_in_the_first_block_keeps_the_initial_state() -> None:
    """A failure inside the first load block returns what was computed, starting with the t = 0 state."""
    config = load_config("fp6", ["integrator.max_displacement=1.5e-3"])  # |q| reaches it at t ~ 0.05 s
    generator = LoadGenerator(config, seed=1, duration=0.2)
    integrator = RotorIntegrator(config)
    with pytest.raises(SimulationDivergedError) as caught:
        integrator.feed(generator.next_block(400))
    partial = caught.value.partial  # type: ignore[attr-defined]
    assert partial.first_index == 0 and 0.0 < caught.value.time_s < 0.1
    failed_step = round(caught.value.time_s / integrator.dt)
    assert len(partial) == 1 + (failed_step - 1) // integrator.output_every  # t = 0 and every output before it
    assert np.all(partial.qd[0] == 0.0) and partial.newton_iterations[0] == 0  # the static initial state (A-N5)
    assert np.abs(partial.q[:, [0, 1, 3, 4, 6, 7]]).max() <= 1.5e-3


def test_an_unsolvable_static_equilibrium_is_one_clear_error() -> None:
    from roadheader_twin.core.model.equilibrium import EquilibriumError
    from roadheader_twin.core.model.rotor import build_rotor
    from roadheader_twin.errors import TwinError

    with pytest.raises(EquilibriumError) as caught:
        build_rotor(load_config("fp6", ["rotor.kb=1e300"]))
    message = str(caught.value)
    assert isinstance(caught.value, TwinError) and caught.value.exit_code == 2
    assert "static equilibrium" in message and "rotor.kb = 1e+300" in message and "\n" not in message
