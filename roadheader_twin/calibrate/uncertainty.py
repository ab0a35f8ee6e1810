"""Parameter uncertainty at the optimum and the identifiability verdict.

With J the Jacobian of the weighted residuals in normalised coordinates (each residual has unit variance by
its weight: seed noise of the twin's mean plus the reference's noise), the covariance of u is
    C = (J^T J)^-1 * max(1, chi^2 / (m - n))        (m residuals, n parameters; no scaling when m <= n)
computed by SVD: directions with singular values below RCOND * s_max carry no information, and a parameter
with any weight on them has an infinite standard error. Scaling by the reduced chi^2 when the fit is worse
than the noise widens the intervals by the misfit instead of pretending it is noise-free.

The entries are not independent: the channels of one record see the same loads, and a record's bands and RMS
share its fluctuations. So the covariance is also estimated from the seeds themselves (a sandwich estimate):
each seed's deviation d_s of its ln features from the seed mean is carried into parameter space by the
least-squares map P = (J^T J)^+ J^T (weighted), and
    C_seeds = cov_s(P d_s) * (1/N + rho),     rho = sigma_ref^2 / s^2 per entry, as the weights assume
(the reference's noise correlated like a twin record of its length). With N - 1 >= n seeds the larger of the
two variances is used for each parameter, and the correlation is that of C_seeds; with fewer seeds C_seeds is
rank-deficient and only C is used.

The 95 % interval is u +- 1.96 sigma_u clipped to [0, 1], carried to the key's unit (asymmetric on a log
scale); the standard error in the unit is |dx/du| sigma_u. A parameter is **not identifiable** when its
standard error is infinite, when its interval spans the whole range [lower, upper], or when it correlates
beyond MAX_CORRELATION (in absolute value) with another fitted parameter. The correlation matrix is that of
the pseudo-inverse (J^T J)^+ (exactly collinear columns show as +-1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roadheader_twin.calibrate.parameters import FitParameter
from roadheader_twin.core.channels import FloatArray

Z95 = 1.959963984540054
RCOND = 1e-8
MAX_CORRELATION = 0.95
NULL_WEIGHT = 1e-10  # a parameter with more than this squared weight on null directions is unbounded


@dataclass(frozen=True)
class Covariance:
    """Covariance in normalised coordinates: finite part, which parameters are unbounded, the correlation."""

    matrix: FloatArray  # (J^T J)^+ scaled
    unbounded: tuple[bool, ...]
    correlation: FloatArray
    scale: float  # the reduced-chi^2 factor applied
    rank: int


def covariance(J: FloatArray, chi2: float) -> Covariance:
    """The covariance of the normalised parameters from the weighted Jacobian J (m x n) and chi^2 at the optimum."""
    m, n = J.shape
    _, s, vt = np.linalg.svd(J, full_matrices=True)
    s_full = np.zeros(n)
    s_full[: len(s)] = s
    keep = s_full > RCOND * (s_full.max() if s_full.size and s_full.max() > 0 else 1.0)
    v = vt.T
    inv = np.zeros(n)
    inv[keep] = 1.0 / s_full[keep] ** 2
    scale = max(1.0, chi2 / (m - n)) if m > n else 1.0
    matrix = (v * inv) @ v.T * scale
    null_weight = np.sum(v[:, ~keep] ** 2, axis=1) if (~keep).any() else np.zeros(n)
    unbounded = tuple(bool(w > NULL_WEIGHT) for w in null_weight)
    diag = np.sqrt(np.maximum(np.diag(matrix), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = matrix / np.outer(diag, diag)
    corr = np.where(np.outer(diag, diag) > 0, corr, np.nan)
    np.fill_diagonal(corr, 1.0)
    return Covariance(matrix, unbounded, np.clip(corr, -1.0, 1.0), scale, int(keep.sum()))


def seed_covariance(J: FloatArray, deviations: FloatArray, reference_ratio: FloatArray, n_seeds: int) -> FloatArray:
    """C_seeds of the module docstring: J weighted (m x n), deviations (N x m) weighted like J's rows,
    reference_ratio (m,) = sigma_ref / s per entry."""
    P = np.linalg.pinv(J, rcond=RCOND)
    single = deviations @ P.T
    with_reference = (deviations * reference_ratio) @ P.T
    c_twin = np.atleast_2d(np.cov(single, rowvar=False, ddof=1))
    c_ref = np.atleast_2d(np.cov(with_reference, rowvar=False, ddof=1))
    return np.asarray(c_twin / n_seeds + c_ref, dtype=np.float64)


def combine(cov: Covariance, seeds_cov: FloatArray, n_seeds: int) -> Covariance:
    """The larger variance of the two estimates per parameter, correlations from the seeds (N - 1 >= n)."""
    n = cov.matrix.shape[0]
    if n_seeds - 1 < n:
        return cov
    sd_a = np.sqrt(np.maximum(np.diag(cov.matrix), 0.0))
    sd_b = np.sqrt(np.maximum(np.diag(seeds_cov), 0.0))
    sd = np.maximum(sd_a, sd_b)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = seeds_cov / np.outer(sd_b, sd_b)
    corr = np.where(np.outer(sd_b, sd_b) > 0, corr, cov.correlation)
    corr = np.clip(corr, -1.0, 1.0)
    np.fill_diagonal(corr, 1.0)
    return Covariance(corr * np.outer(sd, sd), cov.unbounded, corr, cov.scale, cov.rank)


@dataclass(frozen=True)
class ParameterEstimate:
    """One fitted key: value, range, standard error, 95 % interval (unit of the key) and the verdict."""

    key: str
    value: float
    lower: float
    upper: float
    std_error: float  # inf when unbounded
    ci95: tuple[float, float]
    identifiable: bool
    reasons: tuple[str, ...]
    at_bound: bool

    def as_dict(self, unit: str, start: float, scale: str, range_source: str) -> dict[str, object]:
        """calibration.json's entry (std_error None when infinite)."""
        return {
            "value": self.value, "lower": self.lower, "upper": self.upper,
            "std_error": self.std_error if math.isfinite(self.std_error) else None,
            "ci95": list(self.ci95), "identifiable": self.identifiable, "why_not": list(self.reasons),
            "at_bound": self.at_bound, "start": start, "unit": unit, "scale": scale, "range": range_source,
        }


