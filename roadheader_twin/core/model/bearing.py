"""Rolling-bearing support forces, eqs 13-21 with E-M1, E-M2, E-M7 (A-B1, A-B3).

Roller i of a bearing is at alpha_i = ratio (w t + phi_j) + 2 pi (i - 1)/N_b, ratio = r/(R + r) (eqs 15-16,
E-M2, A-N3). Its contact deflection is delta_i = x cos alpha_i + y sin alpha_i - gamma_0 (eq 17) and its
Hertz force k_c delta_i^(3/2) acts only while delta_i > 0 (eq 18). The support force is the vector sum
(eqs 19-20 with the projection inside the sum, E-M1); its exact tangent has x-y cross terms (E-M7).
Faults (docs/faults.md) give each roller its own gap in eq 17 (faults.roller_gaps: bearing wear F-W*, race
dent F-D*); a healthy gap is exactly gamma_0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import BearingConfig
from roadheader_twin.core.dofs import N_BEARINGS
from roadheader_twin.core.model.faults import roller_gaps
from roadheader_twin.core.model.jit import jit, jit_inline
from roadheader_twin.core.model.kernel_inputs import FaultInputs

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
UIntArray = npt.NDArray[np.uint64]
BearingTable = npt.NDArray[np.void]  # (n_b,) records of kernel_inputs.BEARING_ROW: kc, clearance, cage_ratio
RollerIndex = int | np.uint64  # the kernel's roller ranges are unsigned (KernelModel.roller_start)


@dataclass(frozen=True)
class Bearing:
    """One bearing: Hertz constant kc in N/m^1.5, clearance in m, cage ratio r/(R + r) and roller offsets."""

    kc: float
    clearance: float
    cage_ratio: float
    offset_cos: FloatArray = field(repr=False)
    offset_sin: FloatArray = field(repr=False)

    @property
    def n_rollers(self) -> int:
        """N_b."""
        return int(self.offset_cos.shape[0])

    def varying_compliance_hz(self, f_r: float) -> float:
        """Roller pass frequency N_b * ratio * f_r in Hz (A-B1)."""
        return self.n_rollers * self.cage_ratio * f_r


def make_bearing(cfg: BearingConfig, kc_scale: float) -> Bearing:
    """A Bearing from its configuration; kc_scale multiplies the Hertz constant (A-B3 option)."""
    offsets = 2.0 * math.pi * np.arange(cfg.n_rollers) / cfg.n_rollers  # eq 16
    return Bearing(
        kc=cfg.kc * kc_scale,
        clearance=cfg.clearance,
        cage_ratio=cfg.inner_radius / (cfg.outer_radius + cfg.inner_radius),  # eq 15, E-M2
        offset_cos=np.cos(offsets),
        offset_sin=np.sin(offsets),
    )


@jit
def cage_angle(ratio: float, omega: float, t: float, phi: float) -> float:
    """Cage angle ratio (w t + phi_j) in rad of a bearing whose inner ring turns with phi_j (eq 15, A-N3)."""
    return ratio * (omega * t + phi)


@jit_inline
def roller_directions(
    cage_angle: float,
    offset_cos: FloatArray,
    offset_sin: FloatArray,
    cos_out: FloatArray,
    sin_out: FloatArray,
    start: RollerIndex,
    stop: RollerIndex,
) -> None:
    """cos and sin of the roller angles alpha_i = cage_angle + 2 pi (i - 1)/N_b (eq 16), rollers start:stop.

    The kernel passes start, stop unsigned (KernelModel.roller_start): the loop then indexes the whole arrays
    with no negative-index fix-up and no slice (a view costs its bounds arithmetic at every call)."""
    ca = math.cos(cage_angle)
    sa = math.sin(cage_angle)
    for i in range(start, stop):
        cos_out[i] = ca * offset_cos[i] - sa * offset_sin[i]
        sin_out[i] = sa * offset_cos[i] + ca * offset_sin[i]


@jit
def hertz_force(
    x: float,
    y: float,
    cos_a: FloatArray,
    sin_a: FloatArray,
    start: RollerIndex,
    stop: RollerIndex,
    kc: float,
    gaps: FloatArray,
    out: FloatArray,
    row: int,
    clearance: float = 0.0,
    per_roller: bool = True,
) -> None:
    """Support force and its tangent at centre displacement (x, y) in m: out[row] = [Fx, Fy, kxx, kxy, kyy].

    cos_a, sin_a: roller directions (roller_directions), rollers start:stop of them (unsigned in the kernel, as
    there); gaps: each roller's
    clearance in m (gamma_0 healthy; faults.roller_gaps), or, with per_roller False, `clearance` (m) for every
    roller (the healthy case, the same numbers without the per-roller loads). The gaps depend on angles only,
    so the tangent stays exact. Forces in N, restoring (they enter the equations of motion on the left-hand side);
    stiffness in N/m.
    """
    fx = 0.0
    fy = 0.0
    kxx = 0.0
    kxy = 0.0
    kyy = 0.0
    for i in range(start, stop):
        c = cos_a[i]
        s = sin_a[i]
        delta = x * c + y * s - (gaps[i] if per_roller else clearance)  # eq 17 (F-W*, F-D*: per-roller gap)
        if delta > 0.0:  # Heaviside of eq 18
            root = math.sqrt(delta)
            force = kc * delta * root
            fx += force * c
            fy += force * s
            tangent = 1.5 * kc * root
            kxx += tangent * c * c
            kxy += tangent * c * s
            kyy += tangent * s * s
    out[row, 0] = fx
    out[row, 1] = fy
    out[row, 2] = kxx
    out[row, 3] = kxy
    out[row, 4] = kyy


@jit_inline
def all_roller_directions(
    bearing_dofs: IntArray,
    bearing_table: BearingTable,
    roller_start: UIntArray,
    roller_cos: FloatArray,
    roller_sin: FloatArray,
    wt: float,
    q: FloatArray,
    cos_out: FloatArray,
    sin_out: FloatArray,
) -> None:
    """roller_directions of every bearing (KernelModel's tables) at the nominal head angle wt (rad: w t, or
    Theta(t) when the speed varies, S-O5) and state q (A-N3)."""
    for b in range(N_BEARINGS):
        angle = bearing_table[b]["cage_ratio"] * (wt + q[bearing_dofs[b, 2]])  # eq 15, cage_angle with w t = wt
        roller_directions(angle, roller_cos, roller_sin, cos_out, sin_out, roller_start[b], roller_start[b + 1])


@jit
def healthy_gaps(bearing_table: BearingTable, roller_start: UIntArray, gaps_out: FloatArray) -> None:
    """gaps_out = gamma_0 of each roller's bearing (eq 17, no fault)."""
    for b in range(N_BEARINGS):
        for i in range(roller_start[b], roller_start[b + 1]):
            gaps_out[i] = bearing_table[b]["clearance"]


