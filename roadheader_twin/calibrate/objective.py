"""The calibration objective: a weighted residual vector, evaluated under common random numbers.

Residuals (one per entry, natural logs, so a residual of 0.1 sigma-units means the same at 1 and 100 m/s^2):
    r_k = (ln f_k(theta) - ln y_k) / sigma_k
f_k is the twin's feature averaged over the --seeds runs of the candidate (RMS: root of the mean of the runs'
mean squares; max: mean of the runs' maxima; PSD band: mean of the runs' band means), y_k the reference's.
Entries: ln RMS and ln max of every paired channel with Table-2 statistics (the variance is RMS^2, E-T7, so it
adds nothing), the ln band-mean PSD of every band where the reference has a spectrum, and with the boom's modes
(shell.boom, S-B1) against the paper the ln frequency of each mode against its Table 3 point (targets.mode_targets;
sigma: half an E-T8 bin, so one bin is two sigma). The objective is
chi^2 = sum r_k^2 (least_squares minimises chi^2 / 2).

Weights, fixed after the first (start) candidate so the objective is one quadratic form during the fit:
    sigma_k^2 = s_k^2 / N + sigma_ref,k^2,   floored at SIGMA_FLOOR
s_k is the scatter (standard deviation, ddof = 1) of ln f_k over the N seeds of the start candidate, so s_k^2/N is
the seed noise of the twin's mean. A PSD band's scatter is pooled over the channel's bands: with a few seeds one
band's sample deviation is itself uncertain by ~1/sqrt(2(N-1)), so s_k = v_k * sqrt(mean_j(s_j^2 / v_j^2)), v_k the
chi^2 shape of a Welch band mean (features.band_log_variance); the channel's level of scatter comes from the seeds
(non-Gaussian, periodic loads scatter more than a Gaussian record would), its shape over the bands from K and B.
sigma_ref,k is the reference's own noise:
  * a measured time record of T_ref s: one record scatters like one twin run scaled by record length,
    s_k * sqrt(T_twin / T_ref) (T_twin = --duration);
  * a measured spectrum (no record length known): s_k, i.e. a record as long as the twin's;
  * the paper (record length, repeats and scatter unknown): assumed PAPER_SIGMA, 5 % (1 sigma) on an RMS and
    12.5 % on a maximum, so that issue 9's acceptance (RMS within 10 %, max within 25 %) is two sigma.
The RMS is the integral of the PSD, so RMS and band entries of a channel are not independent: treating them as
independent gives the level a little more weight than the shape (docs/calibration.md).

Common random numbers: every candidate runs the same seeds, so the loads of two candidates differ only through
the parameters, and the objective is a smooth function of them with a noise far below the seed scatter.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from roadheader_twin.calibrate.features import FeatureSpec
from roadheader_twin.calibrate.parameters import FitParameter
from roadheader_twin.calibrate.targets import PAPER, Targets
from roadheader_twin.calibrate.task import evaluate_features, feature_column, mode_channel
from roadheader_twin.core.channels import FloatArray
from roadheader_twin.core.model.scenario import ScenarioStep
from roadheader_twin.sweep.design import RunTable, SweepSettings, build_table, config_digest, design_from_points
from roadheader_twin.sweep.engine import SweepEngine
from roadheader_twin.sweep.task import Row

PAPER_SIGMA = {"rms": 0.05, "max": 0.125}  # ln units, 1 sigma: the assumption for the paper's Table 2
SIGMA_FLOOR = 1e-3  # ln units: no entry is trusted beyond 0.1 %
PENALTY = 1e3  # residual of every entry of a failed candidate (a run diverged or failed)


@dataclass(frozen=True)
class Entry:
    """One residual: channel, kind (rms, max, band), the band in Hz, the reference's ln value."""

    channel: str
    kind: str
    target_ln: float
    band: tuple[float, float] | None = None
    index: int = 0  # band index
    sigma_ln: float | None = None  # the reference's own sigma when it is the entry's (a Table 3 frequency)

    def label(self) -> str:
        """e.g. head.ax rms, head.ax PSD 8.0-10.1 Hz, boom.slew mode_hz."""
        if self.band is None:
            return f"{self.channel} {self.kind}"
        return f"{self.channel} PSD {self.band[0]:.3g}-{self.band[1]:.3g} Hz"


def entries_of(targets: Targets) -> tuple[Entry, ...]:
    """Every residual entry of a reference, channel by channel."""
    out: list[Entry] = []
    for t in targets.channels:
        if t.rms is not None:
            out.append(Entry(t.channel, "rms", math.log(t.rms)))
        if t.max_abs is not None:
            out.append(Entry(t.channel, "max", math.log(t.max_abs)))
        for i, value in enumerate(t.bands):
            out.append(Entry(t.channel, "band", math.log(float(value)), (t.band_edges[i], t.band_edges[i + 1]), i))
    for mode in targets.modes:  # S-B1: a boom mode's frequency against its Table 3 point
        out.append(Entry(mode_channel(mode.name), "mode_hz", math.log(mode.target_hz), sigma_ln=mode.sigma_ln))
    return tuple(out)


