"""Rock strength from the estimated loads: a Bayesian grid filter over the Protodyakonov f (docs/estimation.md,
X-R1..X-R5). The likelihood is the twin's own forward model, given as a small table; no external training data.

X-R1 Interface: a FeatureTable holds, for ascending rock strengths f_j, the mean and std of each feature of
     one window (e.g. the 0.5-50 Hz RMS of the estimated F_x and F_y over 1 s), from twin runs at f_j
     (`table_from_windows`: a sweep's estimated-load windows per f). Between rows mean and std are linear in f;
     outside, the mean continues the end segment's line and the std holds (a flat likelihood there would pull
     the estimate out of the table). A continuous f in the load model only adds rows.
X-R2 Likelihood of a window: independent Gaussians per feature (the table's mean and std at f).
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

    def __post_init__(self) -> None:
        if self.f.ndim != 1 or self.f.size < 1 or np.any(np.diff(self.f) <= 0):
            raise ValueError("FeatureTable: f must be a non-empty ascending vector")
        if self.mean.shape != (self.f.size, len(self.names) or self.mean.shape[1]) or self.std.shape != self.mean.shape:
            raise ValueError(f"FeatureTable: mean {self.mean.shape} and std {self.std.shape} must be (n_f, n_features)")
        if np.any(self.std <= 0):
            raise ValueError("FeatureTable: every std must be > 0")

    def at(self, f: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(mean, std) (len(f), n_features) linear in f, the end segments' lines continued outside (X-R1)."""
        mean = np.column_stack([np.interp(f, self.f, self.mean[:, k]) for k in range(self.mean.shape[1])])
        if self.f.size >= 2:
            for end, (a, b) in ((f < self.f[0], (0, 1)), (f > self.f[-1], (-2, -1))):
                slope = (self.mean[b] - self.mean[a]) / (self.f[b] - self.f[a])
                mean[end] = self.mean[b] + (f[end, None] - self.f[b]) * slope
        std = np.column_stack([np.interp(f, self.f, self.std[:, k]) for k in range(self.std.shape[1])])
        return mean, std


def table_from_windows(windows: dict[float, FloatArray], names: tuple[str, ...]) -> FeatureTable:
    """A FeatureTable from feature windows (n_windows, n_features) per rock strength f (X-R1)."""
    fs = sorted(windows)
    mean = np.array([windows[f].mean(axis=0) for f in fs])
    std = np.array([windows[f].std(axis=0, ddof=1) for f in fs])
    return FeatureTable(np.array(fs, dtype=np.float64), mean, std, names)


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


class RockEstimator:
    """Grid posterior over f, updated once per feature window (X-R2..X-R4)."""

    def __init__(self, table: FeatureTable, window_s: float = 1.0, walk_per_s: float = 1.0,
                 grid: FloatArray | None = None) -> None:
        self.table = table
        self.grid = np.linspace(1.0, 20.0, 381) if grid is None else grid
        self.posterior = np.full(self.grid.size, 1.0 / self.grid.size)  # X-R4
        self._mean, self._std = table.at(self.grid)
        step = self.grid[1] - self.grid[0]
        sigma = walk_per_s * math.sqrt(window_s) / step
        half = math.ceil(4 * sigma) if sigma > 0 else 0
        offsets = np.arange(-half, half + 1)
        kernel = np.exp(-0.5 * (offsets / sigma) ** 2) if sigma > 0 else np.ones(1)
        self._kernel = kernel / kernel.sum()

    def update(self, features: FloatArray) -> None:
        """One window: predict by the random walk (X-R3), then weigh by the likelihood (X-R2)."""
        predicted = np.convolve(self.posterior, self._kernel, mode="same")
        z = (features[None, :] - self._mean) / self._std
        log_like = -0.5 * np.sum(z * z, axis=1) - np.sum(np.log(self._std), axis=1)
        log_post = np.log(np.maximum(predicted, 1e-300)) + log_like
        post = np.exp(log_post - log_post.max())
        self.posterior = post / post.sum()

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
