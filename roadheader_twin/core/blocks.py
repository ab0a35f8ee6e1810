"""Blocks of samples that travel between the twin's stages (and, one per message, over DDS).

A block is stamped at its first sample; sample k of a block is at `t0 + k * period`. `first_index` counts
samples since the start of the run, so blocks of any size concatenate into the same record. No ROS here.
The DOF vector (N_DOF, DOF_NAMES) is model.dofs's, re-exported for the message and bag code.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import DOF_NAMES, N_DOF

__all__ = ["DOF_NAMES", "LOAD_BLOCK_SAMPLES", "N_DOF", "LoadBlock", "SensorBlock", "SensorChannelInfo", "StateBlock"]

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]

LOAD_BLOCK_SAMPLES = 400  # load samples per block: 0.1 s at 0.25 ms, one CuttingLoad message (offline and ROS)


@dataclass(frozen=True)
class LoadBlock:
    """Cutting loads at the load step (A-N2). ra, rb, rc in N, m in N*m (eqs 9-12) at nominal angles
    (phi_h = 0); z_factor / y_factor: per-pick random factors Z_i/Zbar_i, Y_i/Ybar_i, float32 (A-N4),
    shape (n, n_picks)."""

    first_index: int
    period: float
    ra: FloatArray = field(repr=False)
    rb: FloatArray = field(repr=False)
    rc: FloatArray = field(repr=False)
    m: FloatArray = field(repr=False)
    engaged: npt.NDArray[np.uint16] = field(repr=False)
    z_factor: Float32Array = field(repr=False)
    y_factor: Float32Array = field(repr=False)

    def __len__(self) -> int:
        return int(self.ra.shape[0])

    @property
    def t0(self) -> float:
        """Sim time of the first sample in s."""
        return self.first_index * self.period


@dataclass(frozen=True)
class StateBlock:
    """Rotor states at the output interval (A-N7). q/qd/qdd shape (n, 9) in m, rad and their rates;
    bearing_force (n, 4): Fx1, Fy1, Fx2, Fy2 in N; head_load (n, 4): Ra, Rb, Rc in N and M in N*m as
    applied (with phi_h, A-N3); newton_iterations (n,): most iterations in each output interval."""

    first_index: int
    period: float
    q: FloatArray = field(repr=False)
    qd: FloatArray = field(repr=False)
    qdd: FloatArray = field(repr=False)
    bearing_force: FloatArray = field(repr=False)
    head_load: FloatArray = field(repr=False)
    newton_iterations: npt.NDArray[np.uint8] = field(repr=False)

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def t0(self) -> float:
        """Sim time of the first sample in s."""
        return self.first_index * self.period


@dataclass(frozen=True)
class SensorChannelInfo:
    """What an LMS channel table says of one virtual accelerometer channel."""

    name: str
    point: str
    direction: str
    unit: str
    sensitivity: float  # V per unit, recorded only
    noise_density: float  # unit / sqrt(Hz)
    cutoff_hz: float  # anti-alias low-pass corner


@dataclass(frozen=True)
class SensorBlock:
    """Virtual accelerometer samples, channel-major data of shape (n_channels, n)."""

    first_index: int
    sample_rate: float
    channels: tuple[SensorChannelInfo, ...]
    data: FloatArray = field(repr=False)

    def __len__(self) -> int:
        return int(self.data.shape[1])

    @property
    def t0(self) -> float:
        """Sim time of the first sample in s."""
        return self.first_index / self.sample_rate
