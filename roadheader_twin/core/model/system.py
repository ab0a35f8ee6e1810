"""The equations of motion M q'' + C q' + K(t) q + F_b(q, t) = F(t) for the compiled kernel (eqs 22-31).

One home each: the mesh-modulated stiffness K(t) (A-S2, A-S3), the external force vector F (A-T2, E-M8), the
Newmark rates (A-N1), the Newton residual and Jacobian, the step check and the recorded output. The bearing
force and tangent F_b are bearing.py's; the DOF tables are dofs.py's. The scalars are the named inputs of
kernel_inputs.py (Drive, Mesh); the faults that act on K(t) and F (spline wear, head unbalance; docs/faults.md)
hook in here, reading their FaultInputs fields.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import (
    BEARINGS,
    LOAD_TORQUE_DOF,
    MESH_COUPLINGS,
    MESH_GC,
    MESH_H,
    MESH_PHASE_DOF,
    MOTOR_DOF,
    N_BEARINGS,
    N_MESH_COUPLINGS,
    RA_DOF,
    RB_DOF,
    XH,
    YH,
)
from roadheader_twin.core.model.coupling import add_coupling
from roadheader_twin.core.model.faults import add_unbalance, spline_delta
from roadheader_twin.core.model.jit import jit, jit_inline
from roadheader_twin.core.model.kernel_inputs import Drive, Mesh, SplineWear, Unbalance

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
UIntArray = npt.NDArray[np.uint64]

# Status codes of a step.
OK, NOT_FINITE, NO_CONVERGENCE, TOO_LARGE = 0, 1, 2, 3
N_MESH = 2  # modulations: MESH_GC (k_gc) and MESH_H (k_h)


class Shape(NamedTuple):
    """The shape of the equations: n_dof DOFs, `width` couplings per row of K and C, outer rings on free DOFs
    (the shell, S-H2) or all grounded (MODEL.md). The model's (KernelModel.shape); the default time loop
    compiles MODEL.md's in as constants."""

    n_dof: int
    width: int
    rings_on_shell: bool


@jit
def mesh_factor(mesh: Mesh, wt: float, q: FloatArray) -> float:
    """cos(z (w t + phi_2)) at the nominal head angle wt = w t (rad; Theta(t) when the speed varies, S-O5)
    with the torsion of state q (A-S2, A-N3)."""
    return math.cos(mesh.teeth * (wt + float(q[MESH_PHASE_DOF])))


@jit
def mesh_deltas(mesh: Mesh, modulation: float, out: FloatArray) -> None:
    """Stiffness changes eps k cos(...) of the modulated couplings at modulation = mesh_factor:
    out[MESH_GC] (N*m/rad), out[MESH_H] (N/m)."""
    out[MESH_GC] = mesh.kgc * mesh.eps_gc * modulation  # A-S2
    out[MESH_H] = mesh.kh * mesh.eps_h * modulation  # A-S3 (eps_h = 0 by default)


@jit
def spline_wear_deltas(spline: SplineWear, mesh: Mesh, modulation: float, t: float, out: FloatArray) -> None:
    """out[MESH_GC] of mesh_deltas replaced by the worn k_gc(t) - k_gc from the spline wear's onset (F-S1,
    F-S2); unchanged while the fault is off."""
    out[MESH_GC] = spline_delta(spline, mesh.kgc, mesh.eps_gc, modulation, t, out[MESH_GC])


@jit
def mesh_stiffness(mesh: Mesh, modulation: float) -> float:
    """k_gc(t) = k_gc [1 + eps_gc cos(z (w t + phi_2))] in N*m/rad (A-S2)."""
    return mesh.kgc * (1.0 + mesh.eps_gc * modulation)


def stiffness_at(stiffness: FloatArray, drive: Drive, mesh: Mesh, spline: SplineWear, t: float,
                 q: FloatArray) -> FloatArray:
    """The full K(t) at time t (s) and state q: K with the mesh modulation of A-S2/A-S3 (and a worn spline's,
    F-S1, F-S2)."""
    k = stiffness.copy()
    deltas = np.empty(N_MESH)
    modulation = mesh_factor(mesh, drive.omega * t, q)
    mesh_deltas(mesh, modulation, deltas)
    spline_wear_deltas(spline, mesh, modulation, t, deltas)
    for a, b, kind in MESH_COUPLINGS:
        add_coupling(k, int(a), int(b), float(deltas[kind]))
    return k


@jit
def external_force(mean_torque: float, loads: FloatArray, out: FloatArray) -> None:
    """F of the equations of motion from the head loads [Ra, Rb, Rc, M] (eqs 29-31).

    The motor torque Mbar (N*m) on phi1 (A-T2; its slope c_m is in C), Rb along x_h, Ra along y_h, the load
    torque as -M (E-M8). The other entries of `out` are left as they are (zero).
    """
    out[MOTOR_DOF] = mean_torque
    out[RB_DOF] = loads[1]
    out[RA_DOF] = loads[0]
    out[LOAD_TORQUE_DOF] = -loads[3]


