"""The 9-DOF rotor: derived damping (A-D1, A-D2, A-T2), static equilibrium (A-N5) and linearised modes."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.dofs import LATERAL
from roadheader_twin.core.model.equilibrium import bearing_terms
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.modes import modal_analysis
from roadheader_twin.core.model.rotor import build_rotor

# MODEL.md's figures (fp6, fp10): three significant digits as printed.
SPEC_DAMPING = {
    "fp6": {"c1": 7.26e3, "c2": 1.13e4, "c_m": 3.92e5},
    "fp10": {"c1": 8.32e3, "c2": 1.30e4, "c_m": 1.63e6},
}


@pytest.mark.parametrize("condition", ["fp6", "fp10"])
def test_damping_coefficients_are_those_of_the_spec(condition: str) -> None:
    rotor = build_rotor(load_config(condition))
    spec = SPEC_DAMPING[condition]
    c1, c2 = rotor.bearing_damping
    assert c1 == pytest.approx(spec["c1"], rel=5e-3)  # A-D1
    assert c2 == pytest.approx(spec["c2"], rel=5e-3)
    assert rotor.motor_damping == pytest.approx(spec["c_m"], rel=5e-3)  # A-T2
    conn = rotor.connection_damping  # A-D2
    assert conn["c_b"] == pytest.approx(2.10e4, rel=5e-3)
    assert conn["c_t"] == pytest.approx(392, rel=5e-3)
    assert conn["c_gc"] == pytest.approx(7.40e3, rel=5e-3)
    assert conn["c_h"] == pytest.approx(1.24e4, rel=5e-3)


def test_static_equilibrium_at_t0_balances_the_load() -> None:
    config = load_config("fp6")
    integrator = RotorIntegrator(config)
    block = LoadGenerator(config, seed=1, duration=0.01).next_block(10)
    integrator.initial_state(block)
    q = integrator.q
    rotor = integrator.rotor
    assert q[2] == 0.0 and q[5] == pytest.approx(-rotor.mean_torque / config.rotor.kt, rel=1e-12)  # A-T1
    cages = (rotor.bearings[0].cage_ratio * q[2], rotor.bearings[1].cage_ratio * q[5])
    force, _ = bearing_terms(rotor.bearings, cages, q[LATERAL])
    stiffness = integrator.stiffness_at(0.0, q)
    residual = (stiffness @ q)[LATERAL] + force
    loads = integrator._initial_loads
    residual[4] -= loads[1]  # Rb on xh
    residual[5] -= loads[0]  # Ra on yh
    assert np.abs(residual).max() <= 1e-9 * np.abs(loads[:2]).max()
    assert np.all(integrator.v == 0.0)
    assert np.abs(integrator.a[LATERAL]).max() <= 1e-6  # lateral at rest: only the torsion is unbalanced


def test_modes_match_the_spec_figures() -> None:
    result = modal_analysis(build_rotor(load_config("fp6")))
    frequencies = np.array([m.frequency_hz for m in result.modes])
    assert np.all(np.diff(frequencies) > 0)
    by_dof = {m.dominant_dof: m for m in result.modes}
    assert by_dof["phih"].frequency_hz == pytest.approx(76.0, abs=1.0)  # A-T2: head torsion at 76 Hz
    assert frequencies[-1] == pytest.approx(1564.0, rel=5e-3)  # A-N1: I2-Ih on the spline
    assert by_dof["phi2"].frequency_hz == frequencies[-1]
    head_lateral = [m for m in result.modes if m.dominant_dof in ("xh", "yh")]
    assert all(0.009 < m.damping_ratio < 0.013 for m in head_lateral)  # A-D2: only 1.1 %
    assert all(30.0 < m.frequency_hz < 50.0 for m in head_lateral)  # k_h alone: 49 Hz (A-S1), softened
    # the motor's overdamped root -c_m/I1 (A-T2) and the rigid rotation
    rotor = build_rotor(load_config("fp6"))
    assert min(result.real_roots) == pytest.approx(-rotor.motor_damping / 3.19, rel=0.02)
    assert max(result.real_roots) == pytest.approx(0.0, abs=1e-6)
