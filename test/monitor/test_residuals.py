"""Residuals machine - twin: quiet for a held-out healthy machine, tripping for a machine signal scaled x2.

The twin is held-out seed 101, the "machine" held-out seed 102 (neither in the baseline), both through their
own ConditionMonitor, block by block as the two monitor instances see them live.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from healthy_runs import ALERT_Q, DURATION_S, HELD_OUT, TRIP_Q

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.monitor.alarms import ERROR, OK, WARN
from roadheader_twin.monitor.baseline import Baseline, BaselineError
from roadheader_twin.monitor.core import ConditionMonitor
from roadheader_twin.monitor.residuals import PairResidual, ResidualMonitor, parse_pairs

pytestmark = pytest.mark.slow  # the session's healthy runs: ~1 min of CPU (test/monitor/conftest.py)

PAIRS = ("head.ax=head.ax", "head.ay=head.ay", "spindle2.ax=spindle2.ax", "spindle1.ay=spindle1.ay")


def residual_run(baseline: Baseline, twin: list[SensorBlock], machine: list[SensorBlock],
                 scale: float = 1.0) -> list[PairResidual]:
    """Every residual judged over the run (machine blocks scaled by `scale`)."""
    monitors = ConditionMonitor(), ConditionMonitor()
    residuals = ResidualMonitor(parse_pairs(PAIRS), baseline)
    residuals.set_speed(55.0)
    out = []
    for tb, mb in zip(twin, machine, strict=True):
        for c in monitors[0].feed(tb).conditions:
            residuals.twin(c)
        for c in monitors[1].feed(dataclasses.replace(mb, data=mb.data * scale)).conditions:
            result, _ = residuals.machine(c)
            if result is not None:
                out.append(result)
    return out


def test_a_healthy_held_out_machine_stays_in_the_twins_band(
    healthy_baseline: Baseline, held_out_blocks: dict[int, list[SensorBlock]]
) -> None:
    """Per pair, WARN-or-above at most (1 - alert q) and ERROR at most (1 - trip q) of the judged time, plus
    3 binomial sd over the independent residual windows ((20 - 5.5) s / 5 s per run); the mean residual of the
    velocity RMS within its healthy band."""
    results = residual_run(healthy_baseline, held_out_blocks[HELD_OUT[0]], held_out_blocks[HELD_OUT[1]])
    n_independent = (DURATION_S - 0.5 - 1.0 - healthy_baseline.residual_window_s) / healthy_baseline.residual_window_s
    assert results
    for pair in parse_pairs(PAIRS):
        levels = np.asarray([r.level for r in results if r.pair == pair])
        assert levels.size > 100
        for q, worst in ((ALERT_Q, WARN), (TRIP_Q, ERROR)):
            allowed = (1 - q) + 3 * math.sqrt(q * (1 - q) / n_independent)
            assert np.mean(levels >= worst) <= allowed, f"{pair.name}: {np.mean(levels >= worst):.0%} >= {worst}"
        velocity = [next(i for i in r.indicators if i.indicator == "velocity_rms") for r in results if r.pair == pair]
        assert abs(np.mean([v.residual for v in velocity])) < velocity[0].band_alert


def test_a_machine_signal_scaled_x2_trips(healthy_baseline: Baseline,
                                          held_out_blocks: dict[int, list[SensorBlock]]) -> None:
    """x 2: the velocity RMS residual is about the twin's level itself, far beyond the seed-to-seed band:
    every pair reaches ERROR and stays above OK for most of the judged time."""
    results = residual_run(healthy_baseline, held_out_blocks[HELD_OUT[0]], held_out_blocks[HELD_OUT[1]], 2.0)
    for pair in parse_pairs(PAIRS):
        mine = [r for r in results if r.pair == pair]
        levels = np.asarray([r.level for r in mine])
        assert ERROR in levels and np.mean(levels > OK) >= 0.8, f"{pair.name}: {np.mean(levels > OK):.0%}"
        velocity = next(i for i in mine[-1].indicators if i.indicator == "velocity_rms")
        assert velocity.residual == pytest.approx(velocity.measured - velocity.expected)
        assert velocity.residual > velocity.band_trip


def test_pairs_are_checked(healthy_baseline: Baseline) -> None:
    with pytest.raises(BaselineError, match="expected TWIN=MEASURED"):
        parse_pairs(["head.ax"])
    with pytest.raises(BaselineError, match="already paired"):
        parse_pairs(["head.ax=CH1", "head.ax=CH2"])
    with pytest.raises(BaselineError, match=r"no channel shell\.ax"):
        ResidualMonitor(parse_pairs(["shell.ax=CH1"]), healthy_baseline)
