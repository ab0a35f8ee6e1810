"""The follower's judgement (S-T2, S-T3): requests follow plausible telemetry, jumps and silence are held.

Samples arrive at 10 Hz (dt = 0.1 s of source time and of wall time). With the defaults a head speed may move
60 r/min/s x 0.1 s + 1 r/min = 7 r/min between two samples, motor power 500 kW/s x 0.1 s + 150 kW = 200 kW.
"""

from __future__ import annotations

import math

import pytest

from roadheader_twin.telemetry.follower import OK, STALE, Follower, FollowerSettings
from roadheader_twin.telemetry.sample import MachineSample

DT = 0.1


def sample(k: int, speed: float, power: float = 200.0, **more: float | str) -> MachineSample:
    return MachineSample(t_s=100.0 + k * DT, head_speed_rpm=speed, motor_power_kw=power, sequence=k + 1, **more)


def test_a_ramp_at_the_rate_limit_is_followed_sample_by_sample() -> None:
    # 55 -> 27 r/min in 1 s: 28 r/min/s, under the 60 r/min/s limit; each 2.8 r/min step exceeds the deadband
    follower = Follower()
    speeds = [55.0 - 2.8 * k for k in range(11)]
    requests = [follower.offer(sample(k, v, swing_m_per_min=1.5, rock_f=6.0), k * DT) for k, v in enumerate(speeds)]
    assert all(r is not None for r in requests)
    assert [r.speed_rpm for r in requests if r] == pytest.approx(speeds)
    assert requests[-1] is not None and requests[-1].rock_f == 6.0 and requests[-1].swing_m_per_min == 1.5
    assert [r.request_id for r in requests if r] == list(range(1, 12))
    assert follower.counts.held == 0 and follower.level(1.0) == OK


def test_changes_inside_the_deadband_make_no_request() -> None:
    follower = Follower()
    assert follower.offer(sample(0, 55.0), 0.0) is not None
    assert follower.offer(sample(1, 55.15), DT) is None  # 0.15 < 0.2 r/min
    request = follower.offer(sample(2, 55.3), 2 * DT)  # 0.3 from the last request
    assert request is not None and request.speed_rpm == 55.3
    assert follower.counts.accepted == 3 and follower.counts.requests == 2


def test_a_single_spike_is_held_and_flagged_stale_then_following_resumes() -> None:
    follower = Follower()
    follower.offer(sample(0, 55.0), 0.0)
    assert follower.offer(sample(1, 5.0), DT) is None  # 50 r/min in 0.1 s > 7 r/min
    assert follower.level(DT) == STALE and "head speed jumped 55 -> 5" in follower.reason
    assert follower.offer(sample(2, 55.1), 2 * DT) is None  # plausible again, inside the deadband
    assert follower.level(2 * DT) == OK
    assert follower.counts.held == 1 and follower.counts.confirmed_jumps == 0
    assert follower.last_request is not None and follower.last_request.speed_rpm == 55.0


def test_a_power_jump_is_held_like_a_speed_jump() -> None:
    follower = Follower()
    follower.offer(sample(0, 55.0, power=200.0), 0.0)
    assert follower.offer(sample(1, 55.0, power=401.0), DT) is None  # 201 kW > 200 kW
    assert "motor power jumped" in follower.reason
    assert follower.offer(sample(2, 55.0, power=449.0), 2 * DT) is None  # 249 kW in 0.2 s < 250: plausible
    assert follower.level(2 * DT) == OK


def test_a_jump_confirmed_by_three_samples_is_real_and_followed() -> None:
    follower = Follower()
    follower.offer(sample(0, 55.0), 0.0)
    held = [follower.offer(sample(k, 27.0), k * DT) for k in (1, 2)]
    assert held == [None, None] and follower.level(2 * DT) == STALE
    request = follower.offer(sample(3, 27.0), 3 * DT)  # the third consistent sample confirms the step
    assert request is not None and request.speed_rpm == 27.0
    assert follower.counts.confirmed_jumps == 1 and follower.counts.held == 2
    assert follower.level(3 * DT) == OK


def test_out_of_range_and_out_of_order_samples_are_held() -> None:
    follower = Follower()
    follower.offer(sample(5, 55.0), 0.0)
    assert follower.offer(sample(6, 130.0), DT) is None
    assert "outside [0, 120]" in follower.reason
    for _ in range(5):  # an out-of-range value is never confirmed
        assert follower.offer(sample(6, 130.0), DT) is None
    assert follower.offer(sample(4, 55.0), DT) is None and "not after" in follower.reason
    assert follower.counts.held == 7 and follower.counts.confirmed_jumps == 0
    assert follower.offer(sample(5, 55.1), DT) is None  # the same instant again: a repeat within the noise
    assert follower.level(DT) == OK
    assert follower.offer(sample(5, 57.0), DT) is None and "jumped" in follower.reason  # 2 r/min in no time


def test_silence_is_stale_once_per_outage_and_the_twin_holds() -> None:
    settings = FollowerSettings(stale_after_s=1.0)
    follower = Follower(settings)
    assert follower.level(0.0) == STALE  # nothing received yet
    follower.offer(sample(0, 55.0), 10.0)
    assert follower.level(10.9) == OK
    assert follower.level(11.1) == STALE and follower.level(12.0) == STALE
    assert follower.counts.stale_episodes == 1 and "no telemetry for 2.0 s" in follower.reason
    follower.offer(sample(30, 55.0), 13.0)  # back: 3 s of source time since the last one, no jump
    assert follower.level(13.0) == OK
    assert follower.counts.lost == 29  # sequence 2..30 missing
    follower.level(14.5)
    assert follower.counts.stale_episodes == 2


def test_rock_class_gives_f_and_missing_quantities_are_nan() -> None:
    follower = Follower()
    request = follower.offer(MachineSample(t_s=0.0, rock_class="Hard", sequence=1), 0.0)
    assert request is not None and request.rock_f == 8.0
    assert math.isnan(request.speed_rpm) and math.isnan(request.swing_m_per_min)
    assert follower.offer(MachineSample(t_s=0.1, rock_class="granite", sequence=2), 0.1) is None


def test_status_reports_level_reason_and_counts() -> None:
    follower = Follower()
    follower.offer(sample(0, 55.0), 0.0)
    follower.offer(sample(1, 5.0), DT)
    status = follower.status_fields(DT)
    values = {v["key"]: v["value"] for v in status["values"]}
    assert status["level"] == STALE and status["message"].startswith("STALE: held: head speed jumped")
    assert values["held"] == "1" and values["accepted"] == "1" and values["head_speed_rpm"] == "55"


@pytest.mark.parametrize(
    ("change", "text"),
    [({"stale_after_s": 0.0}, "stale_after_s"), ({"speed_range_rpm": (50.0, 10.0)}, "speed_range_rpm"),
     ({"confirm_samples": 0}, "confirm_samples"), ({"ramp_s": -1.0}, "ramp_s")],
)
def test_bad_settings_are_refused(change: dict[str, object], text: str) -> None:
    with pytest.raises(ValueError, match=text):
        FollowerSettings(**change).check()  # type: ignore[arg-type]
