"""A configuration in which the rotor is an exactly linear system, for tests against analytic solutions.

With the cutting power near zero the loads vanish (about 1e-14 N), with eps_gc = 0 the mesh stiffness is
constant, and with lateral amplitudes below the bearing clearances (20 and 30 um) no roller ever touches,
so M q'' + C q' + K q = 0 holds exactly (K: k_b, k_h, k_t, k_gc; C: the connection dampers).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.linalg

from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.model.integrator import RotorIntegrator, concatenate_states
from roadheader_twin.core.model.loads import LoadGenerator

FloatArray = npt.NDArray[np.float64]

LINEAR = [
    "load.P_cut=1e-9",
    "rotor.eps_gc=0",
    "integrator.warmup=0",
    "integrator.output_every=1",
    "integrator.max_displacement=1e-3",
]
UNDAMPED = ["rotor.xi_spindle=0", "rotor.xi_gc=0", "rotor.xi_h=0", "rotor.xi_bearing=0"]


def linear_config(*extra: str, damped: bool = False) -> TwinConfig:
    """The linear test configuration (undamped unless damped=True)."""
    return load_config("fp6", [*LINEAR, *([] if damped else UNDAMPED), *extra])


def free_response(config: TwinConfig, q0: FloatArray, v0: FloatArray, duration: float) -> tuple[
    FloatArray, FloatArray, FloatArray, RotorIntegrator
]:
    """Integrate from (q0, v0) without load; returns t, q, qd (every step) and the integrator."""
    integrator = RotorIntegrator(config)
    generator = LoadGenerator(config, seed=1, duration=duration, random=False)
    first = generator.next_block(1)
    integrator.initial_state(first)
    integrator.started = True
    integrator.q = q0.copy()
    integrator.v = v0.copy()
    internal = integrator.rotor.stiffness @ q0 + integrator.rotor.damping @ v0
    integrator.a = -internal / integrator.rotor.mass
    integrator._append_loads(first)
    blocks = []
    while not generator.finished:
        blocks.append(integrator.feed(generator.next_block(400)))
    state = concatenate_states(blocks, integrator.output_period, 1)
    t = (state.first_index + np.arange(len(state))) * state.period
    return (
        np.concatenate([[0.0], t]),
        np.vstack([q0, state.q]),
        np.vstack([v0, state.qd]),
        integrator,
    )


def exact_response(integrator: RotorIntegrator, q0: FloatArray, v0: FloatArray, t: FloatArray) -> FloatArray:
    """q(t) of M q'' + C q' + K q = 0 from the matrix exponential of the first-order system."""
    rotor = integrator.rotor
    n = rotor.mass.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -rotor.stiffness / rotor.mass[:, None]
    a[n:, n:] = -rotor.damping / rotor.mass[:, None]
    z0 = np.concatenate([q0, v0])
    out = np.empty((t.shape[0], n))
    step = scipy.linalg.expm(a * (t[1] - t[0]))
    z = z0.copy()
    for k in range(t.shape[0]):
        out[k] = z[:n]
        z = step @ z
    return out


def lateral_modes(integrator: RotorIntegrator) -> tuple[FloatArray, FloatArray]:
    """Undamped modes (omega in rad/s, mass-normalised shapes as columns) of the linear rotor."""
    rotor = integrator.rotor
    m_half = np.sqrt(rotor.mass)
    k_tilde = rotor.stiffness / np.outer(m_half, m_half)
    omega2, vectors = np.linalg.eigh(k_tilde)
    shapes = vectors / m_half[:, None]
    return np.sqrt(np.clip(omega2, 0.0, None)), shapes
