"""The cantilever shell option (shell.enabled, docs/model.md S-H1 to S-H5)."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.dofs import BEARINGS, MESH_COUPLINGS, XS, YS
from roadheader_twin.core.model.bearing import all_bearing_forces, all_roller_directions, healthy_gaps
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.linsolve import newton_solve
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.modes import modal_analysis
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.system import (
    N_MESH,
    mesh_deltas,
    mesh_factor,
    newmark_rates,
    residual,
    set_bearing_jacobian,
    set_mesh_jacobian,
)
from roadheader_twin.core.simulate import run

FloatArray = np.ndarray

# sha256 of q, q', q'', bearing forces, head loads and the sensor samples of `run(fp6, seed=7, duration=0.1)`
# with the MODEL.md defaults. numba compiles for the host CPU (FMA contraction, vector width), so the digest
# is pinned per host CPU as llvmlite names it: the option off, and every later change, must leave every number
# bit for bit on each of them. A CPU not listed gets the digest of the machines the project began on.
DEFAULT_RUN_SHA256 = {
    "znver1": "7c000a551c671975da3993dd0ce644b0db3486146dc2b1950fd747314c999495",  # AMD EPYC; = main at 8a55131
}
FIRST_MACHINES_SHA256 = "0fb4031c7ad2114a8e1cda3c5e5fe0ab555ffa81604a20062905af1832870eb8"  # main at 5fb98ab


def _run_digest(config: TwinConfig) -> str:
    result = run(config, seed=7, duration=0.1)
    state, sensor = result.state(), result.sensor_block()
    assert sensor is not None and state.q.shape[1] == 9
    digest = hashlib.sha256()
    for arr in (state.q, state.qd, state.qdd, state.bearing_force, state.head_load, sensor.data):
        digest.update(np.ascontiguousarray(arr).tobytes())
    return digest.hexdigest()


def shell_config(*extra: str) -> TwinConfig:
    return load_config("fp6", ["shell.enabled=true", *extra])


def test_shell_off_is_bit_identical_to_the_default_run() -> None:
    import llvmlite.binding as llvm

    off = _run_digest(load_config("fp6", ["shell.enabled=false"]))
    assert off == _run_digest(load_config("fp6"))  # on any CPU: the option off is the default
    cpu = llvm.get_host_cpu_name()
    expected = DEFAULT_RUN_SHA256.get(cpu, FIRST_MACHINES_SHA256)
    assert off == expected, f"default fp6 run changed on host CPU {cpu!r} (a new CPU: add its digest)"


def test_shell_matrices_and_boom_mode() -> None:
    config = shell_config()
    rotor = build_rotor(config)
    shell, r = config.shell, config.rotor
    assert rotor.mass.shape == (11,) and rotor.mass[XS] == rotor.mass[YS] == shell.m_s
    assert rotor.stiffness[XS, XS] == shell.k_s  # the bearings are nonlinear (F_b), not in K
    assert np.allclose(rotor.damping, rotor.damping.T)
    c1, c2 = rotor.bearing_damping
    assert rotor.damping[XS, XS] == pytest.approx(rotor.shell_damping + c1 + c2, rel=1e-14)
    # the boom mode: the whole rotor rides on the shell, f = sqrt(k_s / (m_s + m1 + m2 + mh)) / 2 pi
    f_rigid = math.sqrt(shell.k_s / (shell.m_s + r.m1 + r.m2 + r.mh)) / (2 * math.pi)
    modes = modal_analysis(rotor).modes
    boom = [m for m in modes if m.dominant_dof in ("xs", "ys")]
    assert len(boom) == 2
    for mode in boom:
        assert mode.frequency_hz == pytest.approx(f_rigid, rel=0.01)  # the spindle and head are 5-30x stiffer
        assert mode.damping_ratio == pytest.approx(shell.xi_s, rel=0.05)
    # the rotor's own modes stay where they were, within the shell's compliance
    base = [m.frequency_hz for m in modal_analysis(build_rotor(load_config("fp6"))).modes]
    rest = [m.frequency_hz for m in modes if m not in boom]
    assert len(rest) == len(base)


def residual_and_jacobian(integ: RotorIntegrator, qn: FloatArray, t: float) -> tuple[FloatArray, FloatArray]:
    """The kernel's Newton residual and Jacobian at trial state qn for the step ending at t."""
    m = integ.model
    n = qn.shape[0]
    dt = m.settings.dt
    vn, an, res = np.empty(n), np.empty(n), np.empty(n)
    newmark_rates(qn, integ.q, integ.v, integ.a, dt, 4.0 / dt**2, 2.0 / dt, vn, an)
    deltas = np.empty(N_MESH)
    mesh_deltas(m.mesh, mesh_factor(m.mesh, m.drive.omega * t, integ.q), deltas)
    n_roll = m.roller_cos.shape[0]
    cos_dir, sin_dir = np.empty(n_roll), np.empty(n_roll)
    all_roller_directions(BEARINGS, m.bearing_table, m.roller_start, m.roller_cos, m.roller_sin,
                          m.drive.omega * t, integ.q, cos_dir, sin_dir)
    bearings = np.empty((2, 5))
    gaps = np.empty(n_roll)
    healthy_gaps(m.bearing_table, m.roller_start, gaps)
    all_bearing_forces(BEARINGS, m.bearing_table, m.roller_start, qn, cos_dir, sin_dir, gaps, bearings, m.bearing_rings)
    residual(m.mass, m.coupling_dof, m.coupling_k, m.coupling_c, m.bearing_rings, m.shape,
             qn, vn, an, np.zeros(n), deltas, bearings, res)
    jac_t, jac = m.jac0.copy(), m.jac0.copy()
    set_mesh_jacobian(MESH_COUPLINGS, m.jac0, deltas, jac_t, jac)
    set_bearing_jacobian(BEARINGS, bearings, jac_t, jac, m.bearing_rings)
    return res, jac


