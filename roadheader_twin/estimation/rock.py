"""Rock strength from the estimated loads: a Bayesian grid filter over the Protodyakonov f (docs/estimation.md,
X-R1..X-R5). The likelihood is the twin's own forward model, given as a small table; no external training data.

X-R1 Interface: a FeatureTable holds, for ascending rock strengths f_j, the mean and std of each feature of
     one window (e.g. the 0.5-50 Hz RMS of the estimated F_x and F_y over 1 s), from twin runs at f_j
     (`table_from_windows`: a sweep's estimated-load windows per f). Between rows mean and std are linear in f;
     outside, the mean continues the end segment's line and the std holds (a flat likelihood there would pull
     the estimate out of the table). A continuous f in the load model only adds rows.
X-R2 Likelihood of a window: a Gaussian with the table's mean and std at f per feature, independent unless the
     table carries a correlation matrix of its features (pooled over its rows: then Sigma(f) = D(f) R D(f)).
X-R3 Transition between windows: a Gaussian random walk of `walk_per_s` x sqrt(window) in f, so the estimate
     follows changes while cutting; the grid's ends reflect nothing (mass beyond is dropped and renormalised).
X-R4 Prior: uniform over the grid (1 <= f <= 20 by default).
X-R5 Classes: soft f < 4, medium 4-8, hard 8-12, very hard >= 12 (an assumption on the Protodyakonov scale).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

CLASS_LABELS = ("soft", "medium", "hard", "very hard")  # X-R5
CLASS_EDGES = (0.0, 4.0, 8.0, 12.0, math.inf)


@dataclass(frozen=True)
class FeatureTable:
    """Feature statistics per rock strength (X-R1): f (n_f,), mean and std (n_f, n_features)."""

    f: FloatArray = field(repr=False)
    mean: FloatArray = field(repr=False)
    std: FloatArray = field(repr=False)
    names: tuple[str, ...] = ()
    correlation: FloatArray | None = field(default=None, repr=False)  # (n_features, n_features), X-R2

    def __post_init__(self) -> None:
        if self.f.ndim != 1 or self.f.size < 1 or np.any(np.diff(self.f) <= 0):
            raise ValueError("FeatureTable: f must be a non-empty ascending vector")
        if self.mean.shape != (self.f.size, len(self.names) or self.mean.shape[1]) or self.std.shape != self.mean.shape:
            raise ValueError(f"FeatureTable: mean {self.mean.shape} and std {self.std.shape} must be (n_f, n_features)")
        if np.any(self.std <= 0):
            raise ValueError("FeatureTable: every std must be > 0")
        if self.correlation is not None:
            n = self.mean.shape[1]
            if self.correlation.shape != (n, n) or np.any(np.linalg.eigvalsh(self.correlation) <= 0):
                raise ValueError(f"FeatureTable: correlation must be a positive definite {n} x {n} matrix")

    def at(self, f: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(mean, std) (len(f), n_features) linear in f, the end segments' lines continued outside (X-R1)."""
        mean = np.column_stack([np.interp(f, self.f, self.mean[:, k]) for k in range(self.mean.shape[1])])
        if self.f.size >= 2:
            for end, (a, b) in ((f < self.f[0], (0, 1)), (f > self.f[-1], (-2, -1))):
                slope = (self.mean[b] - self.mean[a]) / (self.f[b] - self.f[a])
                mean[end] = self.mean[b] + (f[end, None] - self.f[b]) * slope
        std = np.column_stack([np.interp(f, self.f, self.std[:, k]) for k in range(self.std.shape[1])])
        return mean, std


def table_from_windows(windows: dict[float, FloatArray], names: tuple[str, ...],
                       correlated: bool = False, shrinkage: float = 0.0) -> FeatureTable:
    """A FeatureTable from feature windows (n_windows, n_features) per rock strength f (X-R1); correlated:
    with the features' correlation pooled over the rows (each row's windows centred on its own mean), shrunk
    towards the identity by `shrinkage` (0: as estimated, 1: independent; a 12 x 12 correlation from tens of
    windows is noisy, and its inverse overconfident)."""
    fs = sorted(windows)
    mean = np.array([windows[f].mean(axis=0) for f in fs])
    std = np.array([windows[f].std(axis=0, ddof=1) for f in fs])
    correlation = None
    if correlated:
        scaled = np.concatenate([(windows[f] - mean[j]) / std[j] for j, f in enumerate(fs)])
        correlation = (1.0 - shrinkage) * np.corrcoef(scaled.T) + shrinkage * np.eye(mean.shape[1])
    return FeatureTable(np.array(fs, dtype=np.float64), mean, std, names, correlation)


