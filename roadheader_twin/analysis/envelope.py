"""Envelope analysis of a vibration channel: squared-envelope spectrum, fast kurtogram, bearing defect lines.

What a condition-monitoring engineer does to find a rolling-bearing defect (docs/faults.md, "Envelope analysis"):
each roller passing a dent excites the structure's resonances at a few kHz; the impacts repeat at the defect
frequency, so the *envelope* of the resonance band carries that frequency even where the raw spectrum shows nothing.

* Band-pass + Hilbert in one step (`band_envelope`): the record (linear trend removed) is Fourier transformed
  once, the bins of the band [lo, hi) are kept, doubled (one-sided -> analytic) and moved to base band, and a
  short inverse FFT gives the complex envelope c(t) at a reduced rate. |c(t)| is the Hilbert envelope of the
  zero-phase ideal band-pass of x (|c| is unchanged by the shift to base band). The filter is circular: the
  record is taken as one period (the trend removal keeps the wrap-around jump small).
* Envelope spectrum (`envelope_spectrum`): the Welch-averaged spectrum of the *squared* envelope |c|^2, mean
  removed, Hann window, 50 % overlap, amplitude-correct scaling: a line A cos(2 pi f t) in |c|^2 shows with
  peak A (in unit^2), bin-centred. The squared envelope is the one Randall & Antoni (2011, "Rolling element
  bearing diagnostics -- a tutorial", MSSP 25) recommend: it is the spectral correlation of the band, it adds
  no spurious components the way the square root of |c| does, and Welch averaging makes the noise floor a
  chi-square variable with known spread, so a line's level above the median has a false-alarm rate.
* Fast kurtogram (`fast_kurtogram`, Antoni 2007, "Fast computation of the kurtogram for the detection of
  transient faults", MSSP 21): the spectral kurtosis K = <|c|^4> / <|c|^2>^2 - 2 of the complex envelope of
  every band of the 1/3-binary tree: level k splits [0, fs/2] into 2^k bands, the level k + log2(3) - 1
  (printed k + 0.6) between into 3 * 2^(k-1). K is 0 for Gaussian noise, -1 for a sine and large for a
  band dominated by repeated transients; the best band is the one of highest K. The filters here are ideal
  FFT bands on that tree in place of Antoni's quasi-analytic FIR pairs: same bands, no transition-band leakage,
  one forward FFT and one short inverse FFT per band (O(N log N) per level).
* Lines (`envelope_lines`): BPFO, BPFI with its +-f_r sidebands (an inner-race dent passes the load zone once
  per revolution), BSF and FTF of each bearing (model.signatures.defect_frequencies, eq 15, A-B1).
* Levels (`line_level`): 20 log10 of the largest amplitude within +-tol of the line over the median of the
  envelope spectrum around it (dB; 0 dB is the noise floor's median).

Pure numpy/scipy, no ROS. Frequencies in Hz, times in s, amplitudes in the channel's unit squared.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
import numpy.typing as npt
from scipy import fft as sp_fft
from scipy import signal

from roadheader_twin.core.model.bearing_frequencies import defect_frequencies

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

DEFAULT_RESOLUTION_HZ = 0.25  # Hz, as the PSD (A-N8): resolves the +-f_r sidebands at 55 r/min (0.92 Hz)
DEFAULT_OVERLAP = 0.5
DEFAULT_FLOOR_HALF_WIDTH_HZ = 5.0  # Hz, the median of the envelope spectrum is taken within +-this of a line
MIN_BAND_SAMPLES = 32  # the finest kurtogram band keeps at least this many envelope samples
MAX_LEVELS = 8  # default depth of the kurtogram (finest band: fs / 512)


class EnvelopeSpectrum(NamedTuple):
    """Squared-envelope spectrum: frequencies (Hz) and peak amplitude per bin (channel unit^2)."""

    freq_hz: FloatArray
    amplitude: FloatArray


def _check_record(x: FloatArray, fs: float) -> None:
    if x.ndim != 1 or x.size < 8:
        raise ValueError(f"expected a 1-D record of at least 8 samples, got shape {x.shape}")
    if not (math.isfinite(fs) and fs > 0):
        raise ValueError(f"sample rate {fs:g} Hz: expected a finite number > 0")
    if not np.all(np.isfinite(x)):
        raise ValueError("the record holds NaN or infinite samples")


def _spectrum(x: FloatArray) -> ComplexArray:
    """rfft of the record with its least-squares line removed (keeps the circular filter's wrap jump small)."""
    return np.asarray(sp_fft.rfft(signal.detrend(x, type="linear")), dtype=np.complex128)


def _bins(n: int, fs: float, band_hz: tuple[float, float]) -> tuple[int, int]:
    """rfft bin range [k_lo, k_hi) of f in [lo, hi); hi >= fs/2 includes the Nyquist bin."""
    lo, hi = band_hz
    nyquist = fs / 2.0
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ValueError(f"band {lo:g}-{hi:g} Hz: expected 0 <= lo < hi")
    if lo >= nyquist:
        raise ValueError(f"band {lo:g}-{hi:g} Hz starts at or above the Nyquist frequency {nyquist:g} Hz")
    df = fs / n
    k_lo = math.ceil(lo / df - 1e-9)
    k_hi = n // 2 + 1 if hi >= nyquist else math.ceil(hi / df - 1e-9)
    if k_hi - k_lo < 2:
        raise ValueError(f"band {lo:g}-{hi:g} Hz holds fewer than 2 bins of {df:.4g} Hz")
    return k_lo, k_hi


def _baseband(spec: ComplexArray, n: int, k_lo: int, k_hi: int, oversample: int) -> ComplexArray:
    """Complex envelope of bins [k_lo, k_hi) of the rfft `spec` of n samples, sampled at m / T with
    m = fast length >= oversample * bins: |c| is the Hilbert envelope of the band-passed record."""
    bins = spec[k_lo:k_hi].copy()
    bins *= 2.0 / n  # one-sided -> analytic signal, rfft scale
    if k_lo == 0:
        bins[0] *= 0.5  # DC has no negative-frequency twin
    if n % 2 == 0 and k_hi == n // 2 + 1:
        bins[-1] *= 0.5  # nor has the Nyquist bin
    m = sp_fft.next_fast_len(oversample * bins.size)
    buffer = np.zeros(m, dtype=np.complex128)
    buffer[: bins.size] = bins
    return np.asarray(sp_fft.ifft(buffer) * m, dtype=np.complex128)


def band_envelope(x: FloatArray, fs: float, band_hz: tuple[float, float]) -> tuple[ComplexArray, float]:
    """Complex envelope c(t) of x band-passed to [lo, hi) Hz (zero phase, ideal) and its sample rate in Hz.

    |c| is the Hilbert envelope of the band (unit of x); the rate is >= 2 x the bandwidth, enough for |c|^2."""
    data = np.asarray(x, dtype=np.float64)
    _check_record(data, fs)
    n = data.size
    k_lo, k_hi = _bins(n, fs, band_hz)
    c = _baseband(_spectrum(data), n, k_lo, k_hi, 2)
    return c, c.size * fs / n


def envelope_spectrum(
    x: FloatArray,
    fs: float,
    band_hz: tuple[float, float],
    *,
    resolution_hz: float = DEFAULT_RESOLUTION_HZ,
    overlap: float = DEFAULT_OVERLAP,
    max_freq_hz: float | None = None,
) -> EnvelopeSpectrum:
    """Welch-averaged squared-envelope spectrum of x in the band [lo, hi) Hz (see the module docstring).

    Segments of 1/resolution_hz s (the whole record if shorter), Hann window, `overlap`, mean removed per
    segment; amplitude = sqrt(2 P) with P scipy's "spectrum" scaling, so a bin-centred line of the squared
    envelope shows its peak amplitude (unit^2). Frequencies up to the bandwidth (or `max_freq_hz`)."""
    if not (math.isfinite(resolution_hz) and resolution_hz > 0):
        raise ValueError(f"resolution {resolution_hz:g} Hz: expected a finite number > 0")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap {overlap:g}: expected 0 <= overlap < 1")
    c, fs_env = band_envelope(x, fs, band_hz)
    squared = c.real * c.real + c.imag * c.imag
    nperseg = min(squared.size, max(round(fs_env / resolution_hz), 8))
    freq, power = signal.welch(
        squared, fs=fs_env, window="hann", nperseg=nperseg, noverlap=int(nperseg * overlap),
        detrend="constant", scaling="spectrum",
    )
    amplitude = np.sqrt(2.0 * np.asarray(power, dtype=np.float64))
    amplitude[0] = 0.0  # the mean was removed
    top = band_hz[1] - band_hz[0] if max_freq_hz is None else max_freq_hz
    keep = np.asarray(freq, dtype=np.float64) <= top + 1e-9
    return EnvelopeSpectrum(np.asarray(freq, dtype=np.float64)[keep], amplitude[keep])


def welch_segments(n_samples: int, nperseg: int, overlap: float = DEFAULT_OVERLAP) -> int:
    """Number of Welch averages for a record of `n_samples` (segments of `nperseg`, `overlap`)."""
    step = max(nperseg - int(nperseg * overlap), 1)
    return 1 + max(n_samples - nperseg, 0) // step


# ------------------------------------------------------------------------------------------------- kurtogram


@dataclass(frozen=True)
class BestBand:
    """The kurtogram's choice: band centre and width (Hz), its level (0, 1, 1.6, 2, ...) and kurtosis (-)."""

    centre_hz: float
    bandwidth_hz: float
    level: float
    kurtosis: float

    @property
    def band_hz(self) -> tuple[float, float]:
        """(lo, hi) in Hz."""
        return self.centre_hz - self.bandwidth_hz / 2.0, self.centre_hz + self.bandwidth_hz / 2.0


@dataclass(frozen=True)
class Kurtogram:
    """Spectral kurtosis on the 1/3-binary tree (Antoni 2007): `levels` (0, 1, 1.6, 2, 2.6, ...), the number
    of bands of each level (1, 2, 3, 4, 6, 8, ...) and their kurtosis K (-), band b of a level covering
    [b, b + 1) * (fs / 2) / bands Hz."""

    sample_rate: float
    levels: tuple[float, ...]
    n_bands: tuple[int, ...]
    kurtosis: tuple[FloatArray, ...]

    def bandwidth_hz(self, level_index: int) -> float:
        """Width of the bands of level `level_index` in Hz."""
        return self.sample_rate / 2.0 / self.n_bands[level_index]

    def best(self, *, min_bandwidth_hz: float = 0.0, min_hz: float = 0.0) -> BestBand:
        """The band of highest kurtosis among the levels whose bands are >= `min_bandwidth_hz` wide and whose
        lower edge is >= `min_hz` (the widest level is always allowed, so there is always an answer)."""
        best: BestBand | None = None
        for i, (level, values) in enumerate(zip(self.levels, self.kurtosis, strict=True)):
            width = self.bandwidth_hz(i)
            if i > 0 and width < min_bandwidth_hz:
                continue
            for b, k in enumerate(values):
                if (i > 0 and b * width < min_hz) or not math.isfinite(float(k)):
                    continue
                if best is None or k > best.kurtosis:
                    best = BestBand((b + 0.5) * width, width, level, float(k))
        if best is None:
            return BestBand(self.sample_rate / 4.0, self.sample_rate / 2.0, 0.0, float(self.kurtosis[0][0]))
        return best

    def image(self, columns: int = 512) -> FloatArray:
        """The kurtogram as a (levels, columns) image over 0..fs/2 for plotting (each band's K repeated)."""
        rows = [values[np.minimum((np.arange(columns) * n) // columns, n - 1)]
                for n, values in zip(self.n_bands, self.kurtosis, strict=True)]
        return np.asarray(np.stack(rows), dtype=np.float64)


def kurtogram_levels(n_levels: int) -> tuple[tuple[float, int], ...]:
    """(level, bands) of the 1/3-binary tree down to binary level `n_levels`: (0, 1), (1, 2), (1.6, 3), (2, 4),
    (2.6, 6), ... (n_levels, 2^n_levels); the 1/3 levels are printed k + log2(3) - 1 as Antoni's."""
    out: list[tuple[float, int]] = [(0.0, 1)]
    for k in range(1, n_levels + 1):
        out.append((float(k), 2**k))
        if k < n_levels:
            out.append((k + math.log2(3.0) - 1.0, 3 * 2 ** (k - 1)))
    return tuple(out)


def default_levels(n_samples: int) -> int:
    """Antoni's depth rule log2(N) - 7, capped at MAX_LEVELS and at >= 1."""
    return int(max(1, min(MAX_LEVELS, math.floor(math.log2(max(n_samples, 2))) - 7)))


def spectral_kurtosis(c: ComplexArray) -> float:
    """K = <|c|^4> / <|c|^2>^2 - 2 of a complex envelope (0 for circular Gaussian noise, -1 for a sine);
    NaN for an all-zero band."""
    power = c.real * c.real + c.imag * c.imag
    mean = float(np.mean(power))
    return float(np.mean(power * power)) / (mean * mean) - 2.0 if mean > 0 else math.nan


def fast_kurtogram(x: FloatArray, fs: float, n_levels: int | None = None) -> Kurtogram:
    """Spectral kurtosis of every band of the 1/3-binary tree down to binary level `n_levels` (default:
    `default_levels`); ValueError if the finest band would hold fewer than MIN_BAND_SAMPLES samples."""
    data = np.asarray(x, dtype=np.float64)
    _check_record(data, fs)
    n = data.size
    depth = default_levels(n) if n_levels is None else int(n_levels)
    if depth < 0 or (n // 2) // 2**depth < MIN_BAND_SAMPLES:
        raise ValueError(
            f"kurtogram of {depth} levels needs >= {MIN_BAND_SAMPLES * 2 ** (depth + 1)} samples, got {n}"
        )
    spec = _spectrum(data)
    n_bins = n // 2 + 1
    levels, bands, values = [], [], []
    for level, n_band in kurtogram_levels(depth):
        edges = np.round(np.linspace(0, n_bins, n_band + 1)).astype(int)
        kurt = np.array([spectral_kurtosis(_baseband(spec, n, int(a), int(b), 1))
                         for a, b in itertools.pairwise(edges.tolist())])
        levels.append(level)
        bands.append(n_band)
        values.append(kurt)
    return Kurtogram(fs, tuple(levels), tuple(bands), tuple(values))


def best_band(
    x: FloatArray, fs: float, n_levels: int | None = None, *, min_bandwidth_hz: float = 0.0, min_hz: float = 0.0
) -> BestBand:
    """The fast kurtogram's band of highest kurtosis (see `Kurtogram.best`)."""
    return fast_kurtogram(x, fs, n_levels).best(min_bandwidth_hz=min_bandwidth_hz, min_hz=min_hz)


# ------------------------------------------------------------------------------------------------- lines


class BearingGeometry(Protocol):
    """What the lines need of a bearing: its tag (b1, b2), roller count and cage ratio r / (R + r)."""

    @property
    def tag(self) -> str: ...

    @property
    def n_rollers(self) -> int: ...

    @property
    def cage_ratio(self) -> float: ...


@dataclass(frozen=True)
class EnvelopeLine:
    """A defect line of the envelope spectrum: frequency (Hz), label (`BPFI b1+f_r`), bearing, kind."""

    frequency_hz: float
    label: str
    bearing: str
    kind: str  # BPFO, BPFI, BPFI+f_r, BPFI-f_r, BSF, FTF (with a harmonic prefix "2·" for k > 1)


def _prefix(k: int) -> str:
    return "" if k == 1 else f"{k}·"


def envelope_lines(
    bearings: Iterable[BearingGeometry], rotation_hz: float, *, harmonics: int = 1, sidebands: int = 1
) -> tuple[EnvelopeLine, ...]:
    """BPFO, BPFI (+-k f_r, k <= `sidebands`), BSF (harmonics 1..`harmonics`) and FTF of each bearing at the
    head speed f_r (Hz); empty if f_r is unknown (NaN) or <= 0."""
    if not (math.isfinite(rotation_hz) and rotation_hz > 0):
        return ()
    lines: list[EnvelopeLine] = []
    for b in bearings:
        d = defect_frequencies(b.n_rollers, b.cage_ratio, rotation_hz)
        for h in range(1, harmonics + 1):
            p = _prefix(h)
            lines.append(EnvelopeLine(h * d.bpfo, f"{p}BPFO {b.tag}", b.tag, f"{p}BPFO"))
            lines.append(EnvelopeLine(h * d.bpfi, f"{p}BPFI {b.tag}", b.tag, f"{p}BPFI"))
            for k in range(1, sidebands + 1):
                q = _prefix(k)
                lines.append(EnvelopeLine(h * d.bpfi + k * rotation_hz, f"{p}BPFI {b.tag}+{q}f_r", b.tag,
                                          f"{p}BPFI+{q}f_r"))
                lines.append(EnvelopeLine(h * d.bpfi - k * rotation_hz, f"{p}BPFI {b.tag}-{q}f_r", b.tag,
                                          f"{p}BPFI-{q}f_r"))
            lines.append(EnvelopeLine(h * d.bsf, f"{p}BSF {b.tag}", b.tag, f"{p}BSF"))
        lines.append(EnvelopeLine(d.ftf, f"FTF {b.tag}", b.tag, "FTF"))
    return tuple(ln for ln in lines if ln.frequency_hz > 0.0)


def floor_amplitude(
    freq_hz: FloatArray, amplitude: FloatArray, f_line: float, half_width_hz: float | None = DEFAULT_FLOOR_HALF_WIDTH_HZ
) -> float:
    """Median envelope amplitude over 0 < f within +-`half_width_hz` of `f_line` (None: the whole spectrum)."""
    f, a = np.asarray(freq_hz), np.asarray(amplitude)
    sel = f > 0.0
    if half_width_hz is not None:
        sel &= np.abs(f - f_line) <= half_width_hz
    if not np.any(sel):
        sel = f > 0.0
    return float(np.median(a[sel])) if np.any(sel) else math.nan


def line_level(
    freq_hz: FloatArray,
    amplitude: FloatArray,
    f_line: float,
    tol_hz: float,
    *,
    floor_half_width_hz: float | None = DEFAULT_FLOOR_HALF_WIDTH_HZ,
) -> float:
    """Level of the line at `f_line` Hz in dB: 20 log10(max amplitude within +-`tol_hz` (the nearest bin if
    none) / the median of the spectrum within +-`floor_half_width_hz` of the line (None: all of it)).
    NaN if the line lies beyond the spectrum or the floor is zero."""
    f, a = np.asarray(freq_hz, dtype=np.float64), np.asarray(amplitude, dtype=np.float64)
    if f.size < 2 or not (0.0 < f_line <= f[-1] + tol_hz):
        return math.nan
    sel = np.abs(f - f_line) <= tol_hz
    peak = float(np.max(a[sel])) if np.any(sel) else float(a[int(np.argmin(np.abs(f - f_line)))])
    floor = floor_amplitude(f, a, f_line, floor_half_width_hz)
    if not (floor > 0.0 and peak > 0.0):
        return math.nan
    return 20.0 * math.log10(peak / floor)


@dataclass(frozen=True)
class LineLevel:
    """A line's level: the line, the peak amplitude within tolerance (unit^2) and its dB above the floor."""

    line: EnvelopeLine
    amplitude: float
    level_db: float


def line_levels(
    spectrum: EnvelopeSpectrum,
    lines: Sequence[EnvelopeLine],
    *,
    tol_hz: float | None = None,
    floor_half_width_hz: float | None = DEFAULT_FLOOR_HALF_WIDTH_HZ,
) -> tuple[LineLevel, ...]:
    """`line_level` of every line (tolerance: one bin by default)."""
    f, a = spectrum
    tol = float(f[1] - f[0]) if tol_hz is None and f.size > 1 else (tol_hz or 0.0)
    out = []
    for ln in lines:
        sel = np.abs(f - ln.frequency_hz) <= tol
        peak = float(np.max(a[sel])) if np.any(sel) else math.nan
        level = line_level(f, a, ln.frequency_hz, tol, floor_half_width_hz=floor_half_width_hz)
        out.append(LineLevel(ln, peak, level))
    return tuple(out)
