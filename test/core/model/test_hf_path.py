"""The high-frequency path (hf_path.enabled, docs/model.md S-HF1, S-HF2): bearing housings under the outer rings."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.dofs import BEARINGS, SHELL_DOFS, XS, dof_set, dofs_of, with_housings
from roadheader_twin.core.model.housing import housings
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.modes import modal_analysis
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.simulate import run
from roadheader_twin.errors import ConfigError

FloatArray = np.ndarray


def hf_config(*extra: str) -> TwinConfig:
    return load_config("fp6", ["hf_path.enabled=true", *extra])


@pytest.mark.parametrize("shell", [False, True])
def test_housings_sit_between_the_rings_and_the_structure(shell: bool) -> None:
    config = hf_config(f"shell.enabled={str(shell).lower()}")
    structure, rotor = dof_set(shell), build_rotor(config)
    dofs = rotor.dofs
    assert dofs.names == dofs_of(config).names and dofs.n == structure.n + 4 and dofs.housings
    parts = housings(config.hf_path)
    for b, part in enumerate(parts):
        assert part.frequency_hz == pytest.approx((config.hf_path.f_b1, config.hf_path.f_b2)[b], rel=1e-12)
        for axis in range(2):
            ring, support = int(dofs.bearing_rings[b, axis]), int(structure.bearing_rings[b, axis])
            journal = int(BEARINGS[b, axis])
            assert rotor.mass[ring] == part.mass
            assert rotor.stiffness[ring, ring] == pytest.approx(part.stiffness, rel=1e-12)
            # the housing's damper to its support and the bearing damper c_j (A-D1) from the journal
            c_j = rotor.bearing_damping[b]
            assert rotor.damping[ring, ring] == pytest.approx(part.damping + c_j, rel=1e-12)
            assert rotor.damping[journal, ring] == pytest.approx(-c_j, rel=1e-12)
            if support >= 0:  # on the shell: K and C couple the housing to it, the journal no more
                assert rotor.stiffness[ring, support] == pytest.approx(-part.stiffness, rel=1e-12)
                assert rotor.damping[ring, support] == pytest.approx(-part.damping, rel=1e-12)
                assert rotor.damping[journal, support] == 0.0
    for matrix in (rotor.stiffness, rotor.damping):
        assert np.array_equal(matrix, matrix.T)
        assert np.linalg.eigvalsh(matrix).min() > -1e-9 * np.abs(matrix).max()
    # the rotor's own stiffness is the structure's model's; the shell carries the housings' springs too
    base = build_rotor(load_config("fp6", [f"shell.enabled={str(shell).lower()}"]))
    assert np.array_equal(rotor.stiffness[:9, :9], base.stiffness[:9, :9])
    assert np.array_equal(rotor.mass[: structure.n], base.mass)
    if shell:
        springs = sum(part.stiffness for part in parts)
        assert rotor.stiffness[XS, XS] == pytest.approx(base.stiffness[XS, XS] + springs, rel=1e-12)


def test_with_housings_composes_on_any_structure() -> None:
    housed = with_housings(SHELL_DOFS)
    assert housed.names[-4:] == ("hx1", "hy1", "hx2", "hy2")
    assert housed.bearing_rings.tolist() == [[11, 12], [13, 14]]
    assert np.array_equal(housed.bounded_ref, SHELL_DOFS.bounded_ref)  # S-H5 still relative to the shell
    assert XS in housed.lateral
    with pytest.raises(ValueError, match="housings already"):
        with_housings(housed)


def test_housing_modes_are_sqrt_k_over_m() -> None:
    """The linearised housing modes lie at sqrt(k/m)/2pi, raised by the bearing's tangent T: sqrt((k + T)/m)."""
    config = hf_config()
    rotor = build_rotor(config)
    modes = {m.dominant_dof: m.frequency_hz for m in modal_analysis(rotor).modes}
    for b, part in enumerate(housings(config.hf_path)):
        tangent = rotor.equilibrium.tangent
        for axis, name in enumerate((f"hx{b + 1}", f"hy{b + 1}")):
            ring = int(rotor.dofs.bearing_rings[b, axis])
            t = tangent[rotor.dofs.lateral_position(ring), rotor.dofs.lateral_position(ring)]
            expected = math.sqrt((part.stiffness + t) / part.mass) / (2.0 * math.pi)
            assert modes[name] == pytest.approx(expected, rel=2e-3)
            assert modes[name] == pytest.approx(part.frequency_hz, rel=0.01)  # T / k < 2 %


