"""Accuracy-controlled step: the largest Newmark step that resolves the modes that matter.

Average acceleration is unconditionally stable; its only error on a linear mode is the period elongation
(w dt)^2 / 12. With `integrator.step_control: period_error` the step is the largest load.dt / k (it must divide
the load step, A-N2) for which every linearised mode below `control_band_hz` keeps that error under
`period_error`; the recorded interval stays as close as possible to the configured one (A-N7). The modes above
the band (the 1.56 kHz spline mode) are then integrated stably but with a longer period; docs/BENCHMARKS.md
measures what that does to the head RMS.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

from roadheader_twin.core.config import TwinConfig

if TYPE_CHECKING:
    from roadheader_twin.core.model.rotor import Rotor


def controlled_step(config: TwinConfig, rotor: Rotor | None = None) -> tuple[float, int]:
    """(dt in s, output_every) chosen by the period-error criterion."""
    # the model is imported here, not at the top: every node resolves its step at start (ros/params.py), and
    # the accelerometer, the recorder and the player would otherwise load numba and scipy.linalg for nothing
    from roadheader_twin.core.model.modes import modal_analysis
    from roadheader_twin.core.model.rotor import build_rotor

    integ = config.integrator
    rotor = rotor if rotor is not None else build_rotor(config)
    band = [m.frequency_hz for m in modal_analysis(rotor).modes if m.frequency_hz <= integ.control_band_hz]
    omega_max = 2.0 * math.pi * max(band) if band else 0.0
    limit = math.sqrt(12.0 * integ.period_error) / omega_max if omega_max > 0 else config.load.dt
    k = max(1, math.ceil(config.load.dt / limit - 1e-12))
    dt = config.load.dt / k
    output_interval = integ.dt * integ.output_every
    return dt, max(1, round(output_interval / dt))


def resolve_step(config: TwinConfig, rotor: Rotor | None = None) -> TwinConfig:
    """The configuration with the step the run will use (unchanged for step_control: fixed)."""
    if config.integrator.step_control == "fixed":
        return config
    dt, every = controlled_step(config, rotor)
    return dataclasses.replace(
        config, integrator=dataclasses.replace(config.integrator, dt=dt, output_every=every, step_control="fixed")
    )