@jit
def add_fault_force(unbalance: Unbalance, omega: float, t: float, head_angle: float, out: FloatArray) -> None:
    """Add the faults' forces to F at time t (s): the head unbalance m e w^2 turning with the head angle
    w t + phi_h (rad) on x_h, y_h (F-U1..F-U3). Nothing while the fault is off."""
    add_unbalance(unbalance, omega, t, head_angle, out, XH, YH)


@jit_inline
def set_mesh_jacobian(
    couplings: IntArray, jac0: FloatArray, deltas: FloatArray, jac_t: FloatArray, jac: FloatArray
) -> None:
    """jac_t = the constant Jacobian jac0 with K(t)'s mesh modulation; the same entries copied into jac."""
    for c in range(N_MESH_COUPLINGS):
        a, b = couplings[c, 0], couplings[c, 1]
        jac_t[a, a] = jac0[a, a]
        jac_t[b, b] = jac0[b, b]
        jac_t[a, b] = jac0[a, b]
        jac_t[b, a] = jac0[b, a]
    for c in range(N_MESH_COUPLINGS):
        a, b = couplings[c, 0], couplings[c, 1]
        delta = deltas[couplings[c, 2]]
        jac_t[a, a] += delta
        jac_t[b, b] += delta
        jac_t[a, b] -= delta
        jac_t[b, a] -= delta
    for c in range(N_MESH_COUPLINGS):
        a, b = couplings[c, 0], couplings[c, 1]
        jac[a, a] = jac_t[a, a]
        jac[b, b] = jac_t[b, b]
        jac[a, b] = jac_t[a, b]
        jac[b, a] = jac_t[b, a]


@jit
def copy_block(src: FloatArray, dst: FloatArray, a: int, b: int) -> None:
    """dst's 2 x 2 block on DOFs (a, b) = src's."""
    dst[a, a] = src[a, a]
    dst[a, b] = src[a, b]
    dst[b, a] = src[b, a]
    dst[b, b] = src[b, b]


@jit_inline
def set_bearing_jacobian(
    bearing_dofs: IntArray,
    bearings: FloatArray,
    jac_t: FloatArray,
    jac: FloatArray,
    bearing_rings: IntArray,
    rings_on_shell: bool = True,
) -> None:
    """jac = jac_t plus each bearing's exact tangent [kxx, kxy, kyy] on its (x, y) DOFs (E-M7).

    With the shell (S-H2) the deflection is spindle minus ring, so the tangent T enters as [[T, -T], [-T, T]]
    on (spindle, ring); rings shared by several bearings sum their T. rings_on_shell False: every ring is
    grounded (known when the kernel is compiled, bearing_rings unread)."""
    for b in range(N_BEARINGS):
        ix = bearing_dofs[b, 0]
        iy = bearing_dofs[b, 1]
        jac[ix, ix] = jac_t[ix, ix] + bearings[b, 2]
        jac[ix, iy] = jac_t[ix, iy] + bearings[b, 3]
        jac[iy, ix] = jac_t[iy, ix] + bearings[b, 3]
        jac[iy, iy] = jac_t[iy, iy] + bearings[b, 4]
    if rings_on_shell and bearing_rings[0, 0] >= 0:  # else every outer ring is grounded (the default model)
        for b in range(N_BEARINGS):  # reset the ring blocks first: rings may be shared
            copy_block(jac_t, jac, bearing_rings[b, 0], bearing_rings[b, 1])
        for b in range(N_BEARINGS):
            ix, iy = bearing_dofs[b, 0], bearing_dofs[b, 1]
            rx, ry = bearing_rings[b, 0], bearing_rings[b, 1]
            kxx, kxy, kyy = bearings[b, 2], bearings[b, 3], bearings[b, 4]
            jac[rx, rx] += kxx
            jac[rx, ry] += kxy
            jac[ry, rx] += kxy
            jac[ry, ry] += kyy
            jac[ix, rx] = jac[rx, ix] = jac_t[ix, rx] - kxx
            jac[ix, ry] = jac[ry, ix] = jac_t[ix, ry] - kxy
            jac[iy, rx] = jac[rx, iy] = jac_t[iy, rx] - kxy
            jac[iy, ry] = jac[ry, iy] = jac_t[iy, ry] - kyy


@jit_inline
def newmark_rates(
    qn: FloatArray,
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    dt: float,
    a0: float,
    a1: float,
    vn: FloatArray,
    an: FloatArray,
    n_dof: int = 0,
) -> None:
    """Average acceleration (A-N1): a = a0 (q_n+1 - q_n - dt v_n) - a_n, v = a1 (q_n+1 - q_n) - v_n.

    a0 = 4/dt^2 and a1 = 2/dt, passed in so that they are computed once; n_dof: the number of DOFs when the
    kernel knows it at compile time (a constant loop bound), 0: len(qn).
    """
    for i in range(n_dof if n_dof > 0 else qn.shape[0]):
        an[i] = a0 * (qn[i] - q[i] - dt * v[i]) - a[i]
        vn[i] = a1 * (qn[i] - q[i]) - v[i]