@dataclass(frozen=True)
class Problem:
    """What every candidate shares: fitted parameters, reference, seeds and the run settings."""

    parameters: tuple[FitParameter, ...]
    targets: Targets
    seeds: tuple[int, ...]
    condition: str
    overrides: tuple[str, ...]  # the user's --set, then the pinned step
    duration: float
    random: bool = True
    entries: tuple[Entry, ...] = field(default=())
    scenario: tuple[ScenarioStep, ...] = ()  # operating-point changes of every run (--scenario, docs/sync.md)

    def values(self, u: FloatArray) -> dict[str, float]:
        """Parameter values (key -> value in its unit) at normalised coordinates u."""
        return {p.key: p.from_unit(float(x)) for p, x in zip(self.parameters, u, strict=True)}


@dataclass
class Candidate:
    """One evaluated parameter set: its features over the seeds and, once weighted, its residuals."""

    index: int
    u: FloatArray
    values: dict[str, float]
    ok: bool
    reason: str
    per_seed: FloatArray  # (seeds, entries) linear features of each run
    mean_ln: FloatArray  # ln of the seed-mean feature, per entry
    scatter: FloatArray  # standard deviation of ln feature over the seeds, per entry
    stats: dict[str, dict[str, float]]  # channel -> rms, max, variance over the seeds (report)
    residuals: FloatArray = field(default_factory=lambda: np.zeros(0))
    rows: list[Row] = field(default_factory=list, repr=False)

    @property
    def chi2(self) -> float:
        """The objective: sum of squared residuals."""
        return float(np.sum(self.residuals**2))


def _entry_value(row: Row, entry: Entry) -> float:
    if entry.kind == "band":
        return float(row[feature_column(entry.channel, "bands")][entry.index])
    return float(row[feature_column(entry.channel, entry.kind)])


def seed_mean(per_seed: FloatArray, entries: Sequence[Entry]) -> FloatArray:
    """Seed-mean feature per entry, in ln: RMS as root-mean-square of the runs', others as plain means."""
    out = np.empty(len(entries))
    for k, entry in enumerate(entries):
        column = per_seed[:, k]
        out[k] = 0.5 * math.log(float(np.mean(column**2))) if entry.kind == "rms" else math.log(float(np.mean(column)))
    return out


def candidate_from_rows(index: int, u: FloatArray, values: dict[str, float], rows: Sequence[Row],
                        entries: Sequence[Entry], channels: Sequence[str]) -> Candidate:
    """Summarise the rows of one candidate (one per seed)."""
    bad = [r for r in rows if r["status"] != "ok"]
    empty = np.zeros((len(rows), len(entries)))
    if bad:
        reason = f"seed {bad[0]['seed']}: {bad[0]['status']} ({bad[0]['reason']})"
        return Candidate(index, u, values, False, reason, empty, np.zeros(len(entries)), np.zeros(len(entries)),
                         {}, rows=list(rows))
    per_seed = np.array([[_entry_value(r, e) for e in entries] for r in rows], dtype=np.float64)
    if not (np.all(np.isfinite(per_seed)) and np.all(per_seed > 0)):
        return Candidate(index, u, values, False, "a feature is zero or not finite", empty,
                         np.zeros(len(entries)), np.zeros(len(entries)), {}, rows=list(rows))
    logs = np.log(per_seed)
    scatter = np.std(logs, axis=0, ddof=1) if len(rows) > 1 else np.zeros(len(entries))
    stats = {
        ch: {
            "rms": float(np.sqrt(np.mean([r[feature_column(ch, "rms")] ** 2 for r in rows]))),
            "max": float(np.mean([r[feature_column(ch, "max")] for r in rows])),
            "variance": float(np.mean([r[feature_column(ch, "variance")] for r in rows])),
        }
        for ch in channels
    }
    return Candidate(index, u, values, True, "", per_seed, seed_mean(per_seed, entries), scatter, stats,
                     rows=list(rows))


def pooled_scatter(problem: Problem, scatter: FloatArray) -> FloatArray:
    """The per-entry seed scatter with every channel's PSD bands pooled (module docstring)."""
    from roadheader_twin.calibrate.features import band_log_variance

    out = scatter.copy()
    for target in problem.targets.channels:
        ks = [k for k, e in enumerate(problem.entries) if e.channel == target.channel and e.kind == "band"]
        if not ks:
            continue
        shape = np.sqrt(band_log_variance(target.band_edges, problem.duration))
        ratio = math.sqrt(float(np.mean((scatter[ks] / shape) ** 2)))
        out[ks] = shape * ratio
    return out


