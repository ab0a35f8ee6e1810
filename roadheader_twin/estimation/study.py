"""The validation study of the inverse twin (docs/estimation.md, issue 17 section 4): the twin as the machine.

`seed_study(config, seed, duration, names, noise)` runs the twin (random loads, the given seed), adds white
noise of `noise` x each channel's RMS to its sensor channels (the virtual accelerometer's own noise switched
off first), estimates from the named channels only, with the exact model and with the model's boom stiffness
shell.k_s off by +10 %, and returns offline.validation's figures for both.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.scenario import ScenarioStep
from roadheader_twin.core.simulate import run
from roadheader_twin.estimation import offline

FloatArray = npt.NDArray[np.float64]
BOOM_ERROR = 1.10  # the model's k_s against the machine's


@dataclass(frozen=True)
class TwinMeasurement:
    """The twin as the machine: the named channels with noise (n, n_out), their times, the true loads (n, 3)
    and bearing forces (n, 4) at those times."""

    y: FloatArray = field(repr=False)
    t: FloatArray = field(repr=False)
    true_force: FloatArray = field(repr=False)
    true_bearing: FloatArray = field(repr=False)
    sample_rate: float


def twin_measurement(config: TwinConfig, seed: int, duration: float, names: tuple[str, ...],
                     noise: float = 0.02, scenario: Sequence[ScenarioStep] = ()) -> TwinMeasurement:
    """Run the twin (its sensor noise off; `scenario`: its operating-point changes) and add white noise of
    `noise` x each channel's RMS. Times t are the run's (the warm-up included)."""
    machine = dataclasses.replace(config, sensor=dataclasses.replace(config.sensor, noise_density=0.0))
    result = run(machine, seed, duration, scenario=scenario)
    state, sensor = result.state(), result.sensor_block()
    if sensor is None:
        raise ValueError("the run produced no sensor samples")
    t_s = (sensor.first_index + np.arange(len(sensor))) / sensor.sample_rate
    keep = t_s >= config.integrator.warmup
    index = [c.name for c in sensor.channels]
    y = np.column_stack([sensor.data[index.index(n), keep] for n in names])
    rng = np.random.default_rng(10_000 + seed)
    y = y + noise * y.std(axis=0) * rng.standard_normal(y.shape)
    t = (state.first_index + np.arange(len(state))) * state.period
    true_f = np.column_stack([np.interp(t_s[keep], t, state.head_load[:, k]) for k in (1, 0, 3)])
    true_b = np.column_stack([np.interp(t_s[keep], t, state.bearing_force[:, k]) for k in range(4)])
    return TwinMeasurement(y, t_s[keep], true_f, true_b, sensor.sample_rate)


def measurement_part(m: TwinMeasurement, start_s: float, stop_s: float) -> TwinMeasurement:
    """The samples of m with start_s <= t < stop_s."""
    keep = (m.t >= start_s) & (m.t < stop_s)
    return TwinMeasurement(m.y[keep], m.t[keep], m.true_force[keep], m.true_bearing[keep], m.sample_rate)


def estimate_measurement(config: TwinConfig, m: TwinMeasurement, names: tuple[str, ...]) -> offline.Estimate:
    """The offline estimate of a TwinMeasurement with the model of `config`."""
    chosen = tuple(c for n in names for c in sensor_channels(config) if c.name == n)
    prepared = offline.prepare(config, chosen, m.sample_rate, offline.default_tuning(config, m.y, m.sample_rate))
    return offline.estimate_states(prepared, m.y, m.t, config, names)


def seed_study(config: TwinConfig, seed: int, duration: float, names: tuple[str, ...],
               noise: float = 0.02) -> dict[str, dict[str, Any]]:
    """{"exact": validation, "k_s+10%": validation} of one seed."""
    m = twin_measurement(config, seed, duration, names, noise)
    wrong = dataclasses.replace(config, shell=dataclasses.replace(config.shell, k_s=BOOM_ERROR * config.shell.k_s))
    return {label: offline.validation(estimate_measurement(model, m, names), m.true_force, m.true_bearing,
                                      m.sample_rate)
            for label, model in (("exact", config), ("k_s+10%", wrong))}
