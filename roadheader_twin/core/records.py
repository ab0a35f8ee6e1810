"""The analysed record of a run: the rotor's channels with the warm-up (A-N5) removed.

One place for the cut, used by summary.json (simulate), by the simulate folder and bag readers (io.sources)
and through them by compare and export-uff.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.channels import Channel, SensorChannel
from roadheader_twin.core.dofs import XH, YH

BoolArray = npt.NDArray[np.bool_]


def analysed_window(state: StateBlock, warmup: float) -> tuple[BoolArray, float]:
    """Which samples lie at or after `warmup` s of sim time, and the time of the first of them in s."""
    t = (state.first_index + np.arange(len(state))) * state.period
    keep = t >= warmup - 1e-12
    return keep, float(t[keep][0]) if keep.any() else warmup


def acceleration_channels(
    state: StateBlock, warmup: float, sensors: tuple[SensorChannel, ...]
) -> list[Channel]:
    """The analysed acceleration channels (warm-up removed) at the rotor's output rate.

    sensors: the run's sensor points, channels.sensor_channels(config)."""
    keep, start = analysed_window(state, warmup)
    qdd = state.qdd[keep]
    return [
        Channel(s.name, s.point, s.direction, s.unit, 1.0 / state.period, start, s.values(qdd))
        for s in sensors
    ]


def motion_channels(state: StateBlock, warmup: float) -> dict[str, Channel]:
    """Displacement (m) and velocity (m/s) of the head, for phase portraits and Poincaré sections."""
    keep, start = analysed_window(state, warmup)
    rate = 1.0 / state.period
    out = {}
    for axis, dof in (("x", XH), ("y", YH)):
        direction = f"+{axis.upper()}"
        out[f"head.{axis}"] = Channel(f"head.{axis}", "head", direction, "m", rate, start, state.q[keep, dof].copy())
        out[f"head.v{axis}"] = Channel(
            f"head.v{axis}", "head", direction, "m/s", rate, start, state.qd[keep, dof].copy()
        )
    return out