def _damped(t: FloatArray, amp: float, decay: float, freq: float, phase: float) -> FloatArray:
    return amp * np.exp(-decay * t) * np.cos(2.0 * math.pi * freq * t + phase)


@pytest.mark.parametrize("dt", [2.5e-5, 5e-5])
def test_housing_free_vibration_has_the_newmark_period(dt: float) -> None:
    """A kicked housing rings at its linearised mode with average acceleration's period: w_num dt = 2 atan(w dt/2)
    (the period error (w dt)^2/12 to leading order): 1.9 % at 25 us, 7 % at 50 us for the 3 kHz housing of b2."""
    config = hf_config(f"integrator.dt={dt}", "integrator.output_every=1")
    rotor = build_rotor(config)
    ring = int(rotor.dofs.bearing_rings[1, 0])
    f_mode = {m.dominant_dof: m.frequency_hz for m in modal_analysis(rotor).modes}["hx2"]
    generator = LoadGenerator(config, 1, 0.3, random=False)
    first, second = generator.next_block(400), generator.next_block(400)
    kicked, calm = RotorIntegrator(config, rotor), RotorIntegrator(config, rotor)
    kicked.feed(first)
    calm.feed(first)
    kicked.v[ring] += 1e-3  # m/s
    response = kicked.feed(second).q[:, ring] - calm.feed(second).q[:, ring]
    t = np.arange(response.size) * dt
    window = t < 8e-3
    amp0 = 1e-3 / (2.0 * math.pi * f_mode)
    (_, _, freq, _), _ = curve_fit(_damped, t[window], response[window], p0=(amp0, 500.0, f_mode, -math.pi / 2))
    w = 2.0 * math.pi * f_mode
    newmark = 2.0 * math.atan(w * dt / 2.0) / dt / (2.0 * math.pi)
    assert freq == pytest.approx(newmark, rel=2e-3)
    assert abs(freq / f_mode - 1.0) > 0.5 * (w * dt) ** 2 / 12.0  # the period error is there and resolved


def test_hf_off_leaves_the_default_run_bit_identical() -> None:
    """hf_path off with its other keys moved, and sensor.mount_zeta moved with the mount off: the default run."""
    moved = ["hf_path.enabled=false", "hf_path.m_b2=500", "hf_path.f_b1=9000", "hf_path.zeta=0.2",
             "sensor.mount_zeta=0.5", "sensor.mount_hz=0"]
    a, b = run(load_config("fp6"), seed=5, duration=0.1), run(load_config("fp6", moved), seed=5, duration=0.1)
    sa, sb = a.state(), b.state()
    for x, y in ((sa.q, sb.q), (sa.qdd, sb.qdd), (sa.bearing_force, sb.bearing_force)):
        assert np.array_equal(x, y)
    ba, bb = a.sensor_block(), b.sensor_block()
    assert ba is not None and bb is not None and np.array_equal(ba.data, bb.data)
    assert [c.name for c in ba.channels] == [c.name for c in bb.channels]  # the housing points are not there


def test_hf_run_records_the_housing_channels() -> None:
    config = load_config("fp6_hf", ["integrator.warmup=0.05"])
    result = run(config, seed=2, duration=0.1)
    assert result.diverged is None
    block = result.sensor_block()
    assert block is not None and block.sample_rate == 25600.0
    names = [c.name for c in block.channels]
    assert {"housing1.ax", "housing1.ay", "housing2.ax", "housing2.ay", "shell.ax"} <= set(names)
    state = result.state()
    assert state.q.shape[1] == 15 and state.period == pytest.approx(2.5e-5)


def test_step_control_is_refused_with_the_path() -> None:
    with pytest.raises(ConfigError, match=r"kHz housings need a fixed integrator\.dt"):
        load_config("fp6_hf", ["integrator.step_control=period_error"])