def estimates(parameters: Sequence[FitParameter], u: FloatArray, cov: Covariance,
              max_correlation: float = MAX_CORRELATION) -> list[ParameterEstimate]:
    """Standard errors, intervals and verdicts of every parameter at the optimum u."""
    out = []
    n = len(parameters)
    for i, p in enumerate(parameters):
        reasons = []
        sigma_u = math.inf if cov.unbounded[i] else math.sqrt(max(float(cov.matrix[i, i]), 0.0))
        if math.isfinite(sigma_u):
            lo_u, hi_u = max(0.0, u[i] - Z95 * sigma_u), min(1.0, u[i] + Z95 * sigma_u)
            std = abs(p.dvalue_du(float(u[i]))) * sigma_u
        else:
            lo_u, hi_u, std = 0.0, 1.0, math.inf
            reasons.append("the data do not constrain it (a direction of zero information contains it)")
        ci = (p.from_unit(lo_u), p.from_unit(hi_u))
        if math.isfinite(sigma_u) and lo_u <= 0.0 and hi_u >= 1.0:
            reasons.append("its 95 % interval spans the whole range")
        partners = [parameters[j].key for j in range(n)
                    if j != i and np.isfinite(cov.correlation[i, j]) and abs(cov.correlation[i, j]) > max_correlation]
        if partners:
            reasons.append(f"correlates beyond {max_correlation:g} with {', '.join(partners)}")
        at_bound = bool(u[i] <= 1e-6 or u[i] >= 1.0 - 1e-6)
        out.append(ParameterEstimate(p.key, p.from_unit(float(u[i])), p.lower, p.upper, std, ci, not reasons,
                                     tuple(reasons), at_bound))
    return out
