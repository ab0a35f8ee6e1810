"""Static equilibrium of the lateral DOFs with the nonlinear Hertz bearings (A-N5, A-D1).

The lateral problem K q + F_b(q) = F is solved by Newton with the exact bearing tangent and a backtracking
line search (the Hertz force has no stiffness inside the clearance, so a plain Newton step from rest is
undefined). The lateral vector is dofs.LATERAL = [x1, y1, x2, y2, xh, yh], with the shell (S-H1) followed by
[xs, ys]; `pairs` (dofs.DofSet.bearings_lateral) places each bearing and its outer ring in it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import ROTOR_DOFS
from roadheader_twin.core.model.bearing import Bearing, bearing_force
from roadheader_twin.core.model.coupling import add_coupling
from roadheader_twin.errors import TwinError

FloatArray = npt.NDArray[np.float64]
BearingPairs = tuple[tuple[int, int, int, int], ...]  # (x, y, ring x, ring y) per bearing; ring -1: ground

ROTOR_PAIRS: BearingPairs = ROTOR_DOFS.bearings_lateral()


class EquilibriumError(TwinError):
    """The static equilibrium (A-N5, A-D1) cannot be found: the message says what failed (exit code 2)."""

    exit_code = 2


def bearing_terms(
    bearings: tuple[Bearing, ...],
    cage_angles: tuple[float, ...],
    q_lat: FloatArray,
    pairs: BearingPairs = ROTOR_PAIRS,
) -> tuple[FloatArray, FloatArray]:
    """Bearing forces (n_lat,) and tangent (n_lat, n_lat) on the lateral DOFs at q_lat (m).

    The deflection is spindle minus outer ring where the ring is a DOF (S-H2); the ring takes -F."""
    n_lat = q_lat.shape[0]
    force = np.zeros(n_lat)
    tangent = np.zeros((n_lat, n_lat))
    for bearing, angle, (ix, iy, rx, ry) in zip(bearings, cage_angles, pairs, strict=True):
        x = float(q_lat[ix]) - (float(q_lat[rx]) if rx >= 0 else 0.0)
        y = float(q_lat[iy]) - (float(q_lat[ry]) if ry >= 0 else 0.0)
        fx, fy, kxx, kxy, kyy = bearing_force(bearing, x, y, angle)
        force[ix] += fx
        force[iy] += fy
        if rx >= 0:
            force[rx] -= fx
            force[ry] -= fy
        add_coupling(tangent, (ix, iy), (rx, ry), np.array([[kxx, kxy], [kxy, kyy]]))
    return force, tangent


def _newton_step(jacobian: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve for the Newton step; the minimum-norm step where the shaft floats inside the clearance."""
    if not (np.all(np.isfinite(jacobian)) and np.all(np.isfinite(rhs))):
        raise EquilibriumError("static equilibrium (A-N5): the lateral system became NaN or infinite")
    try:
        return np.asarray(np.linalg.solve(jacobian, rhs), dtype=np.float64)
    except np.linalg.LinAlgError:
        pass
    try:
        return np.asarray(np.linalg.lstsq(jacobian, rhs, rcond=None)[0], dtype=np.float64)
    except np.linalg.LinAlgError as exc:
        raise EquilibriumError(f"static equilibrium (A-N5): the lateral system cannot be solved ({exc})") from None


def static_lateral(
    k_lat: FloatArray,
    bearings: tuple[Bearing, ...],
    cage_angles: tuple[float, ...],
    load: FloatArray,
    tol: float = 1e-14,
    max_iter: int = 200,
    pairs: BearingPairs = ROTOR_PAIRS,
) -> FloatArray:
    """q_lat (m) with k_lat q + F_b(q) = load (N); Newton with backtracking."""
    guess_stiffness = np.zeros_like(k_lat)  # a stiff spring at each bearing for the first guess
    for ix, iy, rx, ry in pairs:
        for a, r in ((ix, rx), (iy, ry)):
            add_coupling(guess_stiffness, a, r, 1e9)
    q = _newton_step(k_lat + guess_stiffness, load)
    scale = max(float(np.abs(load).max()), 1.0)
    for _ in range(max_iter):
        force, tangent = bearing_terms(bearings, cage_angles, q, pairs)
        residual = k_lat @ q + force - load
        norm = float(np.abs(residual).max())
        step = _newton_step(k_lat + tangent, -residual)
        # tol in m, or 1e-12 of the largest deflection: the boom's cm-deflection on stiff housings (S-B1 with
        # S-HF1) has a round-off floor of its Newton step above 1e-14 m; the rotor's and the shell's (<= 5 mm) do not
        if float(np.abs(step).max()) < max(tol, 1e-12 * float(np.abs(q).max())):
            return q + step
        lam = 1.0
        while lam > 1e-6:
            trial = q + lam * step
            f_trial, _ = bearing_terms(bearings, cage_angles, trial, pairs)
            if float(np.abs(k_lat @ trial + f_trial - load).max()) < norm or norm < 1e-9 * scale:
                break
            lam *= 0.5
        q = q + lam * step
    raise EquilibriumError(
        f"static equilibrium (A-N5) not found: Newton did not converge in {max_iter} iterations "
        f"(residual {norm:.3g} N under a load of {scale:.3g} N)"
    )


def cage_averaged(
    k_lat: FloatArray,
    bearings: tuple[Bearing, ...],
    load: FloatArray,
    phases: int = 64,
    pairs: BearingPairs = ROTOR_PAIRS,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Mean lateral displacement (m), bearing tangent (N/m) and bearing forces F_b (N: +F on a journal, -F on
    its outer ring) over `phases` cage phases of one roller pitch (A-D1).

    At each phase the equilibrium under `load` is solved and the bearings' tangent and forces taken there.
    """
    q_sum = np.zeros(k_lat.shape[0])
    k_sum = np.zeros_like(k_lat)
    f_sum = np.zeros(k_lat.shape[0])
    for p in range(phases):
        angles = tuple(2.0 * np.pi * p / (phases * bearing.n_rollers) for bearing in bearings)
        q = static_lateral(k_lat, bearings, angles, load, pairs=pairs)
        force, tangent = bearing_terms(bearings, angles, q, pairs)
        q_sum += q
        k_sum += tangent
        f_sum += force
    return q_sum / phases, k_sum / phases, f_sum / phases


def cage_averaged_tangent(
    k_lat: FloatArray,
    bearings: tuple[Bearing, ...],
    load: FloatArray,
    phases: int = 64,
    pairs: BearingPairs = ROTOR_PAIRS,
) -> tuple[FloatArray, FloatArray]:
    """Mean lateral displacement and bearing tangent over `phases` cage phases (cage_averaged, A-D1)."""
    q, tangent, _ = cage_averaged(k_lat, bearings, load, phases, pairs)
    return q, tangent
