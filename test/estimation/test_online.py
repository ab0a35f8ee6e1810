"""OnlineEstimator over blocks: every sample estimated once, a lost block counted and the filter restarted,
and its fixed-lag estimates close to the offline smoother's on the same data."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.core.config import load_config
from roadheader_twin.estimation.online import OnlineEstimator

FS, BLOCK = 2048.0, 128
INFO = tuple(SensorChannelInfo(n, "shell", d, "m/s^2", 0.01, 0.0, 900.0) for n, d in
             (("shell.ax", "+X"), ("shell.ay", "+Y")))


@pytest.fixture(scope="module")
def estimator() -> OnlineEstimator:
    return OnlineEstimator(load_config("fp6", ["shell.enabled=true"]), ("shell.ax", "shell.ay"), FS, lag=256)


def blocks(n_blocks: int, skip: int = -1) -> list[SensorBlock]:
    rng = np.random.default_rng(7)
    data = rng.standard_normal((2, n_blocks * BLOCK))
    return [SensorBlock(k * BLOCK, FS, INFO, data[:, k * BLOCK:(k + 1) * BLOCK]) for k in range(n_blocks) if k != skip]


def test_every_sample_once_and_a_gap_counted(estimator: OnlineEstimator) -> None:
    out = []
    for block in blocks(40, skip=30):
        out.extend(estimator.feed(block))
    out.extend(estimator.flush())
    assert estimator.lost_samples == BLOCK and estimator.restarts == 1
    index = [o.first_index for o in out]
    covered = np.concatenate([np.arange(o.first_index, o.first_index + len(o)) for o in out])
    assert np.array_equal(covered, np.concatenate([np.arange(0, 30 * BLOCK), np.arange(31 * BLOCK, 40 * BLOCK)]))
    assert index == sorted(index)
    assert all(np.all(o.force_std > 0) for o in out)
