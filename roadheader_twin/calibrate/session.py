"""One calibration from its request to the output folder.

`prepare` validates everything (configuration, --fit keys and ranges, reference and --map, seeds, duration,
output folder) and runs no simulation; `calibrate` then fits on the sweep engine and writes
DIR/calibrated.yaml, DIR/calibration.json and DIR/report.html (outputs/).

The step: the accelerated step of `integrator.step_control=period_error` (the sweep default) is resolved once,
at the start parameters, and pinned for every candidate (step_control fixed at that dt), so a candidate whose
modes move does not change the step and put a jump into the objective; calibration.json says whether the
optimum's own controlled step is the same.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from roadheader_twin.analysis.spectra import DEFAULT_RESOLUTION_HZ
from roadheader_twin.calibrate.errors import CalibrationError
from roadheader_twin.calibrate.features import RESOLUTION_HZ
from roadheader_twin.calibrate.objective import (
    SIGMA_FLOOR,
    Objective,
    Problem,
    entries_of,
    pooled_scatter,
    reference_sigma,
    weights_from,
)
from roadheader_twin.calibrate.optimizer import FD_STEP, fit, jacobian
from roadheader_twin.calibrate.outcome import CalibrationOutcome, CalibrationRequest
from roadheader_twin.calibrate.outputs.writer import write_outputs
from roadheader_twin.calibrate.parameters import fit_parameters
from roadheader_twin.calibrate.progress import CalibrationProgress
from roadheader_twin.calibrate.targets import load_targets
from roadheader_twin.calibrate.uncertainty import (
    combine,
    covariance,
    estimates,
    seed_covariance,
)
from roadheader_twin.checks import check_out_dir, check_run_size
from roadheader_twin.core.config import TwinConfig, load_config, with_values
from roadheader_twin.core.model.step_control import resolve_step
from roadheader_twin.errors import TwinError
from roadheader_twin.sweep.design import MAX_RUNS, STEP_DEFAULT
from roadheader_twin.sweep.engine import SweepEngine, default_workers

MIN_SEEDS = 2  # the seed scatter needs two runs per candidate
OUTPUT_FILES = ("calibrated.yaml", "calibration.json", "report.html")  # what a calibration writes into its folder


class StartFailedError(TwinError):
    """The start candidate's runs diverged or failed: nothing to calibrate from (exit 3)."""

    exit_code = 3


def _pinned_step(config: TwinConfig) -> tuple[list[str], dict[str, Any]]:
    resolved = resolve_step(config)
    dt, every = resolved.integrator.dt, resolved.integrator.output_every
    overrides = ["integrator.step_control=fixed", f"integrator.dt={dt!r}", f"integrator.output_every={every}"]
    return overrides, {"control": config.integrator.step_control, "dt_s": dt, "output_every": every,
                       "pinned_at": "start parameters"}


def prepare(request: CalibrationRequest) -> tuple[Problem, TwinConfig, dict[str, Any]]:
    """Validate the whole request (one-line errors, exit 2) before any simulation; the problem to fit."""
    check_out_dir(request.out, outputs=OUTPUT_FILES)
    if request.seeds < MIN_SEEDS:
        raise CalibrationError(f"--seeds {request.seeds}: at least {MIN_SEEDS} (the seed scatter weighs the fit)")
    if not (math.isfinite(request.duration) and request.duration >= 1.0 / RESOLUTION_HZ):
        raise CalibrationError(f"--duration {request.duration:g}: at least {1.0 / RESOLUTION_HZ:g} s (one Welch "
                               "segment of the band PSDs)")
    if request.starts < 1 or request.max_steps < 1:
        raise CalibrationError("--starts and --max-steps must be at least 1")
    planned = request.starts * (request.max_steps + 1) * request.seeds
    if planned > MAX_RUNS:  # counted per step (a step's Jacobian adds one run per parameter and seed on top)
        raise CalibrationError(f"--starts {request.starts} x --max-steps {request.max_steps} x --seeds "
                               f"{request.seeds}: {planned} runs at least, more than the {MAX_RUNS} of one sweep")
    mapping = dict(request.mapping)
    if len(mapping) != len(request.mapping):
        raise CalibrationError("--map: a twin channel is mapped twice")
    config = load_config(request.condition, [STEP_DEFAULT, *request.overrides])
    check_run_size(config, request.duration, processes=None if request.scheduler else
                   (request.workers or default_workers()))
    parameters = fit_parameters(config, request.fits)
    targets = load_targets(config, request.reference, mapping, request.duration)
    entries = entries_of(targets)
    if not entries:
        raise CalibrationError(f"--reference {request.reference}: nothing to fit (no statistics, no spectra)")
    step_overrides, step = _pinned_step(config)
    problem = Problem(parameters, targets, tuple(range(1, request.seeds + 1)), request.condition,
                      (*request.overrides, *step_overrides), request.duration, True, entries, request.scenario)
    return problem, config, step


def _optimum_step(config: TwinConfig, values: dict[str, float], step: dict[str, Any]) -> dict[str, Any]:
    at_optimum = resolve_step(with_values(config, values))
    return {**step, "dt_at_optimum_s": at_optimum.integrator.dt,
            "same_at_optimum": math.isclose(at_optimum.integrator.dt, step["dt_s"])}


def calibrate(request: CalibrationRequest) -> CalibrationOutcome:
    """Validate, fit, estimate the uncertainty, and write the outputs into request.out."""
    problem, config, step = prepare(request)
    started = time.perf_counter()
    n = len(problem.parameters)
    budget = request.starts * (request.max_steps * (n + 1) + 1) + 2 * n
    with SweepEngine(request.workers, request.scheduler, dashboard=False) as engine, \
            CalibrationProgress(budget, len(problem.seeds), request.progress) as bar:
        objective = Objective(problem, engine, listener=bar)
        u0 = np.array([p.to_unit(p.start) for p in problem.parameters])
        start = objective.evaluate([u0])[0]
        if not start.ok:
            raise StartFailedError(f"the start parameters do not run: {start.reason}")
        result = fit(objective, u0, starts=request.starts, max_steps=request.max_steps)
        best = result.best
        J_raw = jacobian(objective, best.u, FD_STEP, central=True, raw=True)
        sigma_final = weights_from(problem, best)
        targets = np.array([e.target_ln for e in problem.entries])
        chi2_final = float(np.sum(((best.mean_ln - targets) / sigma_final) ** 2))
        J_w = J_raw / sigma_final[:, None]
        scatter = pooled_scatter(problem, best.scatter)
        ratio = reference_sigma(problem, scatter) / np.maximum(scatter, SIGMA_FLOOR)
        deviations = (np.log(best.per_seed) - np.log(best.per_seed).mean(axis=0)) / sigma_final
        cov = combine(covariance(J_w, chi2_final), seed_covariance(J_w, deviations, ratio, len(problem.seeds)),
                      len(problem.seeds))
        found = estimates(problem.parameters, best.u, cov)
        detail = DEFAULT_RESOLUTION_HZ if problem.duration >= 1.0 / DEFAULT_RESOLUTION_HZ else RESOLUTION_HZ
        features = problem.targets.feature_spec(keep_psd=True, psd_resolution_hz=detail)
        before, after = objective.run_rows([problem.values(u0), best.values], features)
    outcome = CalibrationOutcome(request, problem, config, _optimum_step(config, best.values, step), start,
                                 result, found, cov, sigma_final, list(objective.history),
                                 {"before": before, "after": after}, time.perf_counter() - started)
    outcome.files = write_outputs(outcome)
    return outcome
