"""SpeedTrack: the head speed over sim time from applied operating points (steps and linear ramps)."""

from __future__ import annotations

import pytest

from roadheader_twin.monitor.speed import SpeedTrack


def test_steps_and_ramps_follow_the_events() -> None:
    track = SpeedTrack(55.0)
    assert track.at(-1.0) == track.at(3.0) == 55.0
    track.apply(10.0, 27.0, ramp_s=4.0)  # 55 -> 27 r/min over 4 s
    assert track.at(9.99) == 55.0 and track.at(10.0) == 55.0
    assert track.at(12.0) == pytest.approx(41.0) and track.at(14.0) == track.at(99.0) == 27.0
    track.apply(12.0, 40.0)  # a step in the middle of the ramp: it starts from the 41 r/min then in force
    assert track.events[-1].start_rpm == pytest.approx(41.0) and track.at(12.5) == 40.0


def test_a_replay_that_restarts_drops_the_later_events() -> None:
    track = SpeedTrack(55.0)
    track.apply(5.0, 27.0)
    track.apply(8.0, 30.0)
    track.apply(1.0, 45.0)  # the bag looped: sim time starts again
    assert [e.t_s for e in track.events] == [1.0] and track.at(6.0) == 45.0