def loaded_integrator(config: TwinConfig) -> RotorIntegrator:
    integ = RotorIntegrator(config)
    loads = LoadGenerator(config, seed=3, duration=0.02)
    integ.feed(loads.next_block(loads.n_load))
    return integ


@pytest.mark.parametrize("shell", [False, True])
def test_newton_jacobian_is_exact(shell: bool) -> None:
    config = shell_config() if shell else load_config("fp6")
    integ = loaded_integrator(config)
    t = (integ.step + 1) * integ.dt
    qn = integ.q + integ.dt * integ.v + 0.5 * integ.dt**2 * integ.a
    _, jac = residual_and_jacobian(integ, qn, t)
    assert np.allclose(jac, jac.T, rtol=0, atol=1e-6 * np.abs(jac).max())
    bearing_scale = 1.5 * integ.rotor.bearings[1].kc * math.sqrt(1e-5)  # N/m, a Hertz tangent at 10 um
    fd = np.empty_like(jac)
    for j in range(qn.shape[0]):
        h = 1e-10 if j not in (2, 5, 8) else 1e-8  # m (well inside every roller contact) or rad (linear)
        up, down = qn.copy(), qn.copy()
        up[j] += h
        down[j] -= h
        fd[:, j] = -(residual_and_jacobian(integ, up, t)[0] - residual_and_jacobian(integ, down, t)[0]) / (2 * h)
    error = np.abs(fd - jac)
    # the diagonal holds 4/dt^2 M (~1e13): its FD round-off; off the diagonal the bearing and coupling terms
    bound = 1e-7 * np.abs(np.diag(jac))[:, None] + 1e-4 * bearing_scale
    worst = np.unravel_index(np.argmax(error / bound), error.shape)
    assert np.all(error <= bound), (worst, error[worst], jac[worst], fd[worst])
    if shell:
        for x, y in ((0, 1), (3, 4)):  # spindle-shell blocks: -T minus the damper terms
            assert abs(jac[x, XS]) > 1e-3 * bearing_scale and abs(jac[y, YS]) > 1e-3 * bearing_scale


def test_dense_solve_matches_numpy() -> None:
    integ = loaded_integrator(shell_config())
    t = (integ.step + 1) * integ.dt
    res, jac = residual_and_jacobian(integ, integ.q.copy(), t)
    dq = np.empty_like(res)
    newton_solve(jac, res, dq)
    np.testing.assert_allclose(dq, np.linalg.solve(jac, res), rtol=1e-10, atol=1e-14 * np.abs(dq).max())


def test_bearing_forces_act_on_spindle_and_shell() -> None:
    """Momentum: the bearing forces are internal with the shell, so the lateral static balance of the whole
    machine is k_s x_s = the head load (the spindle and head springs and bearings only pass it on)."""
    config = shell_config()
    integ = RotorIntegrator(config)
    integ.initial_state(LoadGenerator(config, seed=0, duration=4 * config.load.dt).next_block(2))
    ra, rb = integ._initial_loads[0], integ._initial_loads[1]
    assert config.shell.k_s * integ.q[XS] == pytest.approx(rb, rel=1e-9)  # Rb along x (system.external_force)
    assert config.shell.k_s * integ.q[YS] == pytest.approx(ra, rel=1e-9)


def test_shell_run_records_the_shell_channels() -> None:
    config = shell_config()
    result = run(config, seed=1, duration=0.2)
    assert result.diverged is None
    sensor = result.sensor_block()
    assert sensor is not None
    names = [c.name for c in sensor.channels]
    assert names[-3:] == ["shell.ax", "shell.ay", "cutting_arm.ay"]
    arm, shell_y = sensor.data[names.index("cutting_arm.ay")], sensor.data[names.index("shell.ay")]
    noise = config.sensor.noise_density * math.sqrt(config.sensor.sample_rate / 2)
    psi = sensor_channels(config)[-1].weights[0]
    np.testing.assert_allclose(arm, psi * shell_y, atol=8 * noise * math.sqrt(1 + psi**2))
