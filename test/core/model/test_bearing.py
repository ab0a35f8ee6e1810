"""Rolling-bearing Hertz forces, eqs 13-21 (E-M1, E-M7): force law, clearance, and the exact tangent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.bearing import bearing_force, make_bearing


@pytest.fixture(scope="module")
def bearings():
    config = load_config("fp6")
    return make_bearing(config.bearings.b1, 1.0), make_bearing(config.bearings.b2, 1.0)


def test_cage_ratio_and_roller_pass_frequencies_match_a_b1(bearings) -> None:
    b1, b2 = bearings
    assert b1.cage_ratio == pytest.approx(0.4429, abs=5e-5)
    assert b2.cage_ratio == pytest.approx(0.455, abs=5e-5)
    f_r = 55.0 / 60.0
    assert b1.varying_compliance_hz(f_r) == pytest.approx(9.74, abs=0.01)
    assert b2.varying_compliance_hz(f_r) == pytest.approx(12.93, abs=0.01)


def test_no_force_inside_the_clearance(bearings) -> None:
    for bearing in bearings:
        for angle in np.linspace(0, 2 * math.pi, 13):
            r = 0.999 * bearing.clearance
            out = bearing_force(bearing, r * math.cos(angle), r * math.sin(angle), 0.3)
            assert np.all(out == 0.0)


def test_force_is_the_vector_sum_of_hertz_contacts(bearings) -> None:
    """Eqs 17-20 with the projection inside the sum (E-M1), evaluated literally roller by roller."""
    bearing = bearings[1]
    x, y, cage = 1.3e-4, -4.1e-4, 0.77
    fx = fy = 0.0
    for i in range(bearing.n_rollers):
        alpha = cage + 2 * math.pi * i / bearing.n_rollers  # eq 16
        delta = x * math.cos(alpha) + y * math.sin(alpha) - bearing.clearance  # eq 17
        force = bearing.kc * delta**1.5 if delta > 0 else 0.0  # eq 18
        fx += force * math.cos(alpha)
        fy += force * math.sin(alpha)
    out = bearing_force(bearing, x, y, cage)
    assert out[0] == pytest.approx(fx, rel=1e-12)
    assert out[1] == pytest.approx(fy, rel=1e-12)
    # a displacement pushes the shaft into the rollers: the support force points the same way (restoring)
    assert out[0] * x > 0 and out[1] * y > 0


@pytest.mark.parametrize("seed", range(6))
def test_tangent_matches_finite_differences(bearings, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for bearing in bearings:
        radius = rng.uniform(2.0, 40.0) * bearing.clearance
        angle = rng.uniform(0, 2 * math.pi)
        x, y, cage = radius * math.cos(angle), radius * math.sin(angle), rng.uniform(0, 2 * math.pi)
        out = bearing_force(bearing, x, y, cage)
        h = 1e-9  # m: truncation ~ h^2 F''' and round-off ~ eps F / h are both below 1e-6 relative
        fd = np.empty((2, 2))
        for j, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
            plus = bearing_force(bearing, x + dx, y + dy, cage)
            minus = bearing_force(bearing, x - dx, y - dy, cage)
            fd[:, j] = (plus[:2] - minus[:2]) / (2 * h)
        tangent = np.array([[out[2], out[3]], [out[3], out[4]]])
        scale = np.abs(tangent).max()
        assert np.abs(fd - tangent).max() <= 1e-5 * scale
        assert np.allclose(fd, fd.T, rtol=0, atol=1e-5 * scale)  # the support force has a potential


def test_static_deflections_are_those_of_a_b3() -> None:
    """With Table 1's k_c the static radial deflections are 0.50-0.56 mm (fp6) and 0.83-0.96 mm (fp10)."""
    from roadheader_twin.core.model.rotor import build_rotor

    for condition, low, high in (("fp6", 0.50e-3, 0.56e-3), ("fp10", 0.83e-3, 0.96e-3)):
        q = build_rotor(load_config(condition)).equilibrium.q_lat  # the rotor's one mean-load solve
        radial = [math.hypot(q[0], q[1]), math.hypot(q[2], q[3])]
        assert all(low - 0.01e-3 <= r <= high + 0.01e-3 for r in radial), (condition, radial)
