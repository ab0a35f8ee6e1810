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
from roadheader_twin.model.jit import jit

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int64]

# Slots of the scalar parameter vector `par`.
P_DT, P_TOL, P_MAXIT, P_MAXDISP, P_OMEGA, P_MBAR = 0, 1, 2, 3, 4, 5
P_KGC, P_EPSGC, P_KH, P_EPSH, P_TEETH = 6, 7, 8, 9, 10
P_KC1, P_GAP1, P_RATIO1, P_KC2, P_GAP2, P_RATIO2 = 11, 12, 13, 14, 15, 16
P_ZREF, P_KY, P_HMAX, P_ARC0, P_ARCW, P_C1, P_C2, P_C3, P_SCM = 17, 18, 19, 20, 21, 22, 23, 24, 25
N_PAR = 26

# Status codes returned by the kernel.
OK, NOT_FINITE, NO_CONVERGENCE, TOO_LARGE = 0, 1, 2, 3

LATERAL_IDX = np.array([0, 1, 3, 4, 6, 7], dtype=np.int64)
TORSION_IDX = np.array([2, 5, 8], dtype=np.int64)


@jit
def solve_spd(work: FloatArray, n: int) -> None:
    """Solve the augmented n x (n+1) system in `work` in place by Gaussian elimination without pivoting
    (the matrix is symmetric positive definite); the solution overwrites column n."""
    for k in range(n):
        pivot = work[k, k]
        for i in range(k + 1, n):
            factor = work[i, k] / pivot
            if factor != 0.0:
                for j in range(k + 1, n + 1):
                    work[i, j] -= factor * work[k, j]
    for i in range(n - 1, -1, -1):
        acc = work[i, n]
        for j in range(i + 1, n):
            acc -= work[i, j] * work[j, n]
        work[i, n] = acc / work[i, i]