def reference_sigma(problem: Problem, scatter: FloatArray) -> FloatArray:
    """sigma_ref per entry (module docstring)."""
    records = {t.channel: t.record_s for t in problem.targets.channels}
    out = np.empty(len(problem.entries))
    for k, entry in enumerate(problem.entries):
        if entry.sigma_ln is not None:
            out[k] = entry.sigma_ln
        elif problem.targets.kind == PAPER:
            out[k] = PAPER_SIGMA[entry.kind]
        else:
            record = records.get(entry.channel)
            out[k] = scatter[k] * (math.sqrt(problem.duration / record) if record else 1.0)
    return out


def weights_from(problem: Problem, candidate: Candidate) -> FloatArray:
    """sigma_k of every entry from the start candidate's seed scatter and the reference rule."""
    n = len(problem.seeds)
    scatter = pooled_scatter(problem, candidate.scatter)
    sigma = np.sqrt(scatter**2 / n + reference_sigma(problem, scatter) ** 2)
    return np.maximum(sigma, SIGMA_FLOOR)


def run_table(problem: Problem, parameter_sets: Sequence[dict[str, Any]]) -> RunTable:
    """The validated run table of parameter sets x the problem's seeds (DesignError before any run)."""
    design = design_from_points(problem.condition, problem.overrides, parameter_sets)
    settings = SweepSettings(problem.condition, problem.overrides, problem.duration, problem.random, None,
                             config_digest(problem.condition), problem.scenario)
    return build_table(settings, design, problem.seeds)


BatchListener = Callable[[Sequence[Candidate]], None]


class Objective:
    """Evaluates batches of candidates on the sweep engine (one Dask batch each) and weighs them."""

    def __init__(self, problem: Problem, engine: SweepEngine, listener: BatchListener | None = None,
                 features: FeatureSpec | None = None) -> None:
        self.problem = problem
        self.engine = engine
        self.listener = listener
        self.features = features or problem.targets.feature_spec()
        self.sigma: FloatArray | None = None
        self.history: list[Candidate] = []
        self._cache: dict[bytes, Candidate] = {}

    @property
    def evaluations(self) -> int:
        """Candidates evaluated so far (each one run per seed)."""
        return len(self.history)

    def best(self) -> Candidate | None:
        """The evaluated candidate with the lowest objective."""
        valid = [c for c in self.history if c.ok]
        return min(valid, key=lambda c: c.chi2) if valid else None

    def run_rows(self, parameter_sets: Sequence[dict[str, Any]], features: FeatureSpec) -> list[list[Row]]:
        """Rows of every parameter set x seed in one engine batch, grouped by parameter set."""
        p = self.problem
        table = run_table(p, parameter_sets)
        rows: dict[int, Row] = {}
        self.engine.map_rows(table.settings, table.runs, lambda row: rows.__setitem__(row["run_id"], row),
                             function=functools.partial(evaluate_features, features))
        n = len(p.seeds)
        return [[rows[i * n + s] for s in range(n)] for i in range(len(parameter_sets))]

    def evaluate(self, points: Sequence[FloatArray]) -> list[Candidate]:
        """Candidates at normalised coordinates `points` (cached ones are not run again), weighted."""
        keys = [np.asarray(u, dtype=np.float64).tobytes() for u in points]
        todo = list(dict.fromkeys(k for k in keys if k not in self._cache))
        if todo:
            us = [np.frombuffer(k, dtype=np.float64).copy() for k in todo]
            sets = [self.problem.values(u) for u in us]
            grouped = self.run_rows(sets, self.features)
            channels = self.features.names()
            fresh = []
            for u, values, rows in zip(us, sets, grouped, strict=True):
                cand = candidate_from_rows(len(self.history), u, values, rows, self.problem.entries, channels)
                if self.sigma is None and cand.ok:
                    self.sigma = weights_from(self.problem, cand)
                self.history.append(cand)
                fresh.append(cand)
                self._cache[u.tobytes()] = cand
            for cand in fresh:
                self.weigh(cand)
            if self.listener is not None:
                self.listener(fresh)
        return [self._cache[k] for k in keys]

    def weigh(self, candidate: Candidate) -> None:
        """Set the candidate's residuals with the fixed weights (PENALTY entries when it failed)."""
        n = len(self.problem.entries)
        if not candidate.ok or self.sigma is None:
            candidate.residuals = np.full(n, PENALTY)
            return
        targets = np.array([e.target_ln for e in self.problem.entries])
        candidate.residuals = (candidate.mean_ln - targets) / self.sigma

    def residuals(self, u: FloatArray) -> FloatArray:
        """Residual vector at u (least_squares' fun)."""
        return self.evaluate([u])[0].residuals.copy()
