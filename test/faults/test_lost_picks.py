"""Lost picks (F-P1, F-P2): zero factors from the onset, and the 1 x f_r line they raise against its analytic value."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fault_runs import config_with, line_amplitude, revolutions_record

from roadheader_twin.core.model.faults import LostPicks
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.signatures import lost_pick_response


def test_lost_picks_are_zero_from_the_onset_and_untouched_before() -> None:
    healthy = LoadGenerator(config_with(), seed=3, duration=0.2)
    faulty = LoadGenerator(config_with("faults.lost_picks.picks=[0, 21]", "faults.lost_picks.onset=0.1"), 3, 0.2)
    a, b = healthy.block(0, 801), faulty.block(0, 801)
    onset = 400  # 0.1 s / 0.25 ms
    assert np.array_equal(a.z_factor[:onset], b.z_factor[:onset])
    assert np.all(b.z_factor[onset:, [0, 21]] == 0) and np.all(b.y_factor[onset:, [0, 21]] == 0)
    others = [i for i in range(38) if i not in (0, 21)]
    assert np.array_equal(a.z_factor[:, others], b.z_factor[:, others])
    assert np.array_equal(a.ra[:onset], b.ra[:onset]) and not np.array_equal(a.ra, b.ra)


def test_no_lost_picks_hands_the_factors_through_unchanged() -> None:
    lost = LostPicks.from_config(config_with())
    z = np.ones((4, 38), dtype=np.float32)
    assert not lost.active and lost.apply(0, z, z)[0] is z


def test_applying_twice_gives_the_same() -> None:
    lost = LostPicks((2,), 3)
    z = np.ones((6, 38), dtype=np.float32)
    once = lost.apply(1, z, z)
    twice = lost.apply(1, *once)
    assert np.array_equal(once[0], twice[0]) and once[0][:2, 2].tolist() == [1, 1] and not once[0][2:, 2].any()


def test_a_lost_pick_raises_the_1xfr_line_to_its_analytic_value() -> None:
    """Mean loads (random=False), 6 whole revolutions: the 1 x f_r head displacement of the lost pick's missing
    force, measured minus healthy, against the linearised receptance (model.signatures)."""
    healthy_cfg, faulty_cfg = config_with(), config_with("faults.lost_picks.picks=[0]")
    f_r = healthy_cfg.drive.speed_rpm / 60.0
    healthy, t0 = revolutions_record(healthy_cfg, 6)
    faulty, _ = revolutions_record(faulty_cfg, 6)
    expected = lost_pick_response(faulty_cfg)
    phase = np.exp(2j * math.pi * f_r * t0)  # the record starts at t0, the analytic phase at t = 0
    for dof in (6, 7):  # x_h, y_h
        before = line_amplitude(healthy.q[:, dof], healthy.period, f_r)
        after = line_amplitude(faulty.q[:, dof], faulty.period, f_r)
        assert abs(after) > 100 * abs(before)  # two symmetric helices: no 1 x f_r when healthy (A-G3)
        ratio = (after - before) / (expected.displacement[dof] * phase)
        assert abs(ratio) == pytest.approx(1.0, abs=0.02)  # linearised Hertz tangent: measured 1.009, 1.003
        assert abs(np.angle(ratio)) < 0.02
        acceleration = line_amplitude(faulty.qdd[:, dof], faulty.period, f_r)
        assert abs(acceleration) == pytest.approx(expected.acceleration[dof], rel=0.02)
