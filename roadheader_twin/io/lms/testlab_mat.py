"""Simcenter Testlab / LMS Test.Lab MATLAB export (.mat, v5-v7.2) read with scipy.io.loadmat.

Each exported function is a top-level struct (Test.Lab names them Signal_0, Signal_1, ...) with
  x_values: start_value (s or Hz), increment, number_of_values, quantity
  y_values: values (n x 1, or n x k for k channels of one block), quantity
  function_record: name ("<point>:<direction>" or free text), type ("Time", "PSD", "Autopower", ...)
`quantity` may be a plain string or a struct with label / unit / unit_transformation.SI_unit; the unit is
taken from the first of those that is present, then from the label ("Acceleration" -> m/s^2, SI).
Optional function_record fields point_id / node / direction / point override the parsed name.
Time functions become `Channel`s, PSD / Autopower functions `Spectrum`s. Anything else is skipped.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io

from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.io.lms.common import Measurement, check_finite, check_time_increment, fail, normalise_unit

_LABEL_UNITS = {"acceleration": "m/s^2", "angular acceleration": "rad/s^2", "velocity": "m/s",
                "displacement": "m", "time": "s", "frequency": "Hz"}
_SPECTRAL_TYPES = ("psd", "power spectral density", "autopower", "autopow", "auto power", "auto spectrum")
_TIME_TYPES = ("time", "time response", "throughput")


def _field(obj: Any, name: str) -> Any:
    """Field of a loadmat struct (`struct_as_record=False`, `squeeze_me=True`), or None."""
    return getattr(obj, name, None)


def _text(obj: Any) -> str:
    if obj is None:
        return ""
    if isinstance(obj, str):
        return obj.strip()
    arr = np.asarray(obj)
    if arr.dtype.kind in "US":
        return " ".join(str(s) for s in arr.ravel()).strip()
    return ""


def _scalar(obj: Any, what: str, path: Path, sig: str) -> float:
    try:
        return float(np.asarray(obj, dtype=np.float64).ravel()[0])
    except (TypeError, ValueError, IndexError) as exc:
        raise fail(path, f"{sig}.x_values.{what} is not a number") from exc


def _quantity_unit(quantity: Any, spectral: bool, path: Path, sig: str) -> tuple[str, float]:
    """Canonical unit and scale from a Test.Lab `quantity` (string or struct)."""
    text = _text(quantity)
    if not text and quantity is not None:
        for name in ("unit", "unit_label"):
            text = text or _text(_field(quantity, name))
        transform = _field(quantity, "unit_transformation")
        text = text or _text(_field(transform, "SI_unit"))
        label = _text(_field(quantity, "label")).lower()
        if not text and label in _LABEL_UNITS:
            text = _LABEL_UNITS[label]
            if spectral:
                text = f"({text})^2/Hz"
    if not text:
        raise fail(path, f"{sig}.y_values.quantity has no unit")
    if text.lower() in _LABEL_UNITS:  # a bare label such as "Acceleration"
        text = _LABEL_UNITS[text.lower()] if not spectral else f"({_LABEL_UNITS[text.lower()]})^2/Hz"
    return normalise_unit(text, path)


def _point_direction(record: Any, name: str) -> tuple[str, str]:
    point = next((t for f in ("point", "point_id", "node") if (t := _text(_field(record, f)))), "")
    direction = _text(_field(record, "direction"))
    m = re.match(r"^\s*(.*?)\s*[:/ ]\s*([+-]?(?:R?[XYZ]))\s*$", name, re.IGNORECASE)
    if m:
        point = point or m.group(1)
        direction = direction or m.group(2).upper()
    if direction and direction[0] not in "+-":
        direction = "+" + direction
    return point or name, direction


def _is_signal(obj: Any) -> bool:
    return all(_field(obj, f) is not None for f in ("x_values", "y_values", "function_record"))


def read_testlab_mat(path: Path | str) -> Measurement:
    """Channels and spectra of a Test.Lab .mat export; DataFormatError if no valid signal struct."""
    p = Path(path)
    if not p.is_file():
        raise fail(p, "file not found")
    try:
        content = scipy.io.loadmat(str(p), struct_as_record=False, squeeze_me=True)
    except Exception as exc:
        raise fail(p, f"not a readable MATLAB file ({exc})") from exc
    names = sorted(k for k in content if not k.startswith("__"))
    signals = [(k, content[k]) for k in names if _is_signal(content[k])]
    if not signals:
        raise fail(p, f"no Test.Lab signal struct with x_values, y_values, function_record (variables: "
                      f"{', '.join(names) or 'none'})")
    channels: list[Channel] = []
    spectra: list[Spectrum] = []
    for sig, obj in signals:
        _one_signal(sig, obj, p, channels, spectra)
    if not channels and not spectra:
        raise fail(p, "no time or PSD/Autopower functions in the signal structs")
    return Measurement(path=p, channels=channels, spectra=spectra)


def _one_signal(sig: str, obj: Any, p: Path, channels: list[Channel], spectra: list[Spectrum]) -> None:
    xv, yv, rec = obj.x_values, obj.y_values, obj.function_record
    for f in ("start_value", "increment", "number_of_values"):
        if _field(xv, f) is None:
            raise fail(p, f"{sig}.x_values lacks field {f!r}")
    if _field(yv, "values") is None:
        raise fail(p, f"{sig}.y_values lacks field 'values'")
    ftype = _text(_field(rec, "type")).lower()
    spectral = any(ftype.startswith(t) for t in _SPECTRAL_TYPES)
    if not spectral and not any(ftype.startswith(t) for t in _TIME_TYPES):
        return
    start = _scalar(xv.start_value, "start_value", p, sig)
    inc = _scalar(xv.increment, "increment", p, sig)
    n = int(_scalar(xv.number_of_values, "number_of_values", p, sig))
    raw = np.asarray(yv.values)
    if np.iscomplexobj(raw):
        raise fail(p, f"{sig}.y_values.values is complex; a time or PSD/Autopower function must be real")
    try:
        values = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise fail(p, f"{sig}.y_values.values is not numeric (dtype {raw.dtype})") from None
    if values.ndim == 1:
        values = values[:, None]
    if values.ndim != 2 or values.shape[0] != n:
        raise fail(p, f"{sig}.y_values.values has shape {values.shape}, x_values says {n} values")
    if not np.isfinite(start):
        raise fail(p, f"{sig}.x_values.start_value {start} is not finite")
    if spectral and not (np.isfinite(inc) and inc > 0.0):
        raise fail(p, f"{sig}.x_values.increment {inc} Hz is not a positive finite number")
    rate = 0.0 if spectral else check_time_increment(inc, p, f"{sig}.x_values.increment")
    check_finite(values, p, f"{sig}.y_values.values")
    unit, scale = _quantity_unit(_field(yv, "quantity"), spectral, p, sig)
    name = _text(_field(rec, "name")) or sig
    point, direction = _point_direction(rec, name)
    for col in range(values.shape[1]):
        cname = name if values.shape[1] == 1 else f"{name}#{col + 1}"
        data = values[:, col] * scale
        if spectral:
            freqs = start + np.arange(n, dtype=np.float64) * inc
            kind = "psd" if unit.endswith("/Hz") else "autopower"  # an autopower is unit^2 per line
            spectra.append(Spectrum(cname, point, direction, unit, freqs, data, kind))
        else:
            channels.append(Channel(cname, point, direction, unit, rate, start, data))