@jit
def all_roller_gaps(
    bearing_dofs: IntArray,
    bearing_table: BearingTable,
    roller_start: UIntArray,
    faults: FaultInputs,
    wt: float,
    t: float,
    q: FloatArray,
    gaps_out: FloatArray,
) -> None:
    """faults.roller_gaps of every bearing at time t (s), nominal head angle wt (rad, S-O5), angles from
    state q (A-N3); healthy: gamma_0."""
    for b in range(N_BEARINGS):
        spin = wt + q[bearing_dofs[b, 2]]  # inner ring angle w t + phi_j (E-M2)
        cage = bearing_table[b]["cage_ratio"] * spin
        clearance = bearing_table[b]["clearance"]
        roller_gaps(faults, b, clearance, cage, spin, t, roller_start[b], roller_start[b + 1], gaps_out)


@jit_inline
def all_bearing_forces(
    bearing_dofs: IntArray,
    bearing_table: BearingTable,
    roller_start: UIntArray,
    q: FloatArray,
    cos_dir: FloatArray,
    sin_dir: FloatArray,
    gaps: FloatArray,
    out: FloatArray,
    bearing_rings: IntArray,
    rings_on_shell: bool = True,
    per_roller: bool = True,
) -> None:
    """hertz_force of every bearing at state q: out[b] = [Fx, Fy, kxx, kxy, kyy] of bearing b; gaps: each
    roller's clearance (all_roller_gaps), read only if per_roller (else gamma_0 of the bearing table, which
    healthy_gaps puts in `gaps`); bearing_rings[b] = (x, y) DOFs of its outer ring, -1 for ground (S-H2),
    read only if rings_on_shell."""
    for b in range(N_BEARINGS):
        # centre displacement: spindle DOF minus its outer ring's (S-H2), the spindle DOF itself where the
        # ring is fixed to ground (ring -1, MODEL.md's rigid shell)
        x, y = q[bearing_dofs[b, 0]], q[bearing_dofs[b, 1]]
        if rings_on_shell and bearing_rings[b, 0] >= 0:
            x -= q[bearing_rings[b, 0]]
            y -= q[bearing_rings[b, 1]]
        hertz_force(
            x,
            y,
            cos_dir,
            sin_dir,
            roller_start[b],
            roller_start[b + 1],
            bearing_table[b]["kc"],
            gaps,
            out,
            b,
            bearing_table[b]["clearance"],
            per_roller,
        )


def bearing_force(
    bearing: Bearing, x: float, y: float, cage_angle: float, gaps: FloatArray | None = None
) -> FloatArray:
    """[Fx, Fy, kxx, kxy, kyy] of a bearing at (x, y) and cage angle (rad); gaps: each roller's clearance in
    m (default: gamma_0 for all)."""
    n = bearing.n_rollers
    cos_a = np.empty(n)
    sin_a = np.empty(n)
    # the argument types of the kernel's calls (unsigned roller range, every argument given): one compiled
    # hertz_force serves both, one compilation fewer on a cold cache
    start, stop = np.uint64(0), np.uint64(n)
    roller_directions(float(cage_angle), bearing.offset_cos, bearing.offset_sin, cos_a, sin_a, start, stop)
    out = np.empty((1, 5))
    roller_gap = np.full(n, bearing.clearance) if gaps is None else np.asarray(gaps, dtype=np.float64)
    hertz_force(float(x), float(y), cos_a, sin_a, start, stop, float(bearing.kc), roller_gap, out, 0, 0.0, True)
    return np.asarray(out[0], dtype=np.float64)
