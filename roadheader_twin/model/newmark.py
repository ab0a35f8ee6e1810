"""Newmark-beta, average acceleration (gamma = 1/2, beta = 1/4), with full Newton-Raphson (A-N1).

One compiled kernel advances the 9-DOF rotor over many steps. Per step n -> n+1 (t = (n+1) dt):
  * the pick loads are the float32 factors interpolated linearly in time (A-N2), projected with the pick
    angles w t + phi_h(n), the cage angles ratio (w t + phi_j(n)) and the mesh phase z (w t + phi_2(n)) of the
    previous step (A-N3);
  * Newton on r(q) = M a + C v + K(t) q + F_b(q) - F with a = 4/dt^2 (q - q_n - dt v_n) - a_n and
    v = 2/dt (q - q_n) - v_n; the Jacobian 4/dt^2 M + 2/dt C + K(t) + dF_b/dq is exact (E-M7), so the
    iteration converges quadratically: it stops when max|dq| < tol.
The Jacobian is symmetric positive definite, and its lateral and torsional blocks are uncoupled, so each
block is solved by Gaussian elimination without pivoting. Run with NUMBA_DISABLE_JIT=1 for the same
algorithm as plain Python.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from roadheader_twin.model.bearing import hertz_force, roller_directions
from roadheader_twin.model.equilibrium import LATERAL
from roadheader_twin.model.jit import jit
from roadheader_twin.model.projection import head_load
from roadheader_twin.model.slots import (
    P_DT,
    P_EPSGC,
    P_EPSH,
    P_GAP1,
    P_GAP2,
    P_KC1,
    P_KC2,
    P_KGC,
    P_KH,
    P_MAXDISP,
    P_MAXIT,
    P_MBAR,
    P_OMEGA,
    P_RATIO1,
    P_RATIO2,
    P_TEETH,
    P_TOL,
)

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int64]

# Status codes returned by the kernel.
OK, NOT_FINITE, NO_CONVERGENCE, TOO_LARGE = 0, 1, 2, 3



@jit
def solve_lateral(jac: FloatArray, res: FloatArray, dq: FloatArray) -> None:
    """Solve the lateral block of the Newton system for dq[0, 1, 3, 4, 6, 7].

    jac holds the 2 x 2 node blocks B1 (x1, y1), B2 (x2, y2), Bh (xh, yh, diagonal) and the diagonal
    couplings D12 and D2h in the layout [b1xx, b1xy, b1yy, d12x, d12y, b2xx, b2xy, b2yy, d2hx, d2hy, bhx,
    bhy]. The chain 1 - 2 - h is block tridiagonal: h and 1 are condensed onto node 2, the 2 x 2 system of
    node 2 is solved in closed form and the others follow (exact elimination, no pivoting: SPD).
    """
    det1 = jac[0] * jac[2] - jac[1] * jac[1]
    p = jac[2] / det1
    q = -jac[1] / det1
    s = jac[0] / det1
    dx, dy = jac[3], jac[4]
    hx, hy = jac[8], jac[9]
    s11 = jac[5] - hx * hx / jac[10] - dx * dx * p
    s12 = jac[6] - dx * dy * q
    s22 = jac[7] - hy * hy / jac[11] - dy * dy * s
    r2x = res[3] - hx * res[6] / jac[10] - dx * (p * res[0] + q * res[1])
    r2y = res[4] - hy * res[7] / jac[11] - dy * (q * res[0] + s * res[1])
    det2 = s11 * s22 - s12 * s12
    u2x = (s22 * r2x - s12 * r2y) / det2
    u2y = (s11 * r2y - s12 * r2x) / det2
    e1x = res[0] - dx * u2x
    e1y = res[1] - dy * u2y
    dq[0] = p * e1x + q * e1y
    dq[1] = q * e1x + s * e1y
    dq[3] = u2x
    dq[4] = u2y
    dq[6] = (res[6] - hx * u2x) / jac[10]
    dq[7] = (res[7] - hy * u2y) / jac[11]


@jit
def solve_torsion(
    t11: float, t12: float, t22: float, t23: float, t33: float, res: FloatArray, dq: FloatArray
) -> None:
    """Solve the tridiagonal torsional block (phi1 - phi2 - phih) for dq[2, 5, 8]."""
    u2 = (res[5] - t12 * res[2] / t11 - t23 * res[8] / t33) / (t22 - t12 * t12 / t11 - t23 * t23 / t33)
    dq[5] = u2
    dq[2] = (res[2] - t12 * u2) / t11
    dq[8] = (res[8] - t23 * u2) / t33


@jit
def newmark_advance(
    q: FloatArray,
    v: FloatArray,
    a: FloatArray,
    step0: int,
    n_steps: int,
    steps_per_load: int,
    output_every: int,
    zfac: Float32Array,
    yfac: Float32Array,
    load_first: int,
    mass: FloatArray,
    damping: FloatArray,
    stiffness: FloatArray,
    par: FloatArray,
    beta_cos: FloatArray,
    beta_sin: FloatArray,
    beta0: FloatArray,
    radius: FloatArray,
    roll1_cos: FloatArray,
    roll1_sin: FloatArray,
    roll2_cos: FloatArray,
    roll2_sin: FloatArray,
    out_q: FloatArray,
    out_v: FloatArray,
    out_a: FloatArray,
    out_fb: FloatArray,
    out_load: FloatArray,
    out_iter: npt.NDArray[np.uint8],
    status: IntArray,
) -> int:
    """Advance (q, v, a) in place from step `step0` by n_steps; returns the number of outputs written.

    zfac/yfac[j - load_first] hold the factors of load sample j. Every `output_every` steps the state is
    written to out_*[k] (bearing forces from the last Newton evaluation, |dq| < tol away). status = [code,
    step, dof] is set when a step fails; the state is then left at the last good step.
    """
    dt = par[P_DT]
    tol = par[P_TOL]
    max_iter = int(par[P_MAXIT])
    max_disp = par[P_MAXDISP]
    omega = par[P_OMEGA]
    teeth = par[P_TEETH]
    a0 = 4.0 / (dt * dt)
    a1 = 2.0 / dt
    # Constant part of the Jacobian 4/dt^2 M + 2/dt C + K: K and C couple each DOF only along its chain
    # (x1-x2-xh, y1-y2-yh, phi1-phi2-phih), so three entries per row suffice.
    jac0 = a0 * np.diag(mass) + a1 * damping + stiffness
    chain_k = np.empty((9, 3))
    chain_c = np.empty((9, 3))
    chain_j = np.empty((9, 3), dtype=np.int64)
    for i in range(9):
        base = i % 3
        for k in range(3):
            chain_j[i, k] = base + 3 * k
            chain_k[i, k] = stiffness[i, base + 3 * k]
            chain_c[i, k] = damping[i, base + 3 * k]
    lat = np.empty(12)
    qn = np.empty(9)
    vn = np.empty(9)
    an = np.empty(9)
    res = np.empty(9)
    dq = np.empty(9)
    fext = np.zeros(9)
    bear1 = np.empty(5)
    bear2 = np.empty(5)
    loads = np.empty(4)
    c1_dir = np.empty(roll1_cos.shape[0])
    s1_dir = np.empty(roll1_cos.shape[0])
    c2_dir = np.empty(roll2_cos.shape[0])
    s2_dir = np.empty(roll2_cos.shape[0])
    written = 0
    iter_max_interval = 0
    for s in range(n_steps):
        step = step0 + s + 1
        t = step * dt
        row = step // steps_per_load - load_first
        w = (step % steps_per_load) / steps_per_load
        # A-N3: angles of this step from the previous step's torsional perturbations.
        head_load(omega * t + q[8], zfac, yfac, row, w, beta_cos, beta_sin, beta0, radius, par, loads)
        fext[2] = par[P_MBAR]
        fext[6] = loads[1]
        fext[7] = loads[0]
        fext[8] = -loads[3]
        mesh = math.cos(teeth * (omega * t + q[5]))
        dkgc = par[P_KGC] * par[P_EPSGC] * mesh
        dkh = par[P_KH] * par[P_EPSH] * mesh
        roller_directions(par[P_RATIO1] * (omega * t + q[2]), roll1_cos, roll1_sin, c1_dir, s1_dir)
        roller_directions(par[P_RATIO2] * (omega * t + q[5]), roll2_cos, roll2_sin, c2_dir, s2_dir)
        for i in range(9):
            qn[i] = q[i] + dt * v[i] + 0.5 * dt * dt * a[i]
        converged = False
        it = 0
        while it < max_iter:
            it += 1
            for i in range(9):
                an[i] = a0 * (qn[i] - q[i] - dt * v[i]) - a[i]
                vn[i] = a1 * (qn[i] - q[i]) - v[i]
            for i in range(9):
                acc = mass[i] * an[i] - fext[i]
                for k in range(3):
                    jj = chain_j[i, k]
                    acc += chain_c[i, k] * vn[jj] + chain_k[i, k] * qn[jj]
                res[i] = acc
            # time-varying mesh stiffness (A-S2, A-S3)
            tw = dkgc * (qn[5] - qn[8])
            res[5] += tw
            res[8] -= tw
            if dkh != 0.0:
                for d in range(2):
                    lw = dkh * (qn[3 + d] - qn[6 + d])
                    res[3 + d] += lw
                    res[6 + d] -= lw
            # Hertz bearings on m1 (DOFs 0, 1) and m2 (DOFs 3, 4)
            hertz_force(qn[0], qn[1], c1_dir, s1_dir, par[P_KC1], par[P_GAP1], bear1)
            hertz_force(qn[3], qn[4], c2_dir, s2_dir, par[P_KC2], par[P_GAP2], bear2)
            res[0] += bear1[0]
            res[1] += bear1[1]
            res[3] += bear2[0]
            res[4] += bear2[1]
            for i in range(9):
                res[i] = -res[i]
            lat[0] = jac0[0, 0] + bear1[2]
            lat[1] = bear1[3]
            lat[2] = jac0[1, 1] + bear1[4]
            lat[3] = jac0[0, 3]
            lat[4] = jac0[1, 4]
            lat[5] = jac0[3, 3] + dkh + bear2[2]
            lat[6] = bear2[3]
            lat[7] = jac0[4, 4] + dkh + bear2[4]
            lat[8] = jac0[3, 6] - dkh
            lat[9] = jac0[4, 7] - dkh
            lat[10] = jac0[6, 6] + dkh
            lat[11] = jac0[7, 7] + dkh
            solve_lateral(lat, res, dq)
            solve_torsion(
                jac0[2, 2], jac0[2, 5], jac0[5, 5] + dkgc, jac0[5, 8] - dkgc, jac0[8, 8] + dkgc, res, dq
            )
            largest = 0.0
            for i in range(9):
                qn[i] += dq[i]
                largest = max(largest, abs(dq[i]))
            if not math.isfinite(largest):
                break
            if largest < tol:
                converged = True
                break
        for i in range(9):
            an[i] = a0 * (qn[i] - q[i] - dt * v[i]) - a[i]
            vn[i] = a1 * (qn[i] - q[i]) - v[i]
        bad_dof = -1
        code = OK
        for i in range(9):
            if not (math.isfinite(qn[i]) and math.isfinite(vn[i]) and math.isfinite(an[i])):
                bad_dof = i
                code = NOT_FINITE
                break
        if code == OK and not converged:
            code = NO_CONVERGENCE
            big = 0.0
            for i in range(9):
                if abs(dq[i]) >= big:
                    big = abs(dq[i])
                    bad_dof = i
        if code == OK:
            for i in LATERAL:
                if abs(qn[i]) > max_disp:
                    bad_dof = i
                    code = TOO_LARGE
                    break
        if code != OK:
            status[0] = code
            status[1] = step
            status[2] = bad_dof
            return written
        for i in range(9):
            q[i] = qn[i]
            v[i] = vn[i]
            a[i] = an[i]
        iter_max_interval = max(iter_max_interval, it)
        if step % output_every == 0:
            for i in range(9):
                out_q[written, i] = q[i]
                out_v[written, i] = v[i]
                out_a[written, i] = a[i]
            out_fb[written, 0] = bear1[0]
            out_fb[written, 1] = bear1[1]
            out_fb[written, 2] = bear2[0]
            out_fb[written, 3] = bear2[1]
            for i in range(4):
                out_load[written, i] = loads[i]
            out_iter[written] = min(iter_max_interval, 255)
            iter_max_interval = 0
            written += 1
    return written
