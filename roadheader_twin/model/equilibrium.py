"""Static equilibrium of the lateral DOFs with the nonlinear Hertz bearings (A-N5, A-D1).

The lateral problem K q + F_b(q) = F is solved by Newton with the exact bearing tangent and a backtracking
line search (the Hertz force has no stiffness inside the clearance, so a plain Newton step from rest is
undefined). Lateral DOFs are ordered [x1, y1, x2, y2, xh, yh], i.e. indices 0, 1, 3, 4, 6, 7 of eq 22.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from roadheader_twin.model.bearing import Bearing, bearing_force

FloatArray = npt.NDArray[np.float64]

LATERAL = np.array([0, 1, 3, 4, 6, 7])  # x1, y1, x2, y2, xh, yh in the 9-DOF vector
BEARING_DOFS = ((0, 1), (2, 3))  # (x, y) of bearing 1 and 2 in the lateral vector (A-B2)


class EquilibriumError(RuntimeError):
    """The static solve did not converge."""


def bearing_terms(
    bearings: tuple[Bearing, Bearing], cage_angles: tuple[float, float], q_lat: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Bearing forces (6,) and tangent (6, 6) on the lateral DOFs at q_lat."""
    force = np.zeros(6)
    tangent = np.zeros((6, 6))
    for bearing, angle, (ix, iy) in zip(bearings, cage_angles, BEARING_DOFS, strict=True):
        fx, fy, kxx, kxy, kyy = bearing_force(bearing, float(q_lat[ix]), float(q_lat[iy]), angle)
        force[ix], force[iy] = fx, fy
        tangent[ix, ix], tangent[ix, iy], tangent[iy, ix], tangent[iy, iy] = kxx, kxy, kxy, kyy
    return force, tangent


def _newton_step(jacobian: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve for the Newton step; the minimum-norm step where the shaft floats inside the clearance."""
    try:
        return np.asarray(np.linalg.solve(jacobian, rhs), dtype=np.float64)
    except np.linalg.LinAlgError:
        return np.asarray(np.linalg.lstsq(jacobian, rhs, rcond=None)[0], dtype=np.float64)


def static_lateral(
    k_lat: FloatArray,
    bearings: tuple[Bearing, Bearing],
    cage_angles: tuple[float, float],
    load: FloatArray,
    tol: float = 1e-14,
    max_iter: int = 200,
) -> FloatArray:
    """q_lat (m) with k_lat q + F_b(q) = load (N); Newton with backtracking."""
    guess_stiffness = np.diag([1e9, 1e9, 1e9, 1e9, 0.0, 0.0])
    q = np.asarray(np.linalg.solve(k_lat + guess_stiffness, load), dtype=np.float64)
    scale = max(float(np.abs(load).max()), 1.0)
    for _ in range(max_iter):
        force, tangent = bearing_terms(bearings, cage_angles, q)
        residual = k_lat @ q + force - load
        norm = float(np.abs(residual).max())
        step = _newton_step(k_lat + tangent, -residual)
        if float(np.abs(step).max()) < tol:
            return q + step
        lam = 1.0
        while lam > 1e-6:
            trial = q + lam * step
            f_trial, _ = bearing_terms(bearings, cage_angles, trial)
            if float(np.abs(k_lat @ trial + f_trial - load).max()) < norm or norm < 1e-9 * scale:
                break
            lam *= 0.5
        q = q + lam * step
    raise EquilibriumError(f"static equilibrium did not converge in {max_iter} iterations")


def cage_averaged_tangent(
    k_lat: FloatArray,
    bearings: tuple[Bearing, Bearing],
    load: FloatArray,
    phases: int = 64,
) -> tuple[FloatArray, FloatArray]:
    """Mean lateral displacement and bearing tangent over `phases` cage phases of one roller pitch (A-D1).

    At each phase the equilibrium under `load` is solved and the bearings' tangent taken there.
    """
    q_sum = np.zeros(6)
    k_sum = np.zeros((6, 6))
    for p in range(phases):
        angles = (
            2.0 * np.pi * p / (phases * bearings[0].n_rollers),
            2.0 * np.pi * p / (phases * bearings[1].n_rollers),
        )
        q = static_lateral(k_lat, bearings, angles, load)
        _, tangent = bearing_terms(bearings, angles, q)
        q_sum += q
        k_sum += tangent
    return q_sum / phases, k_sum / phases
