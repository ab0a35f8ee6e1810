"""A sampled measurement channel and a spectrum: one representation for the twin's output and imported LMS data."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config.resolved_channels import SensorChannel, cantilever_shape, point_terms, sensor_channels

FloatArray = npt.NDArray[np.float64]

__all__ = ["Channel", "FloatArray", "SensorChannel", "Spectrum", "cantilever_shape", "point_terms", "sensor_channels"]


@dataclass(frozen=True)
class Channel:
    """A uniformly sampled channel.

    name: e.g. "head.ax"; point: measurement point id ("head", "spindle2", "cutting_arm");
    direction: LMS-style "+X", "+Y", "+Z", "+RZ"; unit: "m/s^2", "rad/s^2", "(m/s^2)^2/Hz";
    sample_rate in Hz; start_time in s (sim time or acquisition time); data in `unit`.
    """

    name: str
    point: str
    direction: str
    unit: str
    sample_rate: float
    start_time: float
    data: FloatArray = field(repr=False)

    @property
    def duration(self) -> float:
        """Length of the record in s."""
        return float(len(self.data)) / self.sample_rate

    def times(self) -> FloatArray:
        """Sample times in s."""
        return self.start_time + np.arange(len(self.data), dtype=np.float64) / self.sample_rate


@dataclass(frozen=True)
class Spectrum:
    """A one-sided spectrum at even or uneven frequencies.

    frequencies in Hz; values in `unit` (a PSD is "(m/s^2)^2/Hz"); point/direction as in `Channel`;
    kind: "psd" (power spectral density, UFF function type 9) or "autopower" (UFF type 2).
    """

    name: str
    point: str
    direction: str
    unit: str
    frequencies: FloatArray = field(repr=False)
    values: FloatArray = field(repr=False)
    kind: str = "psd"

    @property
    def resolution(self) -> float:
        """Frequency spacing in Hz (first interval)."""
        return float(self.frequencies[1] - self.frequencies[0]) if len(self.frequencies) > 1 else 0.0
