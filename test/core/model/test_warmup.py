"""The compiled time loops: which one a run uses, that it compiles only that one, and that both agree."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import newmark
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator

PROBE = """
import json
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import newmark
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.warmup import compile_all_kernels, compile_kernels
config = load_config("fp6")
compile_kernels(config, build_rotor(config))
def compiled():
    return [len(newmark.newmark_advance.signatures), len(newmark.newmark_advance_any.signatures)]
default_only = compiled()
compile_all_kernels()
print(json.dumps([default_only, compiled()]))
"""


def test_each_shape_gets_its_time_loop() -> None:
    default = RotorIntegrator(load_config("fp6")).model
    shell = RotorIntegrator(load_config("fp6", ["shell.enabled=true"])).model
    assert newmark.kernel_for(default) is newmark.newmark_advance
    assert newmark.kernel_for(shell) is newmark.newmark_advance_any
    assert newmark.kernel_for(shell, scheduled=True) is newmark.newmark_scheduled_any
    assert default.shape == newmark.DEFAULT_SHAPE and shell.shape.n_dof == 11 and shell.shape.rings_on_shell
    # the loop follows the model's shape; a shape that contradicts the arrays is refused, not compiled
    with pytest.raises(ValueError, match=r"shape \(9, \d+, False\) holds arrays of shape \(11, \d+, True\)"):
        newmark.kernel_for(shell._replace(shape=newmark.DEFAULT_SHAPE))


def test_a_default_run_compiles_only_its_loop_and_the_set_up_warms_both() -> None:
    done = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, check=True)
    default_only, everything = json.loads(done.stdout)
    assert default_only == [1, 0]
    assert everything == [1, 1]


def test_the_generic_loop_reproduces_the_9_dof_loop_bit_for_bit() -> None:
    config = load_config("fp6", ["integrator.warmup=0"])
    block = LoadGenerator(config, seed=3, duration=0.02).next_block(10**6)
    states = []
    for kernel in (newmark.newmark_advance, newmark.newmark_advance_any):
        integrator = RotorIntegrator(config)
        integrator._kernel = kernel
        states.append(integrator.feed(block))
    fixed, generic = states
    assert len(fixed) == len(generic) > 150  # 0.02 s of outputs at 10 kHz
    for name in ("q", "qd", "qdd", "bearing_force", "head_load", "newton_iterations"):
        assert np.array_equal(getattr(fixed, name), getattr(generic, name)), name
