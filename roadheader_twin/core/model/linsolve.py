"""The linear solve of the Newton step (A-N1): the one home of J dq = r.

The Jacobian 4/dt^2 M + 2/dt C + K(t) + dF_b/dq of the 9-DOF rotor is symmetric positive definite and its
lateral and torsional blocks are uncoupled, each a chain 1 - 2 - h (block tridiagonal), so both are solved by
exact elimination without pivoting. The model on the cantilever shell (S-H1, 11 DOFs: the bearings couple the
spindle to the shell) is solved by a small dense Cholesky factorisation of the same SPD `jac` instead.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import N_DOF, PHI1, PHI2, PHIH, X1, X2, XH, Y1, Y2, YH
from roadheader_twin.core.model.jit import jit, jit_inline

FloatArray = npt.NDArray[np.float64]


@jit_inline
def solve_lateral(jac: FloatArray, res: FloatArray, dq: FloatArray) -> None:
    """dq of the lateral DOFs x1, y1, x2, y2, xh, yh.

    Node blocks B1 (x1, y1), B2 (x2, y2) and Bh (xh, yh, diagonal) with the diagonal couplings D12 and D2h:
    h and 1 are condensed onto node 2, whose 2 x 2 system is solved in closed form, and the others follow.
    """
    det1 = jac[X1, X1] * jac[Y1, Y1] - jac[X1, Y1] * jac[X1, Y1]
    p = jac[Y1, Y1] / det1
    q = -jac[X1, Y1] / det1
    s = jac[X1, X1] / det1
    dx, dy = jac[X1, X2], jac[Y1, Y2]
    hx, hy = jac[X2, XH], jac[Y2, YH]
    s11 = jac[X2, X2] - hx * hx / jac[XH, XH] - dx * dx * p
    s12 = jac[X2, Y2] - dx * dy * q
    s22 = jac[Y2, Y2] - hy * hy / jac[YH, YH] - dy * dy * s
    r2x = res[X2] - hx * res[XH] / jac[XH, XH] - dx * (p * res[X1] + q * res[Y1])
    r2y = res[Y2] - hy * res[YH] / jac[YH, YH] - dy * (q * res[X1] + s * res[Y1])
    det2 = s11 * s22 - s12 * s12
    u2x = (s22 * r2x - s12 * r2y) / det2
    u2y = (s11 * r2y - s12 * r2x) / det2
    e1x = res[X1] - dx * u2x
    e1y = res[Y1] - dy * u2y
    dq[X1] = p * e1x + q * e1y
    dq[Y1] = q * e1x + s * e1y
    dq[X2] = u2x
    dq[Y2] = u2y
    dq[XH] = (res[XH] - hx * u2x) / jac[XH, XH]
    dq[YH] = (res[YH] - hy * u2y) / jac[YH, YH]


@jit_inline
def solve_torsion(jac: FloatArray, res: FloatArray, dq: FloatArray) -> None:
    """dq of the tridiagonal torsional chain phi1 - phi2 - phih."""
    t11, t12, t22, t23, t33 = jac[PHI1, PHI1], jac[PHI1, PHI2], jac[PHI2, PHI2], jac[PHI2, PHIH], jac[PHIH, PHIH]
    u2 = (res[PHI2] - t12 * res[PHI1] / t11 - t23 * res[PHIH] / t33) / (t22 - t12 * t12 / t11 - t23 * t23 / t33)
    dq[PHI2] = u2
    dq[PHI1] = (res[PHI1] - t12 * u2) / t11
    dq[PHIH] = (res[PHIH] - t23 * u2) / t33


@jit
def solve_dense_spd(jac: FloatArray, res: FloatArray, dq: FloatArray) -> None:
    """dq = jac^-1 res by Cholesky jac = L L^T (jac symmetric positive definite, any size; jac untouched)."""
    n = jac.shape[0]
    low = np.zeros((n, n))
    for j in range(n):
        diag = jac[j, j]
        for k in range(j):
            diag -= low[j, k] * low[j, k]
        low[j, j] = math.sqrt(diag)  # NaN if jac is not positive definite: the step check reports it
        for i in range(j + 1, n):
            acc = jac[i, j]
            for k in range(j):
                acc -= low[i, k] * low[j, k]
            low[i, j] = acc / low[j, j]
    for i in range(n):  # L y = res
        acc = res[i]
        for k in range(i):
            acc -= low[i, k] * dq[k]
        dq[i] = acc / low[i, i]
    for i in range(n - 1, -1, -1):  # L^T dq = y
        acc = dq[i]
        for k in range(i + 1, n):
            acc -= low[k, i] * dq[k]
        dq[i] = acc / low[i, i]


@jit
def newton_solve(jac: FloatArray, res: FloatArray, dq: FloatArray) -> None:
    """dq = jac^-1 res for the Newton step: chain elimination for the 9-DOF rotor, dense Cholesky otherwise."""
    if jac.shape[0] == N_DOF:
        solve_lateral(jac, res, dq)
        solve_torsion(jac, res, dq)
    else:
        solve_dense_spd(jac, res, dq)
