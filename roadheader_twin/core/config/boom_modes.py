"""The cantilever arm as a modal model under the bearings' outer rings (option shell.boom, S-B1 to S-B5).

S-B1 modes. Per plane (x: the swing direction, y: up) a rigid mode of the arm turning about its pivot on the
  slew (x) or lift (y) cylinders, shape s = 1 - offset/length, and the arm's first bending mode, shape S-H4's
  psi(s) = s^2 (3 - s)/2. Each mode is given by its frequency f (Hz, the arm alone: without the rotor), its modal
  mass m (kg, referred to the spline end, where every shape is 1) and its damping ratio xi; f = 0 leaves it out.
  The beam model of boom_beam.py (Rayleigh-Ritz) gives such parameters from the arm's mass, length, EI and
  cylinder stiffness.
S-B2 damping. c_i = 2 xi_i sqrt(k_i (m_i + m_rotor)), k_i = m_i (2 pi f_i)^2: S-H3's rule, mode by mode (the
  rotor rides at the spline end, where the shape is 1).
S-B3 realisation. The kernel wants a diagonal mass and the outer rings on one DOF per direction (x_s, y_s), so a
  plane of n modes is realised as n DOFs: the spline end x_s with the mass mu_0 = 1 / sum(1 / m_i) and n - 1
  internal DOFs (mass mu_0 each) with M^(1/2) Q Omega^2 Q^T M^(1/2) as stiffness, Q the Householder reflection
  whose first row is sqrt(mu_0 / m_i). Its modes are exactly the given ones (frequencies, shapes at the spline end
  1 / sqrt(m_i) mass-normalised), whatever the internal masses: the spline end's receptance sum_i 1 / (m_i
  (w_i^2 - w^2)) is the modal model's. One mode per plane is the lumped shell (S-H1): mu_0 = m, k = m w^2.
S-B4 points. A point `offset` m back on the arm reads sum_i shape_i(s) a_i, a_i = the modal coordinate (tip
  units) = (Q^T M^(1/2) q)_i / sqrt(m_i): a weighted sum of the plane's DOFs (resolved_channels.point_terms).
It sits in the configuration layer (numpy and dofs only) because the sensor points need its weights; rotor.py
assembles the model from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import dofs_of, plane_dofs

if TYPE_CHECKING:
    from roadheader_twin.core.config.schema import BoomConfig, TwinConfig

FloatArray = npt.NDArray[np.float64]

RIGID, BENDING = "rigid", "bending"
PLANES = ("x", "y")
# (name, plane, shape): the config keys shell.boom.<name>_hz, <name>_mass, <name>_xi (S-B1)
MODE_TABLE = (("slew", 0, RIGID), ("bend_x", 0, BENDING), ("lift", 1, RIGID), ("bend_y", 1, BENDING))


@dataclass(frozen=True)
class BoomMode:
    """One mode of the arm (S-B1): frequency in Hz without the rotor, modal mass in kg at the spline end."""

    name: str
    plane: int  # 0: x, 1: y
    frequency_hz: float
    modal_mass: float
    xi: float
    shape: str  # RIGID or BENDING

    @property
    def stiffness(self) -> float:
        """Modal stiffness k = m (2 pi f)^2 in N/m at the spline end."""
        return self.modal_mass * (2.0 * math.pi * self.frequency_hz) ** 2

    def shape_at(self, offset: float, length: float) -> float:
        """The mode shape a point `offset` m back from the spline end of a `length` m arm (1 at the end, S-B4)."""
        s = 1.0 - offset / length
        return s if self.shape == RIGID else s * s * (3.0 - s) / 2.0

    def damping(self, rotor_mass: float) -> float:
        """c = 2 xi sqrt(k (m + m_rotor)) in N*s/m (S-B2)."""
        return 2.0 * self.xi * math.sqrt(self.stiffness * (self.modal_mass + rotor_mass))


def boom_modes(boom: BoomConfig) -> tuple[BoomMode, ...]:
    """The modes shell.boom configures (f = 0: left out), x plane first (S-B1)."""
    modes = (
        BoomMode(name, plane, getattr(boom, f"{name}_hz"), getattr(boom, f"{name}_mass"), getattr(boom, f"{name}_xi"),
                 shape)
        for name, plane, shape in MODE_TABLE
    )
    return tuple(m for m in modes if m.frequency_hz > 0.0)


def plane_modes(modes: tuple[BoomMode, ...], plane: int) -> tuple[BoomMode, ...]:
    """The modes of one plane."""
    return tuple(m for m in modes if m.plane == plane)


@dataclass(frozen=True)
class PlaneRealisation:
    """The DOFs of one plane's modes (S-B3): diagonal masses, K, C and the map to the modal coordinates."""

    modes: tuple[BoomMode, ...]
    mass: FloatArray  # (n,) kg: the spline end first
    stiffness: FloatArray  # (n, n) N/m
    damping: FloatArray  # (n, n) N*s/m
    basis: FloatArray  # (n, n) M^(1/2) Q: modal coordinates eta = basis^T q (mass-normalised)

    def point_weights(self, offset: float, length: float) -> FloatArray:
        """w with a point's displacement = w . q_plane (S-B4): basis (shape_i / sqrt(m_i))."""
        shape = np.array([m.shape_at(offset, length) / math.sqrt(m.modal_mass) for m in self.modes])
        return np.asarray(self.basis @ shape, dtype=np.float64)