def window_features(force: FloatArray, sample_rate: float, window_s: float = 1.0,
                    band_hz: tuple[float, float] = (0.5, 50.0)) -> FloatArray:
    """Per window of window_s s: the band RMS of the estimated F_x and F_y (N), (n_windows, 2)."""
    n = int(window_s * sample_rate)
    out = []
    freqs = np.fft.rfftfreq(n, 1.0 / sample_rate)
    keep = (freqs >= band_hz[0]) & (freqs <= band_hz[1])
    for start in range(0, force.shape[0] - n + 1, n):
        spectrum = np.fft.rfft(force[start:start + n, :2] - force[start:start + n, :2].mean(axis=0), axis=0)
        power = (np.abs(spectrum[keep]) ** 2).sum(axis=0) * 2.0 / n**2
        out.append(np.sqrt(power))
    return np.array(out).reshape(-1, 2)


BANDS_HZ = ((0.5, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0), (20.0, 35.0), (35.0, 50.0))
BAND_FEATURE_NAMES = tuple(f"log_{axis}_{lo:g}_{hi:g}Hz" for lo, hi in BANDS_HZ for axis in ("Fx", "Fy"))


def band_features(force: FloatArray, sample_rate: float, window_s: float = 1.0,
                  bands_hz: tuple[tuple[float, float], ...] = BANDS_HZ) -> FloatArray:
    """Per window of window_s s: ln of the power (N^2) of the estimated F_x and F_y in each band [lo, hi) Hz,
    (n_windows, 2 len(bands)) ordered band by band (Fx, Fy). A log-power per band weighs the well-sampled
    upper bands by their own (small) spread instead of letting the few low-frequency bins dominate one RMS."""
    n = int(window_s * sample_rate)
    freqs = np.fft.rfftfreq(n, 1.0 / sample_rate)
    masks = [(freqs >= lo) & (freqs < hi) for lo, hi in bands_hz]
    out = []
    for start in range(0, force.shape[0] - n + 1, n):
        chunk = force[start:start + n, :2]
        power = np.abs(np.fft.rfft(chunk - chunk.mean(axis=0), axis=0)) ** 2 * 2.0 / n**2
        out.append(np.log(np.maximum(np.concatenate([power[m].sum(axis=0) for m in masks]), 1e-300)))
    return np.array(out).reshape(-1, 2 * len(bands_hz))


class RockEstimator:
    """Grid posterior over f, updated once per feature window (X-R2..X-R4)."""

    def __init__(self, table: FeatureTable, window_s: float = 1.0, walk_per_s: float = 1.0,
                 grid: FloatArray | None = None) -> None:
        self.grid = np.linspace(1.0, 20.0, 381) if grid is None else grid
        self.posterior = np.full(self.grid.size, 1.0 / self.grid.size)  # X-R4
        self.use_table(table)
        step = self.grid[1] - self.grid[0]
        sigma = walk_per_s * math.sqrt(window_s) / step
        half = math.ceil(4 * sigma) if sigma > 0 else 0
        offsets = np.arange(-half, half + 1)
        kernel = np.exp(-0.5 * (offsets / sigma) ** 2) if sigma > 0 else np.ones(1)
        self._kernel = kernel / kernel.sum()

    def log_likelihood(self, features: FloatArray) -> FloatArray:
        """ln p(features | f) on the grid (X-R2), up to a constant."""
        z = (features[None, :] - self._mean) / self._std
        quadratic = np.sum(z * z, axis=1) if self._inverse_correlation is None else np.einsum(
            "gi,ij,gj->g", z, self._inverse_correlation, z)
        return np.asarray(-0.5 * quadratic - np.sum(np.log(self._std), axis=1) - 0.5 * self._log_det_correlation,
                          dtype=np.float64)

    def use_table(self, table: FeatureTable) -> None:
        """The likelihood of `table` from the next window on (e.g. the table of a new operating point)."""
        self.table = table
        self._mean, self._std = table.at(self.grid)
        correlation = table.correlation
        self._inverse_correlation = None if correlation is None else np.linalg.inv(correlation)
        self._log_det_correlation = 0.0 if correlation is None else float(np.linalg.slogdet(correlation)[1])

    def update(self, features: FloatArray) -> None:
        """One window: predict by the random walk (X-R3), then weigh by the likelihood (X-R2)."""
        predicted = np.convolve(self.posterior, self._kernel, mode="same")
        log_post = np.log(np.maximum(predicted, 1e-300)) + self.log_likelihood(features)
        post = np.exp(log_post - log_post.max())
        self.posterior = post / post.sum()

    def reset(self) -> None:
        """Back to the uniform prior (X-R4, X-R6: the operating point changed)."""
        self.posterior = np.full(self.grid.size, 1.0 / self.grid.size)

    def mean(self) -> float:
        """Posterior mean of f."""
        return float(np.sum(self.grid * self.posterior))

    def std(self) -> float:
        """Posterior standard deviation of f."""
        return float(math.sqrt(max(np.sum((self.grid - self.mean()) ** 2 * self.posterior), 0.0)))

    def class_probabilities(self) -> FloatArray:
        """Posterior probability of each class of CLASS_LABELS (X-R5)."""
        edges = np.array(CLASS_EDGES)
        return np.array([self.posterior[(self.grid >= lo) & (self.grid < hi)].sum()
                         for lo, hi in itertools.pairwise(edges)])
