"""Newmark average acceleration + Newton (A-N1) on the rotor made exactly linear (see linear_rotor.py).

For a linear system the average-acceleration scheme is the trapezoidal (Cayley) map
z_{n+1} = (I - dt A/2)^-1 (I + dt A/2) z_n of z' = A z: the kernel must reproduce it to round-off, conserve
the energy of an undamped system, keep a single excited mode in its shape with the discrete frequency
2/dt atan(w dt/2), and converge to the exact solution with order 2.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from linear_rotor import exact_response, free_response, lateral_modes, linear_config

CLEARANCE = 2.0e-5  # m, the smaller bearing clearance: below it the system is linear


def random_start(seed: int, amplitude: float = 3e-6) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    q0 = amplitude * rng.uniform(-1, 1, 9) / 2
    v0 = amplitude * 50.0 * rng.uniform(-1, 1, 9)
    mass = linear_config_rotor_mass()
    for chain in ((0, 3, 6), (1, 4, 7), (2, 5, 8)):  # no rigid-body drift out of the clearance
        idx = list(chain)
        v0[idx] -= np.dot(mass[idx], v0[idx]) / mass[idx].sum()
    return q0, v0


def linear_config_rotor_mass() -> np.ndarray:
    return free_response(linear_config(), np.zeros(9), np.zeros(9), 2.5e-4)[3].rotor.mass


def cayley_response(integrator, q0, v0, n_steps: int) -> np.ndarray:
    rotor = integrator.rotor
    n = 9
    a = np.zeros((18, 18))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -rotor.stiffness / rotor.mass[:, None]
    a[n:, n:] = -rotor.damping / rotor.mass[:, None]
    h = integrator.dt
    step = np.linalg.solve(np.eye(18) - h * a / 2, np.eye(18) + h * a / 2)
    z = np.concatenate([q0, v0])
    out = np.empty((n_steps + 1, n))
    for k in range(n_steps + 1):
        out[k] = z[:n]
        z = step @ z
    return out


@pytest.mark.parametrize("damped", [False, True])
def test_kernel_is_the_trapezoidal_map_of_the_linear_system(damped: bool) -> None:
    config = linear_config(damped=damped)
    q0, v0 = random_start(3)
    t, q, _, integrator = free_response(config, q0, v0, 0.1)
    lateral = q[:, [0, 1, 3, 4, 6, 7]]
    assert np.abs(lateral).max() < CLEARANCE  # premise: no roller touches, the system is linear
    reference = cayley_response(integrator, q0, v0, len(t) - 1)
    scale = np.abs(reference).max(axis=0)
    assert np.all(np.abs(q - reference) <= 1e-9 * scale)


def test_energy_of_the_undamped_system_is_conserved() -> None:
    config = linear_config()
    q0, v0 = random_start(5)
    _, q, v, integrator = free_response(config, q0, v0, 0.25)
    assert np.abs(q[:, [0, 1, 3, 4, 6, 7]]).max() < CLEARANCE
    rotor = integrator.rotor
    kinetic = 0.5 * np.einsum("ni,i,ni->n", v, rotor.mass, v)
    potential = 0.5 * np.einsum("ni,ij,nj->n", q, rotor.stiffness, q)
    energy = kinetic + potential
    # Average acceleration conserves the quadratic energy of a linear undamped system exactly; what is left
    # is round-off (1e-16 per step, 10^4 steps).
    assert np.abs(energy - energy[0]).max() <= 1e-10 * energy[0]
    assert potential.max() > 0.1 * energy[0] and kinetic.max() > 0.1 * energy[0]  # energy really exchanges


def test_single_mode_stays_in_its_shape_at_the_discrete_frequency() -> None:
    config = linear_config()
    probe = free_response(config, np.zeros(9), np.zeros(9), 2.5e-4)[3]
    omega, shapes = lateral_modes(probe)
    k = int(np.argmin(np.abs(omega / (2 * math.pi) - 300.0)))  # a flexible mode near 300 Hz
    shape = shapes[:, k] / np.abs(shapes[:, k]).max() * 5e-6
    t, q, _, integrator = free_response(config, shape, np.zeros(9), 0.1)
    modal = q @ (probe.rotor.mass[:, None] * shapes)  # modal coordinates (mass-orthonormal shapes)
    eta = modal[:, k] / modal[0, k]
    others = np.delete(modal, k, axis=1)
    assert np.abs(others).max() <= 1e-9 * np.abs(modal[0, k])
    dt = integrator.dt
    discrete = 2.0 / dt * math.atan(omega[k] * dt / 2.0)
    assert np.abs(eta - np.cos(discrete * t)).max() < 1e-8
    # against the continuous solution the phase lags by (w dt)^2/12 per radian (period elongation)
    phase_bound = omega[k] * t[-1] * (omega[k] * dt) ** 2 / 12.0
    assert np.abs(eta - np.cos(omega[k] * t)).max() <= 1.05 * phase_bound


def test_observed_order_of_convergence_is_two() -> None:
    errors = []
    for dt in ("5e-5", "2.5e-5", "1.25e-5"):
        config = linear_config(f"integrator.dt={dt}")
        probe = free_response(config, np.zeros(9), np.zeros(9), 2.5e-4)[3]
        omega, shapes = lateral_modes(probe)
        flexible = [i for i in range(9) if 50.0 < omega[i] / (2 * math.pi) < 400.0]
        q0 = sum(shapes[:, i] / np.abs(shapes[:, i]).max() for i in flexible) * 2e-6
        t, q, _, integrator = free_response(config, q0, np.zeros(9), 0.05)
        exact = exact_response(integrator, q0, np.zeros(9), t)
        errors.append(np.abs(q[-1] - exact[-1]).max())
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(1.9 < p < 2.1 for p in orders), orders
