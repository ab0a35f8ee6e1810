"""Healthy fp6 runs shared by the baseline and residual tests: a baseline from seeds 1-8 and held-out seeds.

The baseline asks for the 0.95 / 0.98 quantiles: 8 seeds x 20 s = 160 independent 1-s windows, enough for
0.98 (149 needed, monitor/baseline.required_windows) at a test's cost; held-out seeds 101 and 102 are never
part of it. Computed once per session, in this process (the sweep engine's in_process map).
"""

from __future__ import annotations

import pytest
from healthy_runs import ALERT_Q, BASELINE_SEEDS, DURATION_S, HELD_OUT, TRIP_Q

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.monitor.baseline import Baseline


@pytest.fixture(scope="session")
def healthy_baseline() -> Baseline:
    """The fp6 baseline of seeds 1-8 (20 s each)."""
    from roadheader_twin.sweep.baseline import BaselineRequest, compute_baseline, in_process
    from roadheader_twin.sweep.design import build_design

    request = BaselineRequest("fp6", (), DURATION_S, BASELINE_SEEDS, ALERT_Q, TRIP_Q)
    return compute_baseline(request, build_design("fp6"), in_process)


@pytest.fixture(scope="session")
def held_out_blocks() -> dict[int, list[SensorBlock]]:
    """The SensorBlocks (warm-up included, as a live monitor sees them) of the held-out seeds."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.core.simulate import run

    config = load_config("fp6")
    return {seed: run(config, seed, DURATION_S).sensor for seed in HELD_OUT}
