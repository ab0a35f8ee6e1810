"""A fault of severity zero is the healthy run bit for bit; a fault switched on differs from its onset only."""

from __future__ import annotations

import numpy as np
import pytest
from fault_runs import config_with

from roadheader_twin.core.simulate import run

ZERO_SEVERITY = [  # every fault with its other fields moved but its severity zero
    ["faults.bearing_wear.bearing=b1", "faults.bearing_wear.onset=0.2", "faults.bearing_wear.clearance_final=3e-5"],
    ["faults.race_defect.bearing=b1", "faults.race_defect.race=inner", "faults.race_defect.width_deg=20",
     "faults.race_defect.angle_deg=45", "faults.race_defect.profile=cosine"],
    ["faults.lost_picks.onset=0.1"],
    ["faults.unbalance.angle_deg=90", "faults.unbalance.onset=0.1"],
    ["faults.spline_wear.onset=0.1"],
]


@pytest.fixture(scope="module")
def healthy() -> np.ndarray:
    return run(config_with(), seed=2, duration=0.5).state().qdd


@pytest.mark.parametrize("overrides", ZERO_SEVERITY, ids=lambda o: o[0].split(".")[1])
def test_zero_severity_is_the_healthy_run_bit_for_bit(healthy: np.ndarray, overrides: list[str]) -> None:
    state = run(config_with(*overrides), seed=2, duration=0.5).state()
    assert np.array_equal(state.qdd, healthy)


ONSET_CASES = [
    ["faults.lost_picks.picks=[3]", "faults.lost_picks.onset=0.6"],
    ["faults.bearing_wear.clearance_rate=1e-5", "faults.bearing_wear.onset=0.6"],
    ["faults.race_defect.depth=2e-5", "faults.race_defect.onset=0.6"],
    ["faults.unbalance.mass_eccentricity=50", "faults.unbalance.onset=0.6"],
    ["faults.spline_wear.eps_gc=0.1", "faults.spline_wear.onset=0.6"],
]


@pytest.mark.parametrize("overrides", ONSET_CASES, ids=lambda o: o[0].split(".")[1])
def test_a_fault_changes_nothing_before_its_onset(healthy: np.ndarray, overrides: list[str]) -> None:
    """Warm-up 0.5 s + 0.5 s: the fault at 0.6 s; states up to then are the healthy ones bit for bit."""
    state = run(config_with(*overrides), seed=2, duration=0.5).state()
    before = round(0.6 / state.period)  # output samples strictly before the onset
    assert np.array_equal(state.qdd[:before], healthy[:before])
    assert not np.array_equal(state.qdd[before + 10:], healthy[before + 10:])
