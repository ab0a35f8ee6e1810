"""Linearised modes at the static equilibrium under the mean load.

The bearings enter with their cage-averaged tangent (64 phases, as in A-D1), the mesh with its mean
stiffness k_gc and k_h (A-S2, A-S3 averaged out). The damped eigenproblem of M q'' + C q' + K q = 0 is solved
in first-order form; each complex pair lambda gives f_n = |lambda| / 2 pi and zeta = -Re(lambda) / |lambda|.
Real roots (the motor's overdamped torsional root of A-T2 and the rigid rotation, lambda = 0) are listed apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg

from roadheader_twin.core.model.rotor import Rotor

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Mode:
    """One linearised mode: frequency in Hz, damping ratio, the DOF with most kinetic energy."""

    frequency_hz: float
    damping_ratio: float
    dominant_dof: str

    def to_dict(self) -> dict[str, float | str]:
        """JSON-ready form."""
        return {
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "dominant_dof": self.dominant_dof,
        }


@dataclass(frozen=True)
class ModalResult:
    """Oscillatory modes in ascending frequency, and the real (non-oscillating) roots in 1/s."""

    modes: tuple[Mode, ...]
    real_roots: tuple[float, ...]


def linearised_stiffness(rotor: Rotor) -> FloatArray:
    """K plus the cage-averaged bearing tangent at the mean-load equilibrium."""
    k = rotor.stiffness.copy()
    lateral = rotor.dofs.lateral
    k[np.ix_(lateral, lateral)] += rotor.equilibrium.tangent
    return k


def modal_analysis(rotor: Rotor) -> ModalResult:
    """Natural frequencies, damping ratios and dominant DOFs of the linearised rotor."""
    k = linearised_stiffness(rotor)
    m_inv = 1.0 / rotor.mass
    n = rotor.mass.shape[0]
    state = np.zeros((2 * n, 2 * n))
    state[:n, n:] = np.eye(n)
    state[n:, :n] = -m_inv[:, None] * k
    state[n:, n:] = -m_inv[:, None] * rotor.damping
    values, vectors = scipy.linalg.eig(state)
    modes = []
    real_roots = []
    scale = float(np.abs(values).max())
    for lam, vec in zip(values, vectors.T, strict=True):
        if abs(lam.imag) <= 1e-9 * scale:
            real_roots.append(float(lam.real))
            continue
        if lam.imag < 0.0:
            continue
        magnitude = abs(lam)
        energy = rotor.mass * np.abs(vec[:n]) ** 2
        modes.append(
            Mode(
                frequency_hz=magnitude / (2.0 * math.pi),
                damping_ratio=-lam.real / magnitude,
                dominant_dof=rotor.dofs.names[int(np.argmax(energy))],
            )
        )
    modes.sort(key=lambda mode: mode.frequency_hz)
    return ModalResult(tuple(modes), tuple(sorted(real_roots)))
