"""Shared pieces of the calibration tests: a synthetic measurement written by the twin, the CLI as a user runs it."""

from __future__ import annotations

import subprocess
from collections.abc import Mapping
from pathlib import Path

from twin_cli import run_twin

from roadheader_twin.analysis.spectra import resample_to
from roadheader_twin.core.channels import Channel, sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import run
from roadheader_twin.io.lms.uff import write_uff
from roadheader_twin.sweep.design import STEP_DEFAULT, format_value

# the "machine": parameters away from their defaults (fp6: V 0.5, alpha auto 97.2 1/s, xi_h 0.03, P_cut 260 kW)
TRUE_VALUES = {"load.V_Z": 0.4, "load.V_Y": 0.65, "load.alpha": 150.0, "rotor.xi_h": 0.05, "load.P_cut": 2.0e5}
SAMPLE_RATE = 2048.0  # Hz, a SCADAS rate
MEASUREMENT_SEED = 777  # not one of the calibration's seeds 1..N
# the twin's sensor channel -> the measurement's own channel name and point
MEASURED_NAMES = {"head.ax": ("CH01_bearing_x", "pt_a"), "head.ay": ("CH02_bearing_y", "pt_a"),
                  "spindle2.ax": ("CH03_spindle_x", "pt_b"), "spindle2.ay": ("CH04_spindle_y", "pt_b")}


def write_measurement(path: Path, duration: float, values: Mapping[str, float] = TRUE_VALUES) -> Path:
    """An ideal acquisition of the twin at `values` (its accelerations FIR-resampled to SAMPLE_RATE Hz), as UFF 58.

    Not the virtual accelerometer: its linear interpolation takes ~6 % off the PSD at 400 Hz, a quirk of the
    twin's sensor model that a SCADAS does not share (docs/calibration.md)."""
    overrides = [STEP_DEFAULT, *(f"{k}={format_value(v)}" for k, v in values.items())]
    result = run(load_config("fp6", overrides), MEASUREMENT_SEED, duration)
    assert result.diverged is None
    channels = []
    for channel in acceleration_channels(result.state(), result.warmup, sensor_channels(result.config)):
        if channel.name in MEASURED_NAMES:
            name, point = MEASURED_NAMES[channel.name]
            data, rate = resample_to(channel.data, channel.sample_rate, SAMPLE_RATE)
            channels.append(Channel(name, point, channel.direction, channel.unit, rate, 0.0, data))
    return write_uff(path, channels)


def map_arguments() -> list[str]:
    """--map TWIN=MEASURED for every measured channel."""
    out = []
    for twin, (name, _) in MEASURED_NAMES.items():
        out += ["--map", f"{twin}={name}"]
    return out


def twin(*args: str, timeout: float = 1200) -> subprocess.CompletedProcess[str]:
    """`roadheader-twin ARGS` run to its end (1200 s at most)."""
    return run_twin(*args, timeout=timeout)
