"""A 55 -> 27 r/min ramp with an f 6 -> 10 step (issue 16 section 4): the lines stay on their orders, the rotor
state is continuous, and the head reaches the fp10 level within 2 s of sim time."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.dofs import PHIH, XH
from roadheader_twin.core.model.loads import operating_schedule
from roadheader_twin.core.model.scenario import ScenarioStep, apply_scenario
from roadheader_twin.core.simulate import SimulationResult, run

FloatArray = npt.NDArray[np.float64]
RAMP_AT, RAMP_S = 1.0, 1.0  # analysed s
SCENARIO = (ScenarioStep(t=RAMP_AT, ramp_s=RAMP_S, speed_rpm=27.0, swing_m_per_min=1.0, rock_f=10.0),)
SEEDS = (1, 2, 3, 4)


def head_angle(result: SimulationResult) -> FloatArray:
    """Theta at every recorded state of a scenario run (the schedule's, interpolated)."""
    config = result.config
    schedule = operating_schedule(config)
    apply_scenario(schedule, result.scenario)
    state = result.state()
    t = np.arange(len(state)) * state.period
    n_load = round(t[-1] / config.load.dt) + 1
    return np.interp(t, np.arange(n_load) * config.load.dt, schedule.theta(0, n_load))


def strongest_orders(theta: FloatArray, signal: FloatArray, lo: float, hi: float, count: int) -> FloatArray:
    """The orders (per revolution) of the `count` strongest bins in [lo, hi] of signal sampled at angles theta."""
    grid = np.linspace(theta[0], theta[-1], 2**15)
    x = np.interp(grid, theta, signal)
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size)))
    orders = np.fft.rfftfreq(x.size, d=grid[1] - grid[0]) * 2 * np.pi
    band = (orders >= lo) & (orders <= hi)
    return np.asarray(orders[band][np.argsort(spectrum[band])[-count:]])


def test_lines_stay_on_their_orders() -> None:
    """Mean loads: the head's strongest torsional line (60-100 orders) after the ramp is one of the strongest
    before it, at the same order, while its frequency in Hz fell by 27/55 (order tracking)."""
    config = load_config("fp6")
    scenario = (ScenarioStep(t=3.0, ramp_s=1.0, speed_rpm=27.0, swing_m_per_min=1.0, rock_f=10.0),)
    result = run(config, 1, 7.0, random=False, scenario=scenario)
    state = result.state()
    t = np.arange(len(state)) * state.period
    theta = head_angle(result)
    before = (t >= 0.5) & (t < 3.5)
    after = (t >= 4.5) & (t < 7.5)
    lines_before = strongest_orders(theta[before], state.qdd[before, PHIH], 60.0, 100.0, 4)
    line_after = float(strongest_orders(theta[after], state.qdd[after, PHIH], 60.0, 100.0, 1)[0])
    resolution = 2 * np.pi / (theta[after][-1] - theta[after][0])  # orders per bin after (the coarser)
    line_before = float(lines_before[np.argmin(np.abs(lines_before - line_after))])
    assert abs(line_after - line_before) <= 1.5 * resolution, (lines_before, line_after)
    f_r_before, f_r_after = 55 / 60, 27 / 60
    assert abs(line_after * f_r_after - line_before * f_r_before) > 20.0  # in Hz the line moved (~79 -> 39 Hz)


@pytest.fixture(scope="module")
def ramps() -> list[SimulationResult]:
    """The scenario run with several seeds (warm-up 0.5 s, 4 s analysed)."""
    return [run(load_config("fp6"), seed, 4.0, scenario=SCENARIO) for seed in SEEDS]


@pytest.fixture(scope="module")
def fp10_runs() -> list[SimulationResult]:
    """fp10 at its fixed point with the same seeds (the level the ramp must reach)."""
    return [run(load_config("fp10"), seed, 2.0) for seed in SEEDS]


def window_rms(result: SimulationResult, a: float, b: float, dof: int = XH) -> float:
    """RMS of the head's acceleration of `dof` over sim time [a, b) in m/s^2."""
    state = result.state()
    t = np.arange(len(state)) * state.period
    x = state.qdd[(t >= a) & (t < b), dof]
    return float(np.sqrt(np.mean(x * x)))


def test_head_rms_reaches_fp10_within_2_s(ramps: list[SimulationResult], fp10_runs: list[SimulationResult]) -> None:
    """From 2 s after the ramp ends, the head's RMS (1 s windows) is fp10's within the seed-to-seed scatter."""
    warmup = 0.5
    end = warmup + RAMP_AT + RAMP_S
    reached = np.array([window_rms(r, end + 1.0, end + 2.0) for r in ramps])
    level = np.array([window_rms(r, 1.0, 2.0) for r in fp10_runs] + [window_rms(r, 1.5, 2.5) for r in fp10_runs])
    before = np.array([window_rms(r, 0.5, 1.5) for r in ramps])
    scatter = np.std(level, ddof=1)
    tolerance = 3.0 * scatter * np.sqrt(1 / reached.size + 1 / level.size)
    assert abs(reached.mean() - level.mean()) < tolerance, (reached, level)
    assert level.mean() - before.mean() > tolerance  # the test tells the fp6 level from the fp10 one


def test_rotor_state_is_continuous_across_the_change(ramps: list[SimulationResult]) -> None:
    """No jump in q or q' at the ramp: the largest step between recorded states around it stays within 3x the
    largest of the steady fp6 part before and the steady fp10 part after, and far below the speed change
    (2.93 rad/s: what a restart at the new speed would put into phi')."""
    warmup = 0.5
    delta_omega = 2 * np.pi * (55 - 27) / 60
    for result in ramps:
        state = result.state()
        t = np.arange(len(state)) * state.period
        around = (t >= warmup + RAMP_AT - 0.05) & (t < warmup + RAMP_AT + RAMP_S + 0.2)
        steady = (t < warmup + RAMP_AT - 0.05) | (t >= warmup + RAMP_AT + RAMP_S + 0.5)
        steady[: round(warmup / state.period)] = False
        for values in (state.q, state.qd):
            jumps = np.abs(np.diff(values, axis=0))
            assert (jumps[around[1:]].max(axis=0) <= 3.0 * jumps[steady[1:]].max(axis=0)).all()
        assert np.abs(np.diff(state.qd[around, PHIH])).max() < 0.05 * delta_omega
