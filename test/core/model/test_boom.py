"""The boom's modal model (shell.boom, docs/model.md S-B1 to S-B5) and the beam model behind its defaults."""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from scipy import linalg

from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.config.boom_modes import BoomMode, plane_realisation, structure_realisations
from roadheader_twin.core.dofs import SHELL_DOFS, XS, YS, dofs_of, plane_dofs
from roadheader_twin.core.model.boom_beam import Arm, arm_modes, clamped_tip_mass_hz
from roadheader_twin.core.model.modes import modal_analysis
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.simulate import run
from roadheader_twin.errors import ConfigError

# sha256 of run(fp6 + shell.enabled=true, seed 7, 0.1 s) on main before the boom option (as test_shell.py's
# DEFAULT_RUN_SHA256, per host CPU): the shell with shell.boom off must stay bit for bit what it was.
SHELL_RUN_SHA256 = {
    "znver1": "a94fd006f2c27af16085b5b8a8c71d49f26b03f88630bc7bb6e32a6a022b66bc",  # main at c21b8db
}

ONE_MODE = ("shell.boom.slew_hz=0", "shell.boom.lift_hz=0")


def _digest(config: TwinConfig) -> str:
    result = run(config, seed=7, duration=0.1)
    state, sensor = result.state(), result.sensor_block()
    assert sensor is not None
    digest = hashlib.sha256()
    for arr in (state.q, state.qd, state.qdd, state.bearing_force, state.head_load, sensor.data):
        digest.update(np.ascontiguousarray(arr).tobytes())
    return digest.hexdigest()


def boom_config(*extra: str) -> TwinConfig:
    return load_config("fp6", ["shell.enabled=true", "shell.boom.enabled=true", *extra])


def one_mode_config(config: TwinConfig) -> TwinConfig:
    """The boom with one bending mode per plane set to the lumped shell's m_s, k_s, xi_s (S-H1, S-H3)."""
    shell = config.shell
    f = math.sqrt(shell.k_s / shell.m_s) / (2 * math.pi)
    sets = [f"shell.boom.{k}_{p}={v!r}" for k in ("bend_x", "bend_y")
            for p, v in (("hz", f), ("mass", shell.m_s), ("xi", shell.xi_s))]
    return boom_config(*ONE_MODE, *sets)


def test_boom_off_keeps_the_shell_bit_identical() -> None:
    import llvmlite.binding as llvm

    shell = load_config("fp6", ["shell.enabled=true"])
    assert dofs_of(shell) is SHELL_DOFS
    digest = _digest(shell)
    assert digest == _digest(load_config("fp6", ["shell.enabled=true", "shell.boom.enabled=false"]))
    cpu = llvm.get_host_cpu_name()
    if cpu in SHELL_RUN_SHA256:
        assert digest == SHELL_RUN_SHA256[cpu], f"the shell run changed on host CPU {cpu!r}"


def test_one_mode_per_plane_is_the_lumped_shell() -> None:
    lumped = load_config("fp6", ["shell.enabled=true"])
    modal = one_mode_config(lumped)
    assert dofs_of(modal) is SHELL_DOFS
    a, b = build_rotor(lumped), build_rotor(modal)
    np.testing.assert_array_equal(a.mass, b.mass)
    np.testing.assert_allclose(b.stiffness, a.stiffness, rtol=1e-13, atol=1e-13 * np.abs(a.stiffness).max())
    np.testing.assert_allclose(b.damping, a.damping, rtol=1e-13, atol=1e-13 * np.abs(a.damping).max())
    ra, rb = run(lumped, seed=3, duration=0.2), run(modal, seed=3, duration=0.2)
    qa, qb = ra.state().qdd, rb.state().qdd
    np.testing.assert_allclose(qb, qa, rtol=0, atol=1e-8 * np.abs(qa).max())  # round-off, carried over 2000 steps
    arm_a = {c.name: c for c in sensor_channels(lumped)}["cutting_arm.ay"]
    arm_b = {c.name: c for c in sensor_channels(modal)}["cutting_arm.ay"]
    assert arm_b.dofs == arm_a.dofs == (YS,) and arm_b.weights == pytest.approx(arm_a.weights, rel=1e-14)


def test_realised_plane_has_the_given_modes_and_receptance() -> None:
    modes = (BoomMode("slew", 0, 3.3, 5100.0, 0.05, "rigid"), BoomMode("bend_x", 0, 11.25, 4000.0, 0.02, "bending"))
    plane = plane_realisation(modes, rotor_mass=2126.0)
    omega2 = linalg.eigh(plane.stiffness, np.diag(plane.mass), eigvals_only=True)
    np.testing.assert_allclose(np.sqrt(omega2) / (2 * math.pi), [3.3, 11.25], rtol=1e-12)
    for f in (1.0, 7.0, 30.0):  # the spline end's undamped receptance is the modal sum (S-B3)
        w2 = (2 * math.pi * f) ** 2
        dynamic = plane.stiffness - w2 * np.diag(plane.mass)
        tip = float(np.linalg.solve(dynamic, np.eye(2)[0])[0])
        expected = sum(1.0 / (m.modal_mass * ((2 * math.pi * m.frequency_hz) ** 2 - w2)) for m in modes)
        assert tip == pytest.approx(expected, rel=1e-10)
    np.testing.assert_allclose(plane.point_weights(0.0, 3.0), [1.0, 0.0], atol=1e-14)
    # a point 1.2 m back on a 3 m arm reads 0.6 of the rigid mode's tip amplitude and 0.432 of the bending's
    eta = np.linalg.solve(plane.basis.T, np.eye(2)[0])  # q with modal coordinates (1, 0) (mass-normalised)
    assert plane.point_weights(1.2, 3.0) @ eta == pytest.approx(0.6 / math.sqrt(5100.0), rel=1e-12)
    eta = np.linalg.solve(plane.basis.T, np.eye(2)[1])
    assert plane.point_weights(1.2, 3.0) @ eta == pytest.approx(0.432 / math.sqrt(4000.0), rel=1e-12)