def householder_first_row(v: FloatArray) -> FloatArray:
    """The symmetric orthogonal Q with Q e_0 = v (v a unit vector): Q's first row and column are v."""
    u = -v.copy()
    u[0] += 1.0
    norm = float(u @ u)
    if norm < 1e-30:
        return np.eye(len(v))
    return np.eye(len(v)) - 2.0 * np.outer(u, u) / norm


def plane_realisation(modes: tuple[BoomMode, ...], rotor_mass: float) -> PlaneRealisation:
    """The n-DOF realisation of one plane's n modes with the spline end first (S-B3), damping after S-B2."""
    inverse = np.array([1.0 / m.modal_mass for m in modes])
    mu0 = 1.0 / float(inverse.sum())
    q = householder_first_row(np.sqrt(mu0 * inverse))
    basis = math.sqrt(mu0) * q  # M^(1/2) Q with every mass mu_0
    omega2 = np.array([(2.0 * math.pi * m.frequency_hz) ** 2 for m in modes])
    modal_c = np.array([m.damping(rotor_mass) / m.modal_mass for m in modes])  # 2 xi w of the mass-normalised mode
    stiffness = basis @ np.diag(omega2) @ basis.T
    damping = basis @ np.diag(modal_c) @ basis.T
    mass = np.full(len(modes), mu0)
    return PlaneRealisation(modes, mass, 0.5 * (stiffness + stiffness.T), 0.5 * (damping + damping.T), basis)


def structure_realisations(config: TwinConfig, rotor_mass: float) -> tuple[PlaneRealisation, PlaneRealisation]:
    """The x and y planes of the boom of `config` (shell.boom.enabled)."""
    modes = boom_modes(config.shell.boom)
    x, y = (plane_realisation(plane_modes(modes, p), rotor_mass) for p in (0, 1))
    return x, y


def structure_point_terms(config: TwinConfig, plane: int, offset: float) -> tuple[tuple[str, float], ...]:
    """The DOF weights of a point on the arm `offset` m back from the spline end, in one plane (S-B4)."""
    dofs = dofs_of(config)
    realisation = structure_realisations(config, 0.0)[plane]
    weights = realisation.point_weights(offset, config.shell.length)
    return tuple((dofs.names[i], float(w)) for i, w in zip(plane_dofs(dofs, plane), weights, strict=True))


def loaded_mode_frequencies(config: TwinConfig) -> dict[str, float]:
    """Each boom mode's frequency in Hz with the rotor's mass m1 + m2 + mh at the spline end (the coupled twin's
    within the bearings' compliance, ~1 %): the k-th lowest of a plane paired with its k-th lowest mode."""
    r = config.rotor
    out: dict[str, float] = {}
    for realisation in structure_realisations(config, r.m1 + r.m2 + r.mh):
        mass = realisation.mass.copy()
        mass[0] += r.m1 + r.m2 + r.mh
        scaled = realisation.stiffness / np.sqrt(np.outer(mass, mass))  # M^-1/2 K M^-1/2
        omega = np.sqrt(np.clip(np.linalg.eigvalsh(0.5 * (scaled + scaled.T)), 0.0, None))
        ordered = sorted(realisation.modes, key=lambda m: m.frequency_hz)
        out.update({m.name: float(w) / (2.0 * math.pi) for m, w in zip(ordered, np.sort(omega), strict=True)})
    return out
