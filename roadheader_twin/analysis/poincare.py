"""Phase portraits (x vs dx/dt) and once-per-revolution Poincaré sections (paper Figures 5-6).

The section samples the state at t_k = t0 + k / f_r (one point per head revolution, the paper's "*"),
with the state linearly interpolated between samples. Units follow the channels (m and m/s for head.x,
head.vx).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadheader_twin.core.channels import Channel, FloatArray


@dataclass(frozen=True)
class PhaseSection:
    """Phase portrait (x, v) and Poincaré points (xk, vk) at times tk (s)."""

    x: FloatArray
    v: FloatArray
    tk: FloatArray
    xk: FloatArray
    vk: FloatArray

    def spread(self) -> float:
        """Largest distance of a section point from the section centroid, in the units of (x, v) scaled
        each by its own portrait range (dimensionless; 0 for a period-1 motion)."""
        if self.xk.size == 0:
            return float("nan")
        sx = float(np.ptp(self.x)) or 1.0
        sv = float(np.ptp(self.v)) or 1.0
        d = np.hypot((self.xk - self.xk.mean()) / sx, (self.vk - self.vk.mean()) / sv)
        return float(np.max(d))


def velocity_from_displacement(x: Channel) -> Channel:
    """dx/dt by second-order central differences (for when only a displacement channel exists)."""
    v = np.gradient(x.data, 1.0 / x.sample_rate)
    return Channel(
        name=f"{x.name}.dt",
        point=x.point,
        direction=x.direction,
        unit=f"{x.unit}/s",
        sample_rate=x.sample_rate,
        start_time=x.start_time,
        data=np.asarray(v, dtype=np.float64),
    )


def section_times(t_start: float, t_end: float, rotation_hz: float, t0: float | None = None) -> FloatArray:
    """t_k = t0 + k / f_r inside [t_start, t_end]; t0 defaults to t_start."""
    if rotation_hz <= 0.0:
        raise ValueError(f"rotation frequency must be > 0, got {rotation_hz}")
    origin = t_start if t0 is None else t0
    k_lo = int(np.ceil((t_start - origin) * rotation_hz - 1e-9))
    k_hi = int(np.floor((t_end - origin) * rotation_hz + 1e-9))
    return np.asarray(origin + np.arange(k_lo, k_hi + 1) / rotation_hz, dtype=np.float64)


def phase_section(
    x: Channel, v: Channel | None, rotation_hz: float, *, t0: float | None = None
) -> PhaseSection:
    """Phase portrait of (x, v) and its Poincaré section once per revolution at `rotation_hz` Hz.

    `v` None: differentiate `x`. Both channels must share rate and start time."""
    vel = velocity_from_displacement(x) if v is None else v
    if vel.sample_rate != x.sample_rate or vel.start_time != x.start_time or len(vel.data) != len(x.data):
        raise ValueError(f"{x.name} and {vel.name} are not sampled alike")
    t = x.times()
    tk = section_times(float(t[0]), float(t[-1]), rotation_hz, t0)
    return PhaseSection(
        x=x.data,
        v=vel.data,
        tk=tk,
        xk=np.asarray(np.interp(tk, t, x.data), dtype=np.float64),
        vk=np.asarray(np.interp(tk, t, vel.data), dtype=np.float64),
    )
