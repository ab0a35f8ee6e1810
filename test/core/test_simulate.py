"""The offline driver: physical orderings of the paper (section 4) and the summary."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
from roadheader_twin.output import summary


@pytest.fixture(scope="module")
def runs():
    return {c: run(load_config(c), seed=1, duration=4.0) for c in ("fp6", "fp10")}


def test_harder_rock_shakes_the_head_more(runs) -> None:
    fp6 = summary(runs["fp6"])["channels"]
    fp10 = summary(runs["fp10"])["channels"]
    for name in ("head.ax", "head.ay"):
        assert fp10[name]["rms"] > 1.3 * fp6[name]["rms"], name


def test_the_head_vibrates_more_than_the_spindle(runs) -> None:
    """Section 4: 'the vibration acceleration of the cutting head is greater than that of the spindle'."""
    for condition, result in runs.items():
        channels = summary(result)["channels"]
        for axis in ("ax", "ay"):
            head = channels[f"head.{axis}"]["rms"]
            assert head > channels[f"spindle2.{axis}"]["rms"], (condition, axis)
            assert head > channels[f"spindle1.{axis}"]["rms"], (condition, axis)


def test_summary_statistics_and_time_frame(runs) -> None:
    result = runs["fp6"]
    data = summary(result)
    assert data["simulated_s"] == pytest.approx(4.5)
    assert data["analysed_s"] == pytest.approx(4.0)
    state = result.state()
    t = (state.first_index + np.arange(len(state))) * state.period
    ax = state.qdd[t >= 0.5 - 1e-12, 6]
    stats = data["channels"]["head.ax"]
    assert stats["rms"] == pytest.approx(float(np.sqrt(np.mean(ax**2))), rel=1e-12)
    assert stats["variance"] == pytest.approx(float(ax.var()), rel=1e-12)
    assert stats["max"] == pytest.approx(float(np.abs(ax).max()), rel=1e-12)
    assert data["newton_iterations"]["max"] == 2
    assert data["real_time_factor"] > 0 and data["jit_s"] >= 0
    sensor = result.sensor_block()
    assert sensor is not None and sensor.data.shape[0] == 7
    assert len(sensor) == int(4.5 * 2048) + 1


def test_mean_loads_give_a_smaller_response(runs) -> None:
    steady = summary(run(load_config("fp6"), seed=1, duration=4.0, random=False))["channels"]
    noisy = summary(runs["fp6"])["channels"]
    assert steady["head.ax"]["rms"] < noisy["head.ax"]["rms"]


def test_divergence_in_the_first_block_is_kept_with_its_sensor_samples() -> None:
    result = run(load_config("fp6", ["integrator.max_displacement=1.5e-3"]), seed=1, duration=0.2)
    assert result.diverged is not None and result.diverged.time_s < 0.1  # inside the first 0.1 s load block
    state = result.state()
    assert state.first_index == 0 and len(state) > 1
    sensor = result.sensor_block()
    assert sensor is not None and sensor.first_index == 0
    assert len(sensor) == int((len(state) - 1) * state.period * 2048) + 1  # samples up to the last state
