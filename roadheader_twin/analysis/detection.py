"""Bearing-defect detection with the high-frequency path (docs/faults.md, "Detection with the high-frequency path").

A run of the twin's virtual accelerometer (the sensor only: the 40 kHz rotor record is dropped as it goes,
simulate.run keep_states False), the envelope indicator of one defect line in it (analysis/envelope.py: the
band of the fast kurtogram above the rotor's modes, the squared-envelope spectrum, the line's amplitude and its
level over the local floor), and the statistics of a healthy-versus-faulty study: the ROC AUC of an indicator
and the margin of the faulty runs over the healthy ones. No ROS.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.signal import butter, sosfiltfilt

from roadheader_twin.analysis.envelope import EnvelopeSpectrum, best_band, envelope_spectrum, line_level
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.bearing_frequencies import DefectFrequencies, defect_frequencies
from roadheader_twin.core.simulate import run

FloatArray = npt.NDArray[np.float64]

KURTOGRAM_MIN_HZ = 1000.0  # Hz, the band search starts above the rotor's modes (<= 1.56 kHz, docs/model.md)
HIGH_PASS_HZ = 500.0  # Hz, corner of the zero-phase high-pass run before the envelope analysis (see below)
LINE_TOLERANCE_HZ = 0.3  # Hz, a line is looked for within this of its frequency (one 0.25 Hz bin and a bit)


@dataclass(frozen=True)
class Record:
    """Sensor samples of one run after the warm-up: channel name -> samples, at `sample_rate` Hz."""

    sample_rate: float
    channels: dict[str, FloatArray]


def sensor_record(config: TwinConfig, seed: int, duration: float, names: Sequence[str]) -> Record:
    """The named channels of a random-load run of `duration` s after the warm-up (simulate.run, states dropped).

    RuntimeError if the run diverged, KeyError naming a channel the configuration does not record."""
    result = run(config, seed, duration, keep_states=False)
    if result.diverged is not None:
        raise RuntimeError(f"seed {seed}: {result.diverged}")
    block = result.sensor_block()
    if block is None:
        raise RuntimeError(f"seed {seed}: no sensor samples")
    have = [c.name for c in block.channels]
    skip = math.ceil(config.integrator.warmup * block.sample_rate)
    missing = [n for n in names if n not in have]
    if missing:
        raise KeyError(f"channels {', '.join(missing)} not recorded (the run has {', '.join(have)})")
    return Record(block.sample_rate, {n: block.data[have.index(n), skip:].copy() for n in names})


def bearing_lines(config: TwinConfig, bearing: str) -> DefectFrequencies:
    """BPFO, BPFI, BSF, FTF in Hz of bearing b1 or b2 at the condition's head speed (eq 15, A-B1)."""
    b = getattr(config.bearings, bearing)
    return defect_frequencies(b.n_rollers, b.inner_radius / (b.outer_radius + b.inner_radius),
                              config.drive.speed_rpm / 60.0)


@dataclass(frozen=True)
class Indicator:
    """One record's envelope indicator of a line: the band (Hz), the line's squared-envelope amplitude (unit^2)
    and its level over the spectrum's local median (dB)."""

    band_hz: tuple[float, float]
    amplitude: float
    level_db: float
    spectrum: EnvelopeSpectrum


def envelope_indicator(x: FloatArray, fs: float, line_hz: float, band_hz: tuple[float, float] | None = None
                       ) -> Indicator:
    """The envelope indicator at `line_hz` in `band_hz`, or in the fast kurtogram's band above
    KURTOGRAM_MIN_HZ (Antoni 2007) when no band is given."""
    # envelope.py filters circularly (one FFT of the record): the jump between the record's end and start,
    # ~10 m/s^2 of boom and rotor motion against ~0.01 m/s^2 in the kHz bands, would be one impulse in every band
    # and the kurtogram's best "transient". A zero-phase high-pass first leaves the kHz content as it is.
    sos = butter(4, HIGH_PASS_HZ, btype="high", fs=fs, output="sos")
    x = np.asarray(sosfiltfilt(sos, x), dtype=np.float64)
    band = band_hz if band_hz is not None else best_band(x, fs, min_hz=KURTOGRAM_MIN_HZ).band_hz
    spectrum = envelope_spectrum(x, fs, band)
    f, a = spectrum
    near = np.abs(f - line_hz) <= LINE_TOLERANCE_HZ
    amplitude = float(a[near].max()) if np.any(near) else math.nan
    return Indicator(band, amplitude, line_level(f, a, line_hz, LINE_TOLERANCE_HZ), spectrum)


def roc_auc(healthy: Sequence[float], faulty: Sequence[float]) -> float:
    """Area under the ROC curve of an indicator that rises with the fault: P(faulty > healthy) + P(tie)/2
    (Mann-Whitney U over every pair)."""
    h, f = np.asarray(healthy, dtype=np.float64), np.asarray(faulty, dtype=np.float64)
    if h.size == 0 or f.size == 0:
        raise ValueError("roc_auc needs healthy and faulty values")
    greater = (f[:, None] > h[None, :]).sum()
    ties = (f[:, None] == h[None, :]).sum()
    return float((greater + 0.5 * ties) / (h.size * f.size))


def margin_db(healthy: Sequence[float], faulty: Sequence[float]) -> float:
    """20 log10 of the smallest faulty over the largest healthy line amplitude of the squared-envelope spectrum
    (dB as envelope.line_level counts them; >= 6 dB: every faulty run's line at least twice every healthy one's)."""
    return 20.0 * math.log10(min(faulty) / max(healthy))
