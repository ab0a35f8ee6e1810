"""The accuracy-controlled step (integrator.step_control: period_error)."""

from __future__ import annotations

import math

import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.modes import modal_analysis
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.step_control import controlled_step, resolve_step
from roadheader_twin.core.simulate import run
from roadheader_twin.output import summary

CONTROLLED = ["integrator.step_control=period_error"]


def test_fixed_is_the_default_and_changes_nothing() -> None:
    config = load_config("fp6")
    assert config.integrator.step_control == "fixed" and resolve_step(config) is config


@pytest.mark.parametrize("bound", [0.003, 0.01, 0.05])
def test_chosen_step_is_the_largest_divisor_meeting_the_bound(bound: float) -> None:
    config = load_config("fp6", [*CONTROLLED, f"integrator.period_error={bound}"])
    dt, every = controlled_step(config)
    band = [m.frequency_hz for m in modal_analysis(build_rotor(config)).modes if m.frequency_hz <= 400.0]
    error = (2 * math.pi * max(band) * dt) ** 2 / 12
    assert error <= bound
    k = round(config.load.dt / dt)
    assert k == 1 or (2 * math.pi * max(band) * config.load.dt / (k - 1)) ** 2 / 12 > bound
    assert every >= 1 and dt * every <= 2.5e-4


def test_controlled_run_keeps_the_head_rms_within_one_percent() -> None:
    reference = summary(run(load_config("fp6"), seed=1, duration=3.0))
    fast = run(load_config("fp6", CONTROLLED), seed=1, duration=3.0)
    assert fast.config.integrator.dt == pytest.approx(2.5e-4)  # 301 Hz mode: (w dt)^2/12 = 1.9 % < 2 %
    data = summary(fast)
    for name in ("head.ax", "head.ay"):
        assert data["channels"][name]["rms"] == pytest.approx(reference["channels"][name]["rms"], rel=0.01)
