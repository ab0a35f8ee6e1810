"""The validation study of the inverse twin (docs/estimation.md, issue 17 section 4): the twin as the machine.

`seed_study(config, seed, duration, names, noise)` runs the twin (random loads, the given seed), adds white
noise of `noise` x each channel's RMS to its sensor channels (the virtual accelerometer's own noise switched
off first), estimates from the named channels only, with the exact model and with the model's boom stiffness
shell.k_s off by +10 %, and returns offline.validation's figures for both.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from roadheader_twin.channels import sensor_channels
from roadheader_twin.config import TwinConfig
from roadheader_twin.estimation import offline
from roadheader_twin.simulate import run

BOOM_ERROR = 1.10  # the model's k_s against the machine's


def seed_study(config: TwinConfig, seed: int, duration: float, names: tuple[str, ...],
               noise: float = 0.02) -> dict[str, dict[str, Any]]:
    """{"exact": validation, "k_s+10%": validation} of one seed."""
    machine = dataclasses.replace(config, sensor=dataclasses.replace(config.sensor, noise_density=0.0))
    result = run(machine, seed, duration)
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
    wrong = dataclasses.replace(config, shell=dataclasses.replace(config.shell, k_s=BOOM_ERROR * config.shell.k_s))
    out = {}
    for label, model_config in (("exact", config), ("k_s+10%", wrong)):
        chosen = tuple(c for n in names for c in sensor_channels(model_config) if c.name == n)
        tuning = offline.default_tuning(model_config, y, sensor.sample_rate)
        prepared = offline.prepare(model_config, chosen, sensor.sample_rate, tuning)
        estimate = offline.estimate_states(prepared, y, t_s[keep], model_config, names)
        out[label] = offline.validation(estimate, true_f, true_b, sensor.sample_rate)
    return out