def test_twin_boom_modes_are_the_planes_with_the_rotor_at_the_spline_end() -> None:
    """The bearings (~1e9 N/m) are far stiffer than the boom: its coupled modes are each plane's with the
    rotor's mass m1 + m2 + mh added at the spline end, within the bearings' compliance."""
    config = boom_config()
    r = config.rotor
    rotor_mass = r.m1 + r.m2 + r.mh
    rotor = build_rotor(config)
    dofs = rotor.dofs
    assert dofs.n == 13 and dofs.names[11:] == ("xb1", "yb1") and plane_dofs(dofs, 1) == (YS, 12)
    twin = sorted(m.frequency_hz for m in modal_analysis(rotor).modes if m.frequency_hz < 20.0)
    expected = []
    for plane in structure_realisations(config, rotor_mass):
        mass = plane.mass.copy()
        mass[0] += rotor_mass
        expected += list(np.sqrt(linalg.eigh(plane.stiffness, np.diag(mass), eigvals_only=True)) / (2 * math.pi))
    np.testing.assert_allclose(twin, sorted(expected), rtol=0.01)
    assert rotor.mass[XS] == pytest.approx(1.0 / (1 / 5100.0 + 1 / 4000.0), rel=1e-14)


def test_boom_run_and_arm_point() -> None:
    config = boom_config()
    result = run(config, seed=1, duration=0.5)
    assert result.diverged is None
    channels = {c.name: c for c in sensor_channels(config)}
    arm = channels["cutting_arm.ay"]
    assert arm.dofs == (YS, 12)
    qdd = result.state().qdd
    assert np.all(np.isfinite(qdd)) and float(np.abs(arm.values(qdd)).max()) > 0.0


def test_boom_needs_the_shell() -> None:
    with pytest.raises(ConfigError, match=r"shell\.boom\.enabled = true needs shell\.enabled = true"):
        load_config("fp6", ["shell.boom.enabled=true"])
    with pytest.raises(ConfigError, match="each plane needs a mode"):
        boom_config("shell.boom.lift_hz=0", "shell.boom.bend_y_hz=0")


@pytest.mark.parametrize("tip_ratio", [0.0, 0.2716, 1.0, 5.0])
def test_cantilever_with_tip_mass_matches_the_closed_form(tip_ratio: float) -> None:
    arm = Arm(3.0, 4000.0, 1.8e8, tip_ratio * 12000.0)
    closed = clamped_tip_mass_hz(arm) if tip_ratio else 1.8751040687**2 * math.sqrt(1.8e8 / (4000.0 * 3.0**4)) / (
        2 * math.pi)
    first = arm_modes(arm)[0]
    assert first.frequency_hz == pytest.approx(closed, rel=1e-6)
    assert first.shape_at(0.0, 3.0) == pytest.approx(1.0)
    if tip_ratio:  # Rayleigh with the static shape: m_eff = M_t + 33/140 rho A L, within 1 % for a tip mass
        rayleigh = math.sqrt(3 * 1.8e8 / 27 / (arm.tip_mass + 33 / 140 * 12000.0)) / (2 * math.pi)
        assert first.frequency_hz == pytest.approx(rayleigh, rel=0.01)


def test_clamped_closed_form_no_tip_mass_constant() -> None:
    arm = Arm(1.0, 1.0, 1.0, 1e-12)
    assert clamped_tip_mass_hz(arm) * 2 * math.pi == pytest.approx(3.5160153, rel=1e-6)


def test_arm_on_cylinders_rigid_mode() -> None:
    """A stiff arm on a pivot spring: the rigid turn, w^2 = k_theta / (L^2 (rho A L / 3 + M_t))."""
    arm = Arm(3.0, 4000.0, 1e13, 1100.0, pivot_stiffness=2e7)
    first = arm_modes(arm)[0]
    expected = math.sqrt(2e7 / 9.0 / (4000.0 + 1100.0)) / (2 * math.pi)
    assert first.frequency_hz == pytest.approx(expected, rel=1e-6)
    assert first.modal_mass == pytest.approx(4000.0 + 1100.0, rel=1e-6)
    assert first.shape_at(1.2, 3.0) == pytest.approx(0.6, rel=1e-5)


def test_the_housings_stack_on_the_boom() -> None:
    """hf_path's housings (S-HF1) go under the outer rings on whatever structure dofs_of gives: here the boom."""
    config = boom_config("hf_path.enabled=true")
    rotor = build_rotor(config)
    assert rotor.dofs.names[9:] == ("xs", "ys", "xb1", "yb1", "hx1", "hy1", "hx2", "hy2")
    assert rotor.dofs.bearing_rings.tolist() == [[13, 14], [15, 16]]
    low = sorted(m.frequency_hz for m in modal_analysis(rotor).modes if m.frequency_hz < 20.0)
    bare = modal_analysis(build_rotor(boom_config())).modes
    boom_only = sorted(m.frequency_hz for m in bare if m.frequency_hz < 20.0)
    np.testing.assert_allclose(low, boom_only, rtol=0.02)  # the housings' 190 kg barely move the boom's modes
    arm = {c.name: c for c in sensor_channels(config)}["cutting_arm.ay"]
    assert arm.dofs == (YS, 12)
