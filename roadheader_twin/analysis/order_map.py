"""Order tracking: an acceleration resampled on the head angle, so the head orders stay put while the speed ramps.

The head angle in revolutions is theta(t) = integral of f_r(t) dt (f_r in Hz: the measured speed of RotorState,
A-T1, or the operating point's speed, `roadheader_twin_msgs/OperatingPoint.speed_rpm / 60`), with f_r linear
between its samples. The signal is low-passed (zero phase, 8th-order Butterworth) at 1.25 x max_order x the
highest speed, so every order up to `max_order` passes at every speed, and interpolated at `samples_per_rev`
points per revolution (default: the power of 2 that puts that corner below 0.4 x the angle domain's Nyquist
order at the lowest speed, so nothing aliases), cut into
segments of `revs_per_segment` revolutions (50 % overlap), Hann-windowed and transformed: row i of the map is
the peak amplitude per order, A_k = 2 |sum w_n x_n e^{-j 2 pi k n / N}| / sum w_n, at orders
k / revs_per_segment (resolution 1 / revs_per_segment). A line at order m (m f_r(t) in Hz: the rotation
harmonics, the spline mesh z f_r of E-T5) stays in column m / resolution however f_r moves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import butter, sosfiltfilt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class OrderMap:
    """Rows: segments (centre time in s, mean f_r in Hz); columns: orders; amplitude in the signal's unit."""

    t_s: FloatArray
    speed_hz: FloatArray
    orders: FloatArray
    amplitude: FloatArray  # (segments, orders), peak amplitude

    def column(self, order: float) -> int:
        """Index of the column nearest `order`."""
        return int(np.argmin(np.abs(self.orders - order)))


def head_angle_rev(t_s: FloatArray, speed_t_s: FloatArray, speed_hz: FloatArray) -> FloatArray:
    """Revolutions turned from speed_t_s[0] to each t_s: the exact integral of the piecewise-linear f_r (held
    constant outside its samples)."""
    ts, fs = np.asarray(speed_t_s, dtype=np.float64), np.asarray(speed_hz, dtype=np.float64)
    if ts.size == 1:
        return np.asarray((np.asarray(t_s) - ts[0]) * fs[0], dtype=np.float64)
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (fs[1:] + fs[:-1]) * np.diff(ts))])
    t = np.asarray(t_s, dtype=np.float64)
    k = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, ts.size - 2)
    dt = t - ts[k]
    slope = (fs[k + 1] - fs[k]) / (ts[k + 1] - ts[k])
    angle = cumulative[k] + fs[k] * dt + 0.5 * slope * dt * dt
    before, after = t < ts[0], t > ts[-1]
    angle[before] = (t[before] - ts[0]) * fs[0]
    angle[after] = cumulative[-1] + (t[after] - ts[-1]) * fs[-1]
    return np.asarray(angle, dtype=np.float64)


def order_map(
    x: FloatArray,
    sample_rate: float,
    t0_s: float,
    speed_t_s: FloatArray,
    speed_hz: FloatArray,
    *,
    samples_per_rev: int | None = None,
    revs_per_segment: int = 4,
    max_order: float = 64.0,
) -> OrderMap:
    """The order map of one channel `x` (samples from t0_s at sample_rate Hz) for the head speed f_r(t)."""
    x = np.asarray(x, dtype=np.float64)
    if np.any(np.asarray(speed_hz) <= 0):
        raise ValueError("order tracking needs a head speed > 0 throughout")
    t = t0_s + np.arange(x.size) / sample_rate
    theta = head_angle_rev(t, np.asarray(speed_t_s), np.asarray(speed_hz))
    cutoff_hz = 1.25 * max_order * float(np.max(speed_hz))
    if samples_per_rev is None:
        samples_per_rev = max(64, 1 << int(np.ceil(np.log2(2.5 * cutoff_hz / float(np.min(speed_hz))))))
    if cutoff_hz < 0.45 * sample_rate:
        x = sosfiltfilt(butter(8, cutoff_hz, fs=sample_rate, output="sos"), x)
    grid = np.arange(theta[0], theta[-1], 1.0 / samples_per_rev)
    resampled = np.interp(grid, theta, x)
    n = samples_per_rev * revs_per_segment
    hop = n // 2
    starts = range(0, max(resampled.size - n + 1, 0), hop)
    window = np.hanning(n + 1)[:n]
    orders = np.arange(n // 2 + 1) / revs_per_segment
    keep = orders <= max_order
    rows, centres = [], []
    for s in starts:
        segment = resampled[s : s + n]
        spectrum = np.fft.rfft((segment - segment.mean()) * window)
        rows.append(2.0 * np.abs(spectrum[keep]) / window.sum())
        centres.append(grid[s + n // 2])
    centre_t = np.interp(np.asarray(centres), theta, t) if centres else np.zeros(0)
    speed = np.interp(centre_t, np.asarray(speed_t_s), np.asarray(speed_hz))
    amplitude = np.asarray(rows) if rows else np.zeros((0, int(keep.sum())))
    return OrderMap(centre_t, speed, orders[keep], amplitude)