@jit_inline
def residual(
    mass: FloatArray,
    coupling_dof: UIntArray,
    coupling_k: FloatArray,
    coupling_c: FloatArray,
    bearing_rings: IntArray,
    shape: Shape,
    qn: FloatArray,
    vn: FloatArray,
    an: FloatArray,
    fext: FloatArray,
    deltas: FloatArray,
    bearings: FloatArray,
    out: FloatArray,
) -> None:
    """out = -(M a + C v + K(t) q + F_b - F) at the trial state (qn, vn, an), the right-hand side of the
    Newton step.

    M, C and K as the KernelModel's mass and row-wise couplings, K(t) - K as the mesh deltas, F_b as
    `bearings` (on the spindle, and its reaction on the outer ring bearing_rings[b] where that is a shell DOF,
    S-H2); F as fext. The shape is the model's (or, in the default loop, MODEL.md's compiled in: constant loop
    bounds, no ring test). The arrays come one by one, not grouped in tuples: a tuple's arrays taken out in
    this inlined helper cost reference counts at every Newton iteration of the generic (shell) loop, whose
    loops LLVM cannot unroll (measured ~5 %, docs/BENCHMARKS.md).
    """
    n, width, rings_on_shell = shape
    for i in range(n):
        acc = mass[i] * an[i] - fext[i]
        for k in range(width):
            j = coupling_dof[i, k]
            acc += coupling_c[i, k] * vn[j] + coupling_k[i, k] * qn[j]
        out[i] = acc
    for c in range(N_MESH_COUPLINGS):  # time-varying mesh stiffness (A-S2, A-S3)
        delta = deltas[MESH_COUPLINGS[c, 2]]
        if delta != 0.0:
            a, b = MESH_COUPLINGS[c, 0], MESH_COUPLINGS[c, 1]
            force = delta * (qn[a] - qn[b])
            out[a] += force
            out[b] -= force
    for b in range(N_BEARINGS):  # Hertz bearings (E-M7, A-B2)
        out[BEARINGS[b, 0]] += bearings[b, 0]
        out[BEARINGS[b, 1]] += bearings[b, 1]
        if rings_on_shell and bearing_rings[b, 0] >= 0:  # the outer ring on the shell takes the reaction (S-H2)
            out[bearing_rings[b, 0]] -= bearings[b, 0]
            out[bearing_rings[b, 1]] -= bearings[b, 1]
    for i in range(n):
        out[i] = -out[i]


@jit_inline
def check_step(
    lateral: IntArray,
    qn: FloatArray,
    vn: FloatArray,
    an: FloatArray,
    dq: FloatArray,
    converged: bool,
    max_disp: float,
    lateral_ref: IntArray,
    n_dof: int = 0,
) -> tuple[int, int]:
    """(status code, offending DOF or -1) of a finished step: finite, converged, lateral within max_disp.

    A lateral DOF is measured from its reference DOF lateral_ref[k] (the shell it rides on, S-H5), or from
    the ground where that is -1 (every DOF of the default model). n_dof: as in newmark_rates."""
    # Every scan runs in full (no early exit): inlined into the kernel, a loop left early would leave the
    # reference counts of these arrays to be taken per step (atomic operations, docs/BENCHMARKS.md).
    n = n_dof if n_dof > 0 else qn.shape[0]
    not_finite = -1
    for i in range(n):
        if not_finite < 0 and not (math.isfinite(qn[i]) and math.isfinite(vn[i]) and math.isfinite(an[i])):
            not_finite = i
    big = 0.0
    largest = -1
    for i in range(n):
        if abs(dq[i]) >= big:
            big = abs(dq[i])
            largest = i
    too_large = -1
    for k in range(lateral.shape[0]):
        ref = lateral_ref[k]
        deflection = qn[lateral[k]] if ref < 0 else qn[lateral[k]] - qn[ref]
        if too_large < 0 and abs(deflection) > max_disp:
            too_large = lateral[k]
    if not_finite >= 0:
        return NOT_FINITE, not_finite
    if not converged:
        return NO_CONVERGENCE, largest
    if too_large >= 0:
        return TOO_LARGE, too_large
    return OK, -1


@jit_inline
def record_output(
    out_q: FloatArray,
    out_v: FloatArray,
    out_a: FloatArray,
    out_bearing: FloatArray,
    out_load: FloatArray,
    out_iter: npt.NDArray[np.uint8],
    k: int,
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    bearings: FloatArray,
    loads: FloatArray,
    iterations: int,
) -> None:
    """Row k of the recorded outputs (the fields of kernel_data.Record): state, bearing forces Fx, Fy of each
    bearing, head loads, iterations."""
    for i in range(q.shape[0]):
        out_q[k, i] = q[i]
        out_v[k, i] = v[i]
        out_a[k, i] = a[i]
    for b in range(N_BEARINGS):
        out_bearing[k, 2 * b] = bearings[b, 0]
        out_bearing[k, 2 * b + 1] = bearings[b, 1]
    for i in range(4):
        out_load[k, i] = loads[i]
    out_iter[k] = min(iterations, 255)
