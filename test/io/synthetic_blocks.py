"""Synthetic blocks for the io tests and the benchmark: random numpy data, no simulation."""

from __future__ import annotations

import numpy as np

from roadheader_twin.core.blocks import N_DOF, LoadBlock, SensorBlock, SensorChannelInfo, StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config

LOAD_PERIOD = 0.25e-3  # s (A-N2)
STATE_PERIOD = 100e-6  # s (A-N7)
SENSOR_RATE = 2048.0  # Hz
N_PICKS = 38

CHANNELS = tuple(
    SensorChannelInfo(c.name, c.point, c.direction, c.unit, 0.01, 1e-3, 800.0)
    for c in sensor_channels(load_config("fp6"))
)


def load_block(first_index: int, n: int, rng: np.random.Generator) -> LoadBlock:
    """A LoadBlock of n random samples."""
    return LoadBlock(
        first_index=first_index,
        period=LOAD_PERIOD,
        ra=rng.normal(2e4, 3e3, n),
        rb=rng.normal(1e4, 2e3, n),
        rc=rng.normal(5e3, 1e3, n),
        m=rng.normal(3e4, 4e3, n),
        engaged=rng.integers(0, N_PICKS, n).astype(np.uint16),
        z_factor=rng.random((n, N_PICKS), dtype=np.float32),
        y_factor=rng.random((n, N_PICKS), dtype=np.float32),
    )


def state_block(first_index: int, n: int, rng: np.random.Generator) -> StateBlock:
    """A StateBlock of n random samples."""
    return StateBlock(
        first_index=first_index,
        period=STATE_PERIOD,
        q=rng.normal(0, 1e-4, (n, N_DOF)),
        qd=rng.normal(0, 1e-2, (n, N_DOF)),
        qdd=rng.normal(0, 1.0, (n, N_DOF)),
        bearing_force=rng.normal(0, 1e4, (n, 4)),
        head_load=rng.normal(0, 1e4, (n, 4)),
        newton_iterations=rng.integers(1, 6, n).astype(np.uint8),
    )


def sensor_block(first_index: int, n: int, rng: np.random.Generator) -> SensorBlock:
    """A SensorBlock of the twin's 7 channels, n random samples each."""
    return SensorBlock(first_index, SENSOR_RATE, CHANNELS, rng.normal(0, 5.0, (len(CHANNELS), n)))


def run_blocks(
    duration_s: float, seed: int = 1, load_n: int = 400, state_n: int = 1000, sensor_n: int = 128
) -> tuple[list[LoadBlock], list[StateBlock], list[SensorBlock]]:
    """Whole-run block lists covering `duration_s` of sim time (block sizes as the live twin uses)."""
    rng = np.random.default_rng(seed)

    def count(period: float, n: int) -> int:
        return max(1, round(duration_s / period / n))

    loads = [load_block(i * load_n, load_n, rng) for i in range(count(LOAD_PERIOD, load_n))]
    states = [state_block(i * state_n, state_n, rng) for i in range(count(STATE_PERIOD, state_n))]
    sensors = [sensor_block(i * sensor_n, sensor_n, rng) for i in range(count(1 / SENSOR_RATE, sensor_n))]
    return loads, states, sensors
