"""Welch power spectral density of a channel, LMS "PSD" convention (A-N8).

Conventions
-----------
* One-sided density in unit^2/Hz (scipy `scaling="density"`): each segment's periodogram is divided by
  fs * sum(w^2). That is the Hann *energy* (RMS) correction: the PSD integrates to the mean square of the
  (segment-mean-removed) signal, whatever the window (Parseval). A sine of amplitude A therefore shows
  A^2/2 spread over the window's noise bandwidth, 1.5 bins for Hann, so its peak density is
  A^2/2 / (1.5 * df), not A^2/2 / df (HANN_ENBW_BINS).
* A-N8 default: FIR anti-alias and decimate to 1 kHz (polyphase, linear phase, delay-compensated),
  Hann window, nperseg = 4 s (df = 0.25 Hz), 50 % overlap; 20 s of record gives 9 averages.
* dB: 10*log10(PSD / P_ref) with P_ref = 1 unit^2/Hz, i.e. 0 dB = 1 (m/s^2)^2/Hz for accelerations.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy import signal

from roadheader_twin.core.channels import Channel, FloatArray, Spectrum

DEFAULT_DECIMATE_HZ = 1000.0  # A-N8
DEFAULT_RESOLUTION_HZ = 0.25  # A-N8: nperseg = 4 s
DEFAULT_OVERLAP = 0.5  # A-N8
HANN_ENBW_BINS = 1.5  # equivalent noise bandwidth of the Hann window, in bins
DB_REFERENCE = 1.0  # unit^2/Hz for 0 dB


def psd_unit(unit: str) -> str:
    """PSD unit for a channel unit: "m/s^2" -> "(m/s^2)^2/Hz"."""
    return f"({unit})^2/Hz"


def db_reference_text(unit: str = "m/s^2") -> str:
    """Human-readable dB reference, stated on every plot and table."""
    return f"dB = 10*log10(PSD / 1 {psd_unit(unit)})"


def to_db(values: FloatArray, reference: float = DB_REFERENCE) -> FloatArray:
    """10*log10(values / reference); zeros map to -inf-free floor of 1e-300."""
    return np.asarray(10.0 * np.log10(np.maximum(values, 1e-300) / reference), dtype=np.float64)


def _resample_ratio(sample_rate: float, target_hz: float) -> Fraction | None:
    """up/down of `resample_to`, None when it leaves the data alone (`sample_rate` <= `target_hz`)."""
    if sample_rate <= target_hz * (1.0 + 1e-12):
        return None
    return Fraction(target_hz / sample_rate).limit_denominator(10000)


def resampled_size(n_samples: int, sample_rate: float, target_hz: float) -> tuple[int, float]:
    """(samples, rate) that `resample_to` returns for a record of `n_samples` at `sample_rate`."""
    ratio = _resample_ratio(sample_rate, target_hz)
    if ratio is None:
        return n_samples, sample_rate
    up, down = ratio.numerator, ratio.denominator
    return -(-n_samples * up // down), sample_rate * up / down  # resample_poly: ceil(n * up / down)


def resample_to(data: FloatArray, sample_rate: float, target_hz: float) -> tuple[FloatArray, float]:
    """FIR anti-alias filter and resample to `target_hz` (rational ratio, polyphase, zero delay).

    Returns (data, new rate). Nothing happens if `sample_rate` <= `target_hz`."""
    ratio = _resample_ratio(sample_rate, target_hz)
    if ratio is None:
        return data, sample_rate
    out = signal.resample_poly(data, ratio.numerator, ratio.denominator, window=("kaiser", 8.0))
    return np.asarray(out, dtype=np.float64), sample_rate * ratio.numerator / ratio.denominator


def segment_length(
    n_samples: int,
    sample_rate: float,
    *,
    nperseg: int | None = None,
    resolution_hz: float | None = None,
    n_averages: int | None = None,
    overlap: float = DEFAULT_OVERLAP,
) -> int:
    """Welch segment length in samples from exactly one of nperseg / resolution_hz / n_averages.

    With none given, A-N8's 0.25 Hz. K averages at overlap o need L*(1 + (K-1)*(1-o)) <= N samples.
    The result is clamped to the record length."""
    given = [v is not None for v in (nperseg, resolution_hz, n_averages)]
    if sum(given) > 1:
        raise ValueError("give at most one of nperseg, resolution_hz, n_averages")
    if nperseg is not None:
        length = int(nperseg)
    elif n_averages is not None:
        if n_averages < 1:
            raise ValueError(f"n_averages must be >= 1, got {n_averages}")
        length = int(np.floor(n_samples / (1.0 + (n_averages - 1) * (1.0 - overlap))))
    else:
        res = DEFAULT_RESOLUTION_HZ if resolution_hz is None else resolution_hz
        if res <= 0.0:
            raise ValueError(f"resolution_hz must be > 0, got {res}")
        length = round(sample_rate / res)
    if length < 2:
        raise ValueError(f"segment length {length} is too short")
    return min(length, n_samples)


def n_segments(n_samples: int, nperseg: int, overlap: float = DEFAULT_OVERLAP) -> int:
    """Number of Welch averages scipy takes for this record."""
    step = nperseg - int(nperseg * overlap)
    return 1 + (n_samples - nperseg) // step


def welch_psd(
    channel: Channel,
    *,
    nperseg: int | None = None,
    resolution_hz: float | None = None,
    n_averages: int | None = None,
    overlap: float = DEFAULT_OVERLAP,
    decimate_to_hz: float | None = DEFAULT_DECIMATE_HZ,
) -> Spectrum:
    """One-sided Welch PSD of `channel` in unit^2/Hz (Hann, density scaling, mean removed per segment).

    Defaults are A-N8. `decimate_to_hz=None` keeps the original rate (Nyquist = fs/2)."""
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    data, fs = np.asarray(channel.data, dtype=np.float64), channel.sample_rate
    if decimate_to_hz is not None:
        data, fs = resample_to(data, fs, decimate_to_hz)
    length = segment_length(
        len(data), fs, nperseg=nperseg, resolution_hz=resolution_hz, n_averages=n_averages, overlap=overlap
    )
    freqs, pxx = signal.welch(
        data, fs=fs, window="hann", nperseg=length, noverlap=int(length * overlap), scaling="density"
    )
    return Spectrum(
        name=channel.name,
        point=channel.point,
        direction=channel.direction,
        unit=psd_unit(channel.unit),
        frequencies=np.asarray(freqs, dtype=np.float64),
        values=np.asarray(pxx, dtype=np.float64),
        kind="psd",
    )
