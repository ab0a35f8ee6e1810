"""The twin linearised at its operating point as a sampled state-space model (docs/estimation.md, X-M1..X-M5).

M q'' + C q' + K_T q = B_f u, with K_T = K (mean k_gc, k_h; A-S2, A-S3 averaged out) plus each bearing's
cage-averaged tangent at the mean-load equilibrium (A-D1, as model/modes.py), and u = the deviation of the head
loads from their mean: [Rb on x_h (N), Ra on y_h (N), M (N*m, entering as -M on phi_h, E-M8)] (X-M1).

The rigid rotation of the torsional chain (K r = 0; only the motor damper c_m holds it) moves no spring, so it is
taken out of the state (X-M2): z = the DOFs without phi1, each measured from phi1 along r, and the state is
x = [z, q'] (2n - 1 states). Outputs are the sensor points' accelerations y = S q'' = S M^-1 (B_f u - K_T q - C q')
(channels.SensorChannel weights, X-M3). The model is discretised at the sensor rate by the exact zero-order hold
of the continuous system (X-M4): [[A_d, B_d], [0, I]] = expm([[A, B], [0, 0]] dt).

Bearing forces follow from the states (X-M5): F_b = F_b0 + T_b (q_spindle - q_ring), with F_b0 the bearing's
cage-averaged force at the equilibrium and T_b its cage-averaged tangent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import scipy.linalg

from roadheader_twin.core.channels import SensorChannel
from roadheader_twin.core.dofs import BEARINGS, LOAD_TORQUE_DOF, PHI1, RA_DOF, RB_DOF, DofSet
from roadheader_twin.core.model.bearing import Bearing
from roadheader_twin.core.model.equilibrium import BearingPairs, bearing_terms, static_lateral
from roadheader_twin.core.model.rotor import Rotor, lateral_load_vector, mean_head_load

FloatArray = npt.NDArray[np.float64]

INPUT_NAMES = ("Fx", "Fy", "M")  # the force on x_h (R_b), on y_h (R_a), the load torque M
INPUT_UNITS = ("N", "N", "N*m")
CAGE_PHASES = 64  # as model.equilibrium.cage_averaged_tangent (A-D1)


@dataclass(frozen=True)
class BearingPoint:
    """The bearings at the mean-load equilibrium: per bearing the mean force (N) and tangent (N/m), and the
    lateral mean displacement (m) of every lateral DOF (cage-averaged over CAGE_PHASES phases, A-D1)."""

    force: FloatArray = field(repr=False)  # (n_bearings, 2): Fx, Fy on the spindle
    tangent: FloatArray = field(repr=False)  # (n_bearings, 2, 2)
    q_lateral: FloatArray = field(repr=False)  # (n_lateral,)


def bearing_point(k_lat: FloatArray, bearings: tuple[Bearing, ...], load: FloatArray, pairs: BearingPairs,
                  phases: int = CAGE_PHASES) -> BearingPoint:
    """Cage-averaged bearing forces and tangents under `load` (N on the lateral DOFs), the same equilibria as
    cage_averaged_tangent (so the assembled stiffness equals modes.linearised_stiffness)."""
    force = np.zeros((len(bearings), 2))
    tangent = np.zeros((len(bearings), 2, 2))
    q_sum = np.zeros(k_lat.shape[0])
    for p in range(phases):
        angles = tuple(2.0 * np.pi * p / (phases * bearing.n_rollers) for bearing in bearings)
        q = static_lateral(k_lat, bearings, angles, load, pairs=pairs)
        q_sum += q
        for b, (bearing, angle, pair) in enumerate(zip(bearings, angles, pairs, strict=True)):
            f, t = bearing_terms((bearing,), (angle,), q, (pair,))
            ix, iy = pair[0], pair[1]
            force[b] += f[ix], f[iy]
            tangent[b] += t[np.ix_((ix, iy), (ix, iy))]
    return BearingPoint(force / phases, tangent / phases, q_sum / phases)


@dataclass(frozen=True)
class LinearModel:
    """The sampled linear model of one configuration (X-M1..X-M5); the state x = [z, q'] of 2n - 1 entries."""

    dofs: DofSet
    dt: float  # s, the sample interval
    mass: FloatArray = field(repr=False)  # (n,) diagonal of M
    stiffness: FloatArray = field(repr=False)  # (n, n) K_T, bearings at their tangent
    damping: FloatArray = field(repr=False)  # (n, n) C
    input_matrix: FloatArray = field(repr=False)  # (n, 3) B_f
    reduce: FloatArray = field(repr=False)  # (n - 1, n) P: z = P q (the rigid rotation removed)
    expand: FloatArray = field(repr=False)  # (n, n - 1) T: q = T z + r phi1
    a_c: FloatArray = field(repr=False)  # continuous A (2n - 1, 2n - 1)
    b_c: FloatArray = field(repr=False)  # continuous B (2n - 1, 3)
    a_d: FloatArray = field(repr=False)  # ZOH A_d
    b_d: FloatArray = field(repr=False)  # ZOH B_d
    channels: tuple[SensorChannel, ...]
    c: FloatArray = field(repr=False)  # (n_out, 2n - 1) output matrix
    d: FloatArray = field(repr=False)  # (n_out, 3) feed-through
    mean_load: FloatArray = field(repr=False)  # (3,) mean Fx (N), Fy (N), M (N*m)
    bearings: BearingPoint
    bearing_map: FloatArray = field(repr=False)  # (2 n_bearings, 2n - 1): dF_b = bearing_map x

    @property
    def n_states(self) -> int:
        """Number of states 2n - 1."""
        return int(self.a_c.shape[0])

    @property
    def channel_names(self) -> tuple[str, ...]:
        """The measured channels, in output order."""
        return tuple(c.name for c in self.channels)

    def mean_bearing_force(self) -> FloatArray:
        """(4,) Fx1, Fy1, Fx2, Fy2 at the equilibrium in N (the layout of timeseries.npz bearing_force)."""
        return np.asarray(self.bearings.force.reshape(-1), dtype=np.float64)

    def mean_load_arm(self) -> float:
        """|M| / |(Fx, Fy)| of the mean load in m: compares a torque with a force (observability)."""
        return float(abs(self.mean_load[2]) / max(math.hypot(self.mean_load[0], self.mean_load[1]), 1e-300))

    def displacement(self, x: FloatArray) -> FloatArray:
        """q (m, rad) of states x (..., 2n - 1), the rigid rotation set to 0."""
        n1 = self.expand.shape[1]
        return np.asarray(x[..., :n1] @ self.expand.T, dtype=np.float64)


def rigid_rotation(stiffness: FloatArray) -> FloatArray:
    """The null vector r of K_T (the free rotation of the drive train), normalised to r[phi1] = 1."""
    null = scipy.linalg.null_space(stiffness, rcond=1e-9)
    if null.shape[1] != 1 or abs(null[PHI1, 0]) < 1e-6:
        raise ValueError(f"the linearised stiffness has {null.shape[1]} rigid modes, expected the one rotation")
    return np.asarray(null[:, 0] / null[PHI1, 0], dtype=np.float64)


def output_rows(channels: tuple[SensorChannel, ...], n: int) -> FloatArray:
    """S (n_out, n): each channel's DOF weights (S-P1)."""
    s = np.zeros((len(channels), n))
    for row, channel in enumerate(channels):
        for dof, weight in zip(channel.dofs, channel.weights, strict=True):
            s[row, dof] += weight
    return s


def zoh(a_c: FloatArray, b_c: FloatArray, dt: float) -> tuple[FloatArray, FloatArray]:
    """Exact zero-order-hold discretisation (X-M4)."""
    n, m = b_c.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a_c
    block[:n, n:] = b_c
    e = scipy.linalg.expm(block * dt)
    return np.asarray(e[:n, :n]), np.asarray(e[:n, n:])


def build_linear_model(rotor: Rotor, channels: tuple[SensorChannel, ...], sample_rate: float) -> LinearModel:
    """The sampled linear model of `rotor` with the accelerations of `channels` as outputs at sample_rate (Hz)."""
    if not (math.isfinite(sample_rate) and sample_rate > 0.0):
        raise ValueError(f"sample rate must be a finite number > 0 Hz, got {sample_rate}")
    dofs = rotor.dofs
    n = dofs.n
    ra, rb, m_mean = mean_head_load(rotor.loads)
    lateral = dofs.lateral
    k_lat = rotor.stiffness[np.ix_(lateral, lateral)]
    pairs = dofs.bearings_lateral()
    point = bearing_point(k_lat, rotor.bearings, lateral_load_vector(ra, rb, dofs), pairs)
    stiffness = rotor.stiffness.copy()
    bearing_map_q = np.zeros((2 * len(rotor.bearings), n))
    for b, ((x, y, _), (rx, ry)) in enumerate(zip(BEARINGS, dofs.bearing_rings, strict=True)):
        t = point.tangent[b]
        spindle = (int(x), int(y))
        ring = (int(rx), int(ry))
        stiffness[np.ix_(spindle, spindle)] += t
        bearing_map_q[2 * b:2 * b + 2, list(spindle)] += t
        if ring[0] >= 0:
            stiffness[np.ix_(ring, ring)] += t
            stiffness[np.ix_(spindle, ring)] -= t
            stiffness[np.ix_(ring, spindle)] -= t
            bearing_map_q[2 * b:2 * b + 2, list(ring)] -= t
    r = rigid_rotation(stiffness)
    keep = [i for i in range(n) if i != PHI1]
    expand = np.eye(n)[:, keep]  # q = T z + r phi1
    reduce = np.eye(n)[keep, :] - np.outer(r[keep], np.eye(n)[PHI1])  # z = P q
    input_matrix = np.zeros((n, 3))
    input_matrix[RB_DOF, 0] = 1.0
    input_matrix[RA_DOF, 1] = 1.0
    input_matrix[LOAD_TORQUE_DOF, 2] = -1.0  # E-M8
    m_inv = 1.0 / rotor.mass
    n1 = n - 1
    a_c = np.zeros((n1 + n, n1 + n))
    a_c[:n1, n1:] = reduce
    a_c[n1:, :n1] = -m_inv[:, None] * (stiffness @ expand)
    a_c[n1:, n1:] = -m_inv[:, None] * rotor.damping
    b_c = np.zeros((n1 + n, 3))
    b_c[n1:, :] = m_inv[:, None] * input_matrix
    dt = 1.0 / sample_rate
    a_d, b_d = zoh(a_c, b_c, dt)
    s = output_rows(channels, n)
    c = s @ a_c[n1:, :]
    d = s @ b_c[n1:, :]
    bearing_map = np.zeros((bearing_map_q.shape[0], n1 + n))
    bearing_map[:, :n1] = bearing_map_q @ expand
    return LinearModel(
        dofs=dofs, dt=dt, mass=rotor.mass.copy(), stiffness=stiffness, damping=rotor.damping.copy(),
        input_matrix=input_matrix, reduce=reduce, expand=expand, a_c=a_c, b_c=b_c, a_d=a_d, b_d=b_d,
        channels=channels, c=c, d=d, mean_load=np.array([rb, ra, m_mean]), bearings=point, bearing_map=bearing_map,
    )


def natural_frequencies(model: LinearModel) -> tuple[FloatArray, FloatArray]:
    """(f_n in Hz, zeta) of the oscillatory modes of the continuous model, ascending (as modes.modal_analysis)."""
    values = scipy.linalg.eigvals(model.a_c)
    scale = float(np.abs(values).max())
    pairs = values[values.imag > 1e-9 * scale]
    order = np.argsort(np.abs(pairs))
    pairs = pairs[order]
    return np.abs(pairs) / (2.0 * math.pi), -pairs.real / np.abs(pairs)
