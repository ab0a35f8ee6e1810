"""sweep.task: a worker builds the model of a point once and its seeds share it, with rows bit for bit those of
a model built for every run."""

from __future__ import annotations

import math

import pytest
from sweep_helpers import deterministic, small_table

from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.simulate import run
from roadheader_twin.sweep import task


def test_the_seeds_of_a_point_share_one_read_only_model() -> None:
    table = small_table(seeds=(1, 2))
    task._rotor.cache_clear()
    rows = [task.evaluate_run(table.settings, spec) for spec in table.runs]
    info = task._rotor.cache_info()
    assert (info.misses, info.hits) == (2, 2)  # 2 points x 2 seeds: one model per point
    assert all(r["status"] == "ok" for r in rows)
    spec = table.runs[0]
    overrides = tuple(table.settings.run_overrides(spec.param_dict()))
    shared = task._rotor(table.settings.condition, overrides)
    with pytest.raises(ValueError, match="read-only"):
        shared.stiffness[0, 0] = 0.0
    # the same run with its own, freshly built model: every number equal
    config = task._config(table.settings.condition, overrides)
    alone = run(config, spec.seed, table.settings.duration, rotor=build_rotor(config))
    with_shared = run(config, spec.seed, table.settings.duration, rotor=shared)
    assert alone.state().q.tobytes() == with_shared.state().q.tobytes()
    again = task.evaluate_run(table.settings, spec)
    assert deterministic(again) == deterministic(rows[0])
    assert math.isfinite(rows[0]["head.ax.rms"]) and rows[0]["head.ax.rms"] > 0
