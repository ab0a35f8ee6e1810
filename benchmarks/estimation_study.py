"""Validation study of the inverse twin (docs/estimation.md): the twin as the machine, unseen seeds, random
loads, 2 % sensor noise, only the named channels; the same with the model's boom stiffness off by 10 %.

    python benchmarks/estimation_study.py --seeds 21,22,23 --duration 8 [--channels shell.ax,shell.ay]

Prints one JSON line per seed and model: correlation and RMS error per load axis (0.5-50 Hz), bearing-force
RMS ratio, L10 consumption ratio.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from roadheader_twin.config import load_config
from roadheader_twin.estimation import offline
from roadheader_twin.simulate import run


def main() -> None:
    """Run the study."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", default="21,22,23")
    parser.add_argument("--duration", type=float, default=8.0)
    parser.add_argument("--channels", default="shell.ax,shell.ay")
    parser.add_argument("--noise", type=float, default=0.02)
    args = parser.parse_args()
    names = tuple(args.channels.split(","))
    config = load_config("fp6", ["shell.enabled=true", "sensor.noise_density=0"])
    wrong = dataclasses.replace(config, shell=dataclasses.replace(config.shell, k_s=1.1 * config.shell.k_s))
    for seed in (int(s) for s in args.seeds.split(",")):
        result = run(config, seed, args.duration)
        state, sensor = result.state(), result.sensor_block()
        assert sensor is not None
        t_s = (sensor.first_index + np.arange(len(sensor))) / sensor.sample_rate
        keep = t_s >= config.integrator.warmup
        rng = np.random.default_rng(10_000 + seed)
        index = [c.name for c in sensor.channels]
        y = np.column_stack([sensor.data[index.index(n), keep] for n in names])
        y = y + args.noise * y.std(axis=0) * rng.standard_normal(y.shape)
        t = (state.first_index + np.arange(len(state))) * state.period
        true_f = np.column_stack([np.interp(t_s[keep], t, state.head_load[:, k]) for k in (1, 0, 3)])
        true_b = np.column_stack([np.interp(t_s[keep], t, state.bearing_force[:, k]) for k in range(4)])
        for label, model_config in (("exact", config), ("k_s+10%", wrong)):
            chosen = tuple(c for n in names for c in offline.sensor_channels(model_config) if c.name == n)
            tuning = offline.default_tuning(model_config, y, sensor.sample_rate)
            prepared = offline.prepare(model_config, chosen, sensor.sample_rate, tuning)
            est = offline.estimate_states(prepared, y, t_s[keep], model_config, names)
            v = offline.validation(est, true_f, true_b, sensor.sample_rate)
            print(json.dumps({"seed": seed, "model": label, **v}), flush=True)


if __name__ == "__main__":
    main()
