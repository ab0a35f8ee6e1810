"""Bounded least squares on the calibration objective: scipy.optimize.least_squares (trf) in [0, 1]^n.

The Jacobian is a forward-difference stencil evaluated as one batch on the sweep engine (n candidates in
parallel), with a step of FD_STEP in normalised coordinates (0.5 % of the range; a factor 1.02 on a 100x log range):
under common random numbers the derivatives stay within ~6 % of each other for steps of 1e-4 to 5e-3, so the
noise is far below the step, while at 2e-2 to 5e-2 the curvature changes them by 5-40 % (benchmarks/bench_calibrate.py
--smoothness, docs/calibration.md). A step that would leave [0, 1] is taken backwards. At the optimum a
central-difference stencil (2n candidates, one batch) gives the Jacobian the uncertainty is computed from.

Multi-start (`starts` > 1) runs the same local fit from further points of a scrambled Sobol' design and keeps
the best: the check for a multimodal objective (docs/calibration.md says what it found).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from roadheader_twin.calibrate.objective import Candidate, Objective
from roadheader_twin.core.channels import FloatArray

FD_STEP = 5e-3
# residual evaluations of least_squares (each accepted step adds one Jacobian batch). 15, not 30: against the
# paper (6 entries, 11 keys, rank 4) trf spent the second half of 30 creeping along the valley of equally good
# fits: chi2 1.74 after 146 evaluations, 1.37 after 315, both inside the acceptance (docs/calibration.md).
MAX_STEPS = 15
FTOL = 1e-4
XTOL = 1e-3
GTOL = 1e-6
START_SEED = 20220083


@dataclass(frozen=True)
class FitResult:
    """Where a fit ended: the best candidate, scipy's status and message, and the local fits it ran."""

    best: Candidate
    status: int
    message: str
    fits: tuple[tuple[str, float, float], ...]  # (start u as text, start chi2, end chi2) per local fit


def stencil(u: FloatArray, step: float, central: bool = False) -> tuple[list[FloatArray], list[float]]:
    """Points of a finite-difference stencil around u and their signed steps (backwards at the upper bound)."""
    points: list[FloatArray] = []
    steps: list[float] = []
    for i in range(len(u)):
        signs = (1.0, -1.0) if central else ((1.0,) if u[i] + step <= 1.0 else (-1.0,))
        for sign in signs:
            h = sign * step
            if not 0.0 <= u[i] + h <= 1.0:  # central: one-sided at a bound
                continue
            point = u.copy()
            point[i] += h
            points.append(point)
            steps.append(h)
    return points, steps


def jacobian(objective: Objective, u: FloatArray, step: float = FD_STEP, central: bool = False,
             raw: bool = False) -> FloatArray:
    """d residual / d u (or, with raw, d ln feature / d u), the stencil run as one batch."""
    center = objective.evaluate([u])[0]
    points, steps = stencil(u, step, central)
    evaluated = objective.evaluate(points)
    columns: dict[int, list[tuple[float, FloatArray]]] = {}
    for point, h, cand in zip(points, steps, evaluated, strict=True):
        i = int(np.flatnonzero(point != u)[0])
        columns.setdefault(i, []).append((h, cand.mean_ln if raw else cand.residuals))
    base = center.mean_ln if raw else center.residuals
    J = np.zeros((len(base), len(u)))
    for i, pairs in columns.items():
        if len(pairs) == 2:
            (h1, f1), (h2, f2) = pairs
            J[:, i] = (f1 - f2) / (h1 - h2)
        else:
            h, f = pairs[0]
            J[:, i] = (f - base) / h
    return J


def local_fit(objective: Objective, u0: FloatArray, max_steps: int = MAX_STEPS) -> tuple[int, str]:
    """One least_squares run from u0; (status, message)."""
    result = least_squares(
        objective.residuals, np.clip(u0, 0.0, 1.0), jac=lambda u: jacobian(objective, np.asarray(u)),
        bounds=(0.0, 1.0), method="trf", x_scale=1.0, ftol=FTOL, xtol=XTOL, gtol=GTOL, max_nfev=max_steps,
    )
    return int(result.status), str(result.message)


def start_points(u0: FloatArray, starts: int) -> list[FloatArray]:
    """u0, then starts - 1 points of a scrambled Sobol' design (fixed generator seed)."""
    points = [u0]
    if starts > 1:
        sobol = qmc.Sobol(len(u0), rng=np.random.default_rng(START_SEED))
        points += [np.asarray(p, dtype=np.float64) for p in sobol.random(starts - 1)]
    return points


def fit(objective: Objective, u0: FloatArray, *, starts: int = 1, max_steps: int = MAX_STEPS) -> FitResult:
    """Fit from u0 (and starts - 1 further points); the best candidate over every evaluation."""
    status, message = 0, ""
    fits = []
    for point in start_points(u0, starts):
        since = objective.evaluations
        first = objective.evaluate([point])[0]
        status, message = local_fit(objective, point, max_steps)
        ended = [c.chi2 for c in objective.history[since:] if c.ok]
        fits.append((" ".join(f"{x:.3f}" for x in point), first.chi2, min(ended, default=float("nan"))))
    best = objective.best()
    if best is None:
        raise RuntimeError("no candidate could be evaluated")
    return FitResult(best, status, message, tuple(fits))
