"""Pieces shared by the LMS-style importers (UFF 58/58b, Test.Lab .mat, CSV): the `Measurement` bundle,
unit normalisation to SI and the one-line `DataFormatError` helper.

Every importer returns SI data: accelerations in m/s^2, angular accelerations in rad/s^2, PSDs in
unit^2/Hz. A unit the table below does not know is an error, never a silent guess.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.errors import DataFormatError

FloatArray = npt.NDArray[np.float64]

G0 = 9.80665  # m/s^2 per g (standard gravity), for sensors exported in g
# Sample rates an importer accepts: anything outside is a corrupt increment, not a measurement (SCADAS
# front ends sample at 25.6 Hz .. 204.8 kHz; the twin at 2048 Hz .. 10 kHz).
MIN_SAMPLE_RATE_HZ = 1.0
MAX_SAMPLE_RATE_HZ = 10e6


@dataclass(frozen=True)
class Measurement:
    """What one file holds: time channels and spectra, all in SI units."""

    path: Path
    channels: list[Channel]
    spectra: list[Spectrum]


def fail(path: object, what: str) -> DataFormatError:
    """A `DataFormatError` whose message is guaranteed to be one line."""
    return DataFormatError(path, " ".join(str(what).split()))


# Canonical SI unit and the factor that converts a value in the written unit to it.
_UNITS: dict[str, tuple[str, float]] = {
    "m/s^2": ("m/s^2", 1.0),
    "mm/s^2": ("m/s^2", 1e-3),
    "g": ("m/s^2", G0),
    "rad/s^2": ("rad/s^2", 1.0),
    "m/s": ("m/s", 1.0),
    "mm/s": ("m/s", 1e-3),
    "rad/s": ("rad/s", 1.0),
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "um": ("m", 1e-6),
    "rad": ("rad", 1.0),
    "n": ("N", 1.0),
    "n*m": ("N*m", 1.0),
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "hz": ("Hz", 1.0),
    "(m/s^2)^2/hz": ("(m/s^2)^2/Hz", 1.0),
    "g^2/hz": ("(m/s^2)^2/Hz", G0**2),
    "(rad/s^2)^2/hz": ("(rad/s^2)^2/Hz", 1.0),
    "(m/s^2)^2": ("(m/s^2)^2", 1.0),
    "g^2": ("(m/s^2)^2", G0**2),
}


def _unit_key(text: str) -> str:
    """Spelling-normalised unit: 'm/s²', 'm/s2', 'm s^-2', 'M/S^2' all become 'm/s^2'."""
    u = text.strip().lower().replace("²", "^2").replace("µ", "u").replace("μ", "u")
    u = u.replace("·", "*").replace(" ", "")
    u = re.sub(r"m\*?s\^?-2", "m/s^2", u)
    u = re.sub(r"/s2(?![0-9])", "/s^2", u)
    u = re.sub(r"\)2(?![0-9])", ")^2", u)
    u = re.sub(r"^g2", "g^2", u)
    return u.replace("nm", "n*m")


def normalise_unit(text: str, path: object) -> tuple[str, float]:
    """Canonical SI unit and scale factor for a written unit; DataFormatError if unknown."""
    key = _unit_key(text)
    if key not in _UNITS:
        known = ", ".join(sorted({v[0] for v in _UNITS.values()}))
        raise fail(path, f"unknown unit {text!r} (known: {known})")
    return _UNITS[key]


_SUFFIX_DIRECTION = {"ax": "+X", "ay": "+Y", "az": "+Z", "alpha": "+RZ", "x": "+X", "y": "+Y", "z": "+Z"}


def point_direction_from_name(name: str) -> tuple[str, str]:
    """Point and direction of a twin-style name ("head.ax" -> ("head", "+X")); ("", "") if unknown."""
    point, _, suffix = name.rpartition(".")
    return (point, _SUFFIX_DIRECTION[suffix]) if point and suffix in _SUFFIX_DIRECTION else ("", "")


def check_time_increment(increment: float, path: object, where: str) -> float:
    """Sample rate in Hz of a time increment in s; DataFormatError unless finite, > 0 and giving a rate in
    [MIN_SAMPLE_RATE_HZ, MAX_SAMPLE_RATE_HZ]."""
    if not np.isfinite(increment) or increment <= 0.0:
        raise fail(path, f"{where}: time increment {increment!r} s is not a positive finite number")
    rate = 1.0 / increment
    if not MIN_SAMPLE_RATE_HZ <= rate <= MAX_SAMPLE_RATE_HZ:
        raise fail(path, f"{where}: time increment {increment:g} s gives a sample rate of {rate:g} Hz, outside "
                         f"{MIN_SAMPLE_RATE_HZ:g} Hz .. {MAX_SAMPLE_RATE_HZ:g} Hz")
    return rate


def check_frequency_axis(frequencies: FloatArray, path: object, where: str) -> None:
    """DataFormatError unless a spectrum's frequencies are finite and strictly increasing."""
    if frequencies.size and not np.all(np.isfinite(frequencies)):
        raise fail(path, f"{where}: non-finite frequencies")
    if frequencies.size > 1 and not np.all(np.diff(frequencies) > 0.0):
        raise fail(path, f"{where}: frequencies are not strictly increasing (frequency increment <= 0?)")


def check_finite(values: npt.NDArray[np.float64], path: object, where: str) -> None:
    """DataFormatError naming the first NaN / inf value (index counted from 0)."""
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        i = int(bad[0])
        raise fail(path, f"{where}: value {float(values.ravel()[i])!r} at index {i} is not finite "
                         f"({bad.size} non-finite values)")


def check_uniform(times: FloatArray, path: object, what: str = "time column") -> tuple[float, float]:
    """(start s, sample rate Hz) of a uniformly increasing time vector; DataFormatError otherwise.

    Tolerance: every step within 0.1 % of the mean step (plus 4 ulp of the largest time). That admits
    times printed with enough digits to resolve 1/1000 of a step and rejects one dropped or repeated
    sample (a 100 % step error)."""
    if times.ndim != 1 or len(times) < 2:
        raise fail(path, f"{what} needs at least 2 samples")
    if not np.all(np.isfinite(times)):
        raise fail(path, f"{what} has non-finite values")
    steps = np.diff(times)
    mean_step = (times[-1] - times[0]) / (len(times) - 1)
    if mean_step <= 0.0:
        raise fail(path, f"{what} is not increasing")
    check_time_increment(float(mean_step), path, what)
    tol = 1e-3 * mean_step + 4.0 * np.spacing(np.max(np.abs(times)))
    bad = np.flatnonzero(np.abs(steps - mean_step) > tol)
    if bad.size:
        i = int(bad[0])
        raise fail(
            path,
            f"{what} is not uniformly sampled: step {steps[i]:.9g} s at row {i + 1} "
            f"vs mean {mean_step:.9g} s",
        )
    return float(times[0]), 1.0 / mean_step