@jit
def head_load(
    theta: float,
    zf: FloatArray,
    yf: FloatArray,
    beta_cos: FloatArray,
    beta_sin: FloatArray,
    beta0: FloatArray,
    radius: FloatArray,
    par: FloatArray,
    out: FloatArray,
) -> int:
    """Ra, Rb, Rc (N), M (N*m) into out[0:4] at head angle theta = w t + phi_h; returns the engaged count.

    Same projection as loads.head_loads (E-L5, A-L2, A-G5, A-G6, eq 8, eq 12), one time instant.
    """
    ct = math.cos(theta)
    st = math.sin(theta)
    two_pi = 2.0 * math.pi
    arc0 = par[P_ARC0]
    arcw = par[P_ARCW]
    zref = par[P_ZREF]
    ky = par[P_KY]
    hmax_cm = par[P_HMAX] * 100.0
    c1 = par[P_C1]
    c2 = par[P_C2]
    c3 = par[P_C3]
    s_cm = par[P_SCM]
    ra = 0.0
    rb = 0.0
    rc = 0.0
    m = 0.0
    count = 0
    for i in range(beta0.shape[0]):
        rel = beta0[i] + theta - arc0
        rel -= two_pi * math.floor(rel / two_pi)
        if rel <= arcw:
            cb = beta_cos[i] * ct - beta_sin[i] * st
            sb = beta_sin[i] * ct + beta_cos[i] * st
            zbar = zref * cb
            z = zbar * zf[i]
            y = ky * zbar * yf[i]
            rb += z * sb - y * cb
            ra += -z * cb - y * sb
            h = hmax_cm * cb
            rc += z * (c1 / (c2 + h) + c3) * h / s_cm
            m += z * radius[i]
            count += 1
    out[0] = ra
    out[1] = rb
    out[2] = rc
    out[3] = m
    return count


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
    written to out_*[k]. status = [code, step, dof] is set when a step fails (the state is left at the
    last good step).
    """
    dt = par[P_DT]
    tol = par[P_TOL]
    max_iter = int(par[P_MAXIT])
    max_disp = par[P_MAXDISP]
    omega = par[P_OMEGA]
    teeth = par[P_TEETH]
    a0 = 4.0 / (dt * dt)
    a1 = 2.0 / dt
    n_picks = beta0.shape[0]
    # The lateral DOFs [x1, y1, x2, y2, xh, yh] and the torsional [phi1, phi2, phih] form uncoupled blocks
    # of the Jacobian; K and C couple each DOF to at most two others (x, y and phi chains).
    jac0 = a0 * np.diag(mass) + a1 * damping + stiffness
    jac_lat = np.empty((6, 6))
    for i in range(6):
        for k in range(6):
            jac_lat[i, k] = jac0[LATERAL_IDX[i], LATERAL_IDX[k]]
    jac_tor = np.empty((3, 3))
    for i in range(3):
        for k in range(3):
            jac_tor[i, k] = jac0[TORSION_IDX[i], TORSION_IDX[k]]
    chain_k = np.empty((9, 3))
    chain_c = np.empty((9, 3))
    chain_j = np.empty((9, 3), dtype=np.int64)
    for i in range(9):
        base = i % 3
        for k in range(3):
            chain_j[i, k] = base + 3 * k
            chain_k[i, k] = stiffness[i, base + 3 * k]
            chain_c[i, k] = damping[i, base + 3 * k]
    qn = np.empty(9)
    vn = np.empty(9)
    an = np.empty(9)
    res = np.empty(9)
    dq = np.empty(9)
    fext = np.zeros(9)
    bear = np.empty(5)
    loads = np.empty(4)
    work_lat = np.empty((6, 7))
    work_tor = np.empty((3, 4))
    zf = np.empty(n_picks)
    yf = np.empty(n_picks)
    c1_dir = np.empty(roll1_cos.shape[0])
    s1_dir = np.empty(roll1_cos.shape[0])
    c2_dir = np.empty(roll2_cos.shape[0])
    s2_dir = np.empty(roll2_cos.shape[0])
    written = 0
    iter_max_interval = 0
    for s in range(n_steps):
        step = step0 + s + 1
        t = step * dt
        j = step // steps_per_load
        w = (step % steps_per_load) / steps_per_load
        row = j - load_first
        for i in range(n_picks):
            zf[i] = zfac[row, i]
            yf[i] = yfac[row, i]
            if w > 0.0:
                zf[i] += w * (zfac[row + 1, i] - zfac[row, i])
                yf[i] += w * (yfac[row + 1, i] - yfac[row, i])
        # A-N3: angles of this step from the previous step's torsional perturbations.
        head_load(omega * t + q[8], zf, yf, beta_cos, beta_sin, beta0, radius, par, loads)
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
            for i in range(6):
                for k in range(6):
                    work_lat[i, k] = jac_lat[i, k]
            for i in range(3):
                for k in range(3):
                    work_tor[i, k] = jac_tor[i, k]
            # time-varying mesh stiffness (A-S2, A-S3)
            tw = dkgc * (qn[5] - qn[8])
            res[5] += tw
            res[8] -= tw
            work_tor[1, 1] += dkgc
            work_tor[2, 2] += dkgc
            work_tor[1, 2] -= dkgc
            work_tor[2, 1] -= dkgc
            if dkh != 0.0:
                for d in range(2):
                    lw = dkh * (qn[3 + d] - qn[6 + d])
                    res[3 + d] += lw
                    res[6 + d] -= lw
                    work_lat[2 + d, 2 + d] += dkh
                    work_lat[4 + d, 4 + d] += dkh
                    work_lat[2 + d, 4 + d] -= dkh
                    work_lat[4 + d, 2 + d] -= dkh
            # Hertz bearings on m1 (DOFs 0, 1) and m2 (DOFs 3, 4)
            hertz_force(qn[0], qn[1], c1_dir, s1_dir, par[P_KC1], par[P_GAP1], bear)
            res[0] += bear[0]
            res[1] += bear[1]
            work_lat[0, 0] += bear[2]
            work_lat[0, 1] += bear[3]
            work_lat[1, 0] += bear[3]
            work_lat[1, 1] += bear[4]
            hertz_force(qn[3], qn[4], c2_dir, s2_dir, par[P_KC2], par[P_GAP2], bear)
            res[3] += bear[0]
            res[4] += bear[1]
            work_lat[2, 2] += bear[2]
            work_lat[2, 3] += bear[3]
            work_lat[3, 2] += bear[3]
            work_lat[3, 3] += bear[4]
            for i in range(6):
                work_lat[i, 6] = -res[LATERAL_IDX[i]]
            for i in range(3):
                work_tor[i, 3] = -res[TORSION_IDX[i]]
            solve_spd(work_lat, 6)
            solve_spd(work_tor, 3)
            for i in range(6):
                dq[LATERAL_IDX[i]] = work_lat[i, 6]
            for i in range(3):
                dq[TORSION_IDX[i]] = work_tor[i, 3]
            largest = 0.0
            for i in range(9):
                qn[i] += dq[i]
                if abs(dq[i]) > largest:
                    largest = abs(dq[i])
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
            for i in LATERAL_IDX:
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
        if it > iter_max_interval:
            iter_max_interval = it
        if step % output_every == 0:
            for i in range(9):
                out_q[written, i] = q[i]
                out_v[written, i] = v[i]
                out_a[written, i] = a[i]
            hertz_force(q[0], q[1], c1_dir, s1_dir, par[P_KC1], par[P_GAP1], bear)
            out_fb[written, 0] = bear[0]
            out_fb[written, 1] = bear[1]
            hertz_force(q[3], q[4], c2_dir, s2_dir, par[P_KC2], par[P_GAP2], bear)
            out_fb[written, 2] = bear[0]
            out_fb[written, 3] = bear[1]
            for i in range(4):
                out_load[written, i] = loads[i]
            out_iter[written] = min(iter_max_interval, 255)
            iter_max_interval = 0
            written += 1
    return written
