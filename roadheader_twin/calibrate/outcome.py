"""What a calibration was asked (CalibrationRequest) and what it found (CalibrationOutcome): the data the session
produces and the outputs (calibrate/outputs/) are written from, below both, so neither imports the other back."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roadheader_twin.calibrate.objective import Candidate, Problem
from roadheader_twin.calibrate.optimizer import MAX_STEPS, FitResult
from roadheader_twin.calibrate.uncertainty import Covariance, ParameterEstimate
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.scenario import ScenarioStep
from roadheader_twin.sweep.task import Row

__all__ = ["CalibrationOutcome", "CalibrationRequest"]


@dataclass(frozen=True)
class CalibrationRequest:
    """The command line of a calibration."""

    condition: str
    reference: str
    out: Path
    overrides: tuple[str, ...] = ()
    mapping: tuple[tuple[str, str], ...] = ()
    fits: tuple[str, ...] = ()
    seeds: int = 4
    duration: float = 20.0
    workers: int | None = None
    scheduler: str | None = None
    starts: int = 1
    max_steps: int = MAX_STEPS
    progress: bool = True
    scenario: tuple[ScenarioStep, ...] = ()  # operating-point changes of every run (--scenario, docs/sync.md)


@dataclass
class CalibrationOutcome:
    """Everything the outputs are written from."""

    request: CalibrationRequest
    problem: Problem
    config: TwinConfig
    step: dict[str, Any]
    start: Candidate
    fit: FitResult
    estimates: list[ParameterEstimate]
    covariance: Covariance
    sigma_final: np.ndarray[Any, Any]
    history: list[Candidate]
    spectra: dict[str, list[Row]]  # "before" / "after": one row per seed with the full PSDs
    wall_s: float
    files: dict[str, Path] = field(default_factory=dict)
