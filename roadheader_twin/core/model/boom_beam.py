"""A beam model of the cutting arm that gives the modal parameters of shell.boom (S-B1, docs/model.md S-B5).

The arm: an Euler-Bernoulli beam of `length` L (pivot to spline end), uniform mass per length rho A and bending
stiffness EI, a tip mass M_t at the spline end (the gear case; the rotor is not in it, the twin carries it), held
at the pivot by a rotational spring k_theta (N*m/rad: the slew or lift cylinders, k_cyl a^2 with their lever arm
a; inf: clamped). Rayleigh-Ritz with the polynomial basis w(s) = sum_k c_k s^k, s = x / L (k >= 1 with the
spring: k = 1 is the rigid turn about the pivot; k >= 2 clamped), exact integrals:
    M_ab = rho A L / (a + b + 1) + M_t,   K_ab = EI / L^3 a (a-1) b (b-1) / (a + b - 3) + k_theta / L^2 [a = b = 1].
Each mode is normalised to 1 at the spline end; its modal mass there is c^T M c (the m of S-B1). The clamped
frequency converges from above to the root of the closed form (Blevins, Formulas for Natural Frequency and Mode
Shape, 1979, table 8-1, case 3: a cantilever with a tip mass)
    1 + cos l cosh l + (M_t / (rho A L)) l (cos l sinh l - sin l cosh l) = 0,   w = l^2 sqrt(EI / (rho A L^4)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import linalg, optimize

FloatArray = npt.NDArray[np.float64]

RITZ_TERMS = 7


@dataclass(frozen=True)
class Arm:
    """The arm's beam data in SI units (S-B5)."""

    length: float  # m, pivot to spline end
    mass_per_length: float  # kg/m
    bending_stiffness: float  # N*m^2, EI in the plane
    tip_mass: float  # kg at the spline end (without the rotor)
    pivot_stiffness: float = math.inf  # N*m/rad, the cylinders about the pivot; inf: clamped


@dataclass(frozen=True)
class ArmMode:
    """One mode: frequency in Hz, modal mass in kg at the spline end, shape coefficients c_k of s^k."""

    frequency_hz: float
    modal_mass: float
    powers: tuple[int, ...]
    coefficients: tuple[float, ...]

    def shape_at(self, offset: float, length: float) -> float:
        """The shape a point `offset` m back from the spline end (1 at the end)."""
        s = 1.0 - offset / length
        return float(sum(c * s**k for k, c in zip(self.powers, self.coefficients, strict=True)))


def ritz_matrices(arm: Arm, powers: tuple[int, ...]) -> tuple[FloatArray, FloatArray]:
    """M and K of the Rayleigh-Ritz basis s^k, k in powers (the module's formulas)."""
    rho_l = arm.mass_per_length * arm.length
    ei = arm.bending_stiffness / arm.length**3
    n = len(powers)
    mass, stiff = np.empty((n, n)), np.zeros((n, n))
    for i, a in enumerate(powers):
        for j, b in enumerate(powers):
            mass[i, j] = rho_l / (a + b + 1) + arm.tip_mass
            if a >= 2 and b >= 2:
                stiff[i, j] = ei * a * (a - 1) * b * (b - 1) / (a + b - 3)
            if a == b == 1:
                stiff[i, j] = arm.pivot_stiffness / arm.length**2
    return mass, stiff


def arm_modes(arm: Arm, terms: int = RITZ_TERMS) -> list[ArmMode]:
    """The arm's modes, lowest first, each normalised to 1 at the spline end (S-B5)."""
    first = 2 if math.isinf(arm.pivot_stiffness) else 1
    powers = tuple(range(first, first + terms))
    mass, stiff = ritz_matrices(arm, powers)
    omega2, vectors = linalg.eigh(stiff, mass)
    modes = []
    for value, vector in zip(omega2, vectors.T, strict=True):
        c = vector / float(vector.sum())  # the tip displacement is sum c_k
        modes.append(ArmMode(math.sqrt(max(float(value), 0.0)) / (2.0 * math.pi), float(c @ mass @ c), powers,
                             tuple(float(v) for v in c)))
    return modes


def clamped_tip_mass_hz(arm: Arm) -> float:
    """The first frequency in Hz of the clamped cantilever with a tip mass from Blevins' closed form."""
    ratio = arm.tip_mass / (arm.mass_per_length * arm.length)

    def equation(lam: float) -> float:
        return (1.0 + math.cos(lam) * math.cosh(lam)
                + ratio * lam * (math.cos(lam) * math.sinh(lam) - math.sin(lam) * math.cosh(lam)))

    lam = float(optimize.brentq(equation, 1e-3, 1.8751041 + 1e-9))
    return lam**2 * math.sqrt(arm.bending_stiffness / (arm.mass_per_length * arm.length**4)) / (2.0 * math.pi)
