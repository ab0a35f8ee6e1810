"""What a calibration compares: the features of one record, computed the same way for twin and reference.

Per channel: the Table-2 statistics (max |a|, variance, RMS; E-T7) and the band-averaged PSD: the mean of a
Welch PSD (A-N8 conventions: FIR-decimated to 1 kHz, Hann, 50 % overlap, density scaling) over fractional-octave
bands. The twin's record is first FIR-resampled to the reference's sample rate when that is lower, so both
see the same bandwidth (a SCADAS record at 2048 Hz holds nothing above ~1 kHz).

The band grid: third-octave bands between BAND_LO_HZ and the top of the band the reference covers (at most
`integrator.control_band_hz`, 400 Hz: above it the accelerated step of step_control=period_error does not
resolve the dynamics), adjacent bands merged until each holds at least MIN_BINS Welch bins of both spectra.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from roadheader_twin.analysis.spectra import resample_to, welch_psd
from roadheader_twin.analysis.stats import array_stats
from roadheader_twin.core.channels import Channel, FloatArray, Spectrum

RESOLUTION_HZ = 0.5  # Welch resolution of the band PSDs (2 s segments: a 20 s record gives 19 averages)
BAND_LO_HZ = 1.5  # below it: f_r and its first harmonic, which 2 s segments cannot separate
BANDS_PER_OCTAVE = 3
MIN_BINS = 2
STATISTICS = ("rms", "max", "variance")


@dataclass(frozen=True)
class ChannelFeatures:
    """How one twin channel is measured: stats at `stats_rate_hz` (None: its own rate), bands (Hz edges)."""

    channel: str
    stats_rate_hz: float | None = None
    band_edges: tuple[float, ...] = ()
    max_window_s: float | None = None  # max |a| as the mean of the maxima of consecutive windows this long

    @property
    def n_bands(self) -> int:
        """Number of PSD bands (0: no spectral features)."""
        return max(0, len(self.band_edges) - 1)


@dataclass(frozen=True)
class FeatureSpec:
    """Everything a worker needs to measure a run: the channels and how each is measured."""

    channels: tuple[ChannelFeatures, ...]
    resolution_hz: float = RESOLUTION_HZ
    keep_psd: bool = field(default=False)  # also return the full Welch PSD (report figures)
    psd_resolution_hz: float = RESOLUTION_HZ  # of that full PSD
    boom_modes: tuple[str, ...] = ()  # also the boom modes' loaded frequencies (S-B1, boom.loaded_mode_frequencies)

    def names(self) -> tuple[str, ...]:
        """The twin channel names measured."""
        return tuple(c.channel for c in self.channels)


def band_means(spectrum: Spectrum, edges: Sequence[float]) -> FloatArray:
    """Mean PSD of the bins in each band [edges[i], edges[i+1]) (NaN for a band without bins)."""
    f, values = spectrum.frequencies, spectrum.values
    out = np.full(max(0, len(edges) - 1), np.nan)
    for i in range(len(out)):
        sel = (f >= edges[i]) & (f < edges[i + 1])
        if sel.any():
            out[i] = float(np.mean(values[sel]))
    return out


def bins_per_band(frequencies: FloatArray, edges: Sequence[float]) -> list[int]:
    """How many of `frequencies` fall in each band."""
    return [int(np.count_nonzero((frequencies >= lo) & (frequencies < hi))) for lo, hi in itertools.pairwise(edges)]


def band_grid(f_low: float, f_high: float, axes: Sequence[FloatArray]) -> tuple[float, ...]:
    """Third-octave edges in [f_low, f_high], merged until every band holds MIN_BINS bins of every axis."""
    if not f_high > f_low > 0:
        return ()
    n = math.floor(BANDS_PER_OCTAVE * math.log2(f_high / f_low) + 1e-9)
    edges = [f_low * 2.0 ** (k / BANDS_PER_OCTAVE) for k in range(n + 1)]
    if edges[-1] < f_high * (1 - 1e-9):
        edges.append(f_high)
    merged = [edges[0]]
    for edge in edges[1:]:
        if all(min(bins_per_band(axis, [merged[-1], edge])) >= MIN_BINS for axis in axes):
            merged.append(edge)
    if len(merged) >= 2 and merged[-1] < edges[-1]:  # the last, too-thin band joins its neighbour
        merged[-1] = edges[-1]
    return tuple(merged) if len(merged) >= 2 else ()


def windowed_max(data: FloatArray, sample_rate: float, window_s: float | None) -> float:
    """max |x| of a record, or the mean of the maxima of its consecutive `window_s` windows (the expected
    maximum of a record that long: a maximum grows with the record's length, so both sides use the same)."""
    n = len(data) if window_s is None else round(window_s * sample_rate)
    chunks = len(data) // n if 0 < n <= len(data) else 0
    if chunks <= 1:
        return float(np.max(np.abs(data)))
    return float(np.mean(np.max(np.abs(data[: chunks * n]).reshape(chunks, n), axis=1)))


def band_log_variance(edges: Sequence[float], duration_s: float, resolution_hz: float = RESOLUTION_HZ) -> FloatArray:
    """Variance of ln(band-mean Welch PSD) of a Gaussian record of `duration_s` (chi^2 statistics): 1 / (K B),
    K the Welch averages (50 % overlap, Hann: 1 + 2 * 0.167^2 less effective), B the bins / 1.5 (Hann ENBW).
    Only the shape over the bands is used (objective.pooled_scatter)."""
    segment_s = 1.0 / resolution_hz
    averages = max(1.0, 1.0 + (duration_s - segment_s) / (segment_s / 2.0))
    effective = averages / (1.0 + 2.0 * 0.167**2 * (1.0 - 1.0 / averages))
    bins = np.maximum(np.array(bins_per_band(twin_axis(resolution_hz), edges), dtype=np.float64) / 1.5, 1.0)
    return np.asarray(1.0 / (effective * bins), dtype=np.float64)


def twin_axis(resolution_hz: float = RESOLUTION_HZ, top_hz: float = 500.0) -> FloatArray:
    """The frequency axis of the twin's band PSD (Welch bins at `resolution_hz`)."""
    return np.arange(0.0, top_hz + resolution_hz / 2, resolution_hz)


def record_psd(channel: Channel, resolution_hz: float = RESOLUTION_HZ) -> Spectrum:
    """The Welch PSD behind the band features (A-N8 conventions at `resolution_hz`)."""
    return welch_psd(channel, resolution_hz=resolution_hz)


def measure_channel(channel: Channel, spec: ChannelFeatures, resolution_hz: float,
                    keep_psd: bool = False, psd_resolution_hz: float = RESOLUTION_HZ) -> dict[str, object]:
    """Features of one record: rms, max, variance (after resampling to stats_rate_hz) and band means."""
    data, rate = np.asarray(channel.data, dtype=np.float64), channel.sample_rate
    if spec.stats_rate_hz is not None and spec.stats_rate_hz < channel.sample_rate * (1 - 1e-9):
        data, rate = resample_to(data, channel.sample_rate, spec.stats_rate_hz)
    stats = array_stats(data)
    out: dict[str, object] = {"rms": stats.rms, "max": windowed_max(data, rate, spec.max_window_s),
                              "variance": stats.variance}
    if spec.n_bands or keep_psd:
        psd = record_psd(channel, resolution_hz)
        out["bands"] = band_means(psd, spec.band_edges).tolist() if spec.n_bands else []
        if keep_psd:
            if psd_resolution_hz != resolution_hz:
                psd = record_psd(channel, psd_resolution_hz)
            out["psd"] = psd.values.tolist()
            out["psd_hz"] = psd.frequencies.tolist()
    return out
