"""The bearing housings of the high-frequency path (hf_path.enabled, docs/model.md S-HF1, S-HF2).

Each bearing's outer ring sits in a housing: DOFs hx_j, hy_j of modal mass m_j on the structure under it (the
DOF its ring sat on without the option: ground for MODEL.md's rigid shell, x_s, y_s with the shell S-H1, or
whatever structure a DofSet gives) through a stiffness k_j = m_j (2 pi f_j)^2 and a damper
c_j = 2 zeta sqrt(k_j m_j), the same in x and y. The roller contact forces of eqs 13-21 act between the journal
and its housing (the ring is the housing DOF, dofs.with_housings), so each roller passing a dent strikes the
housing, which rings at f_j: the bearing-housing resonance that envelope analysis demodulates (McFadden &
Smith 1984; Randall & Antoni 2011). This module only extends M, K and C; the kernel runs them as any DofSet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import HfPathConfig
from roadheader_twin.core.dofs import BEARINGS, DofSet
from roadheader_twin.core.model.coupling import add_coupling

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Housing:
    """One bearing's housing: modal mass in kg, stiffness to its support in N/m, damper in N*s/m (S-HF1, S-HF2)."""

    mass: float
    stiffness: float
    damping: float

    @property
    def frequency_hz(self) -> float:
        """sqrt(k/m)/2pi: the housing alone on its support, Hz."""
        return math.sqrt(self.stiffness / self.mass) / (2.0 * math.pi)


def housings(config: HfPathConfig) -> tuple[Housing, ...]:
    """The housings of b1 and b2 from their modal mass, resonance and damping ratio (S-HF1, S-HF2)."""
    out = []
    for mass, freq in ((config.m_b1, config.f_b1), (config.m_b2, config.f_b2)):
        stiffness = mass * (2.0 * math.pi * freq) ** 2
        out.append(Housing(mass, stiffness, 2.0 * config.zeta * math.sqrt(stiffness * mass)))
    return tuple(out)


def _extended(matrix: FloatArray, n: int) -> FloatArray:
    out = np.zeros((n, n))
    k = matrix.shape[0]
    out[:k, :k] = matrix
    return out


def housing_mass_stiffness(
    mass: FloatArray, stiffness: FloatArray, structure: DofSet, housed: DofSet, parts: tuple[Housing, ...]
) -> tuple[FloatArray, FloatArray]:
    """M (diagonal) and K of `structure`'s model extended to `housed` (dofs.with_housings(structure)): each
    housing's mass, and its stiffness to the DOF its ring sat on (ground where that is -1) (S-HF1)."""
    new_mass = np.concatenate([mass, np.zeros(housed.n - structure.n)])
    new_k = _extended(stiffness, housed.n)
    for part, support, ring in zip(parts, structure.bearing_rings, housed.bearing_rings, strict=True):
        for axis in range(2):
            new_mass[ring[axis]] = part.mass
            add_coupling(new_k, int(ring[axis]), int(support[axis]), part.stiffness)
    return new_mass, new_k


def housing_damping(
    damping: FloatArray,
    structure: DofSet,
    housed: DofSet,
    parts: tuple[Housing, ...],
    bearing_damping: tuple[float, float],
) -> FloatArray:
    """C of `structure`'s model, whose bearing dampers c1, c2 (A-D1) act between journal and ring, extended to
    `housed`: those dampers moved onto journal minus housing (the ring is the housing, S-HF1) and each
    housing's damper to its support added (S-HF2)."""
    new_c = _extended(damping, housed.n)
    for (x, y, _), c_bearing, part, support, ring in zip(
        BEARINGS, bearing_damping, parts, structure.bearing_rings, housed.bearing_rings, strict=True
    ):
        for axis, journal in enumerate((int(x), int(y))):
            add_coupling(new_c, journal, int(support[axis]), -c_bearing)
            add_coupling(new_c, journal, int(ring[axis]), c_bearing)
            add_coupling(new_c, int(ring[axis]), int(support[axis]), part.damping)
    return new_c
