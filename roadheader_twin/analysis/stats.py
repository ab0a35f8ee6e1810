"""Time-domain statistics of a channel, as in the paper's Table 2 (A-N8, E-T7).

max |a| in unit, variance in unit^2 (population, ddof = 0, mean removed), RMS ("valid value", E-T7) in unit
(root of the mean square, mean included). Table 2 satisfies variance = RMS^2 because the accelerations
have zero mean. The optional variant applies a zero-phase low-pass first (A-N8: 300 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from roadheader_twin.core.channels import Channel, FloatArray

DEFAULT_LOWPASS_HZ = 300.0  # A-N8
LOWPASS_ORDER = 4  # Butterworth order per pass; sosfiltfilt doubles it (-48 dB/octave) at zero phase


@dataclass(frozen=True)
class ChannelStats:
    """Table-2 figures of one channel: max |x|, variance, RMS (unit, unit^2, unit); n samples."""

    max_abs: float
    variance: float
    rms: float
    mean: float
    n: int


def lowpass_zero_phase(
    data: FloatArray, sample_rate: float, cutoff_hz: float, order: int = LOWPASS_ORDER
) -> FloatArray:
    """Butterworth low-pass run forward and backward (zero phase, -6 dB at `cutoff_hz`)."""
    nyquist = sample_rate / 2.0
    if not 0.0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff {cutoff_hz} Hz must lie in (0, {nyquist}) Hz")
    sos = signal.butter(order, cutoff_hz, btype="low", fs=sample_rate, output="sos")
    return np.asarray(signal.sosfiltfilt(sos, data), dtype=np.float64)


def array_stats(data: FloatArray) -> ChannelStats:
    """Statistics of a plain array (see module docstring)."""
    x = np.asarray(data, dtype=np.float64)
    if x.size == 0:
        raise ValueError("empty record")
    return ChannelStats(
        max_abs=float(np.max(np.abs(x))),
        variance=float(np.var(x)),
        rms=float(np.sqrt(np.mean(x * x))),
        mean=float(np.mean(x)),
        n=int(x.size),
    )


def channel_stats(channel: Channel, *, lowpass_hz: float | None = None) -> ChannelStats:
    """Table-2 statistics of `channel`, optionally after the zero-phase low-pass at `lowpass_hz`.

    A cutoff at or above Nyquist leaves the data unfiltered (the record holds nothing above it)."""
    data = channel.data
    if lowpass_hz is not None and lowpass_hz < channel.sample_rate / 2.0:
        data = lowpass_zero_phase(data, channel.sample_rate, lowpass_hz)
    return array_stats(data)
