"""UFF dataset 58 / 58b (function at nodal DOF) import and export through pyuff.

Read: function type 1 (time response) -> `Channel`; types 2 (auto spectrum) and 9 (PSD) -> `Spectrum`.
Other datasets (151 header, 164 units, 2411 nodes, ...) are skipped. Write (`write_uff`): one type-1
record per channel (even abscissa, time in s) and one type-9 PSD (or type-2 autopower) record per spectrum
the caller gives (this module computes none), with response = reference DOF, as an auto spectrum is stored.
Read refuses, with one line naming the file and the dataset: non-finite values, a time increment that is
not finite and > 0 or gives a rate outside 1 Hz .. 10 MHz, a non-increasing frequency axis, and a 58b
record whose declared byte count disagrees with its number of points.

Field use (written and read back):
  id1 channel name; id2 "roadheader_twin"; id3 date; id4 "point=<p> dir=<d> unit=<u>" (lossless metadata);
  id5 free text; rsp_ent_name the point (<= 10 chars); rsp_node a node number per point;
  rsp_dir +-1..+-6 (+X, +Y, +Z translation, +X, +Y, +Z rotation); record 7 abscissa min and increment;
  record 8 abscissa type 17 (time, s) or 18 (frequency, Hz); record 9 ordinate type 12 (acceleration)
  with the unit label, e.g. "m/s^2" or "(m/s^2)^2/Hz"; record 10 (denominator) unused (0).
Files from other writers (Test.Lab) without id4 metadata get point = rsp_ent_name (or the node number)
and the unit from the ordinate units label, else SI by the specific data type.
"""

from __future__ import annotations

import datetime as _dt
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyuff

from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.io.lms.common import (
    Measurement,
    check_finite,
    check_frequency_axis,
    check_time_increment,
    fail,
    normalise_unit,
)

DIRECTION_CODES = {"+X": 1, "+Y": 2, "+Z": 3, "+RX": 4, "+RY": 5, "+RZ": 6, "": 0}
CODE_DIRECTIONS = {v: k for k, v in DIRECTION_CODES.items()} | {
    -v: "-" + k[1:] for k, v in DIRECTION_CODES.items() if v
}
POINT_NODES = {"head": 1, "spindle2": 2, "spindle1": 3, "cutting_arm": 4}
_SPEC_TYPES = {"m/s^2": 12, "rad/s^2": 12, "m/s": 11, "rad/s": 11, "m": 8, "rad": 8, "N": 13, "N*m": 13}
_SI_BY_TYPE = {(12, False): "m/s^2", (12, True): "rad/s^2", (11, False): "m/s", (11, True): "rad/s",
               (8, False): "m", (8, True): "rad"}
_TIME, _AUTO, _PSD = 1, 2, 9


def _node(point: str) -> int:
    """Stable node number for a point name (known points fixed, others from a checksum)."""
    if point in POINT_NODES:
        return POINT_NODES[point]
    if point.isdigit():
        return int(point)
    return 100 + sum(ord(c) * (i + 1) for i, c in enumerate(point)) % 9000


def _meta_line(point: str, direction: str, unit: str) -> str:
    return f"point={point} dir={direction or 'NONE'} unit={unit}"


def _parse_meta(id4: str) -> dict[str, str]:
    return dict(re.findall(r"(\w+)=(\S+)", id4 or ""))


def _record(
    *, func_type: int, name: str, point: str, direction: str, x: np.ndarray, data: np.ndarray,
    abscissa: tuple[int, str, str], unit: str, base_unit: str, binary: bool, stamp: str,
) -> dict[str, Any]:
    node, code = _node(point), DIRECTION_CODES.get(direction, 0)
    is_auto = func_type != _TIME
    record: dict[str, Any] = pyuff.prepare_58(
        binary=int(binary),
        id1=name[:80] or "NONE",
        id2="roadheader_twin",
        id3=stamp,
        id4=_meta_line(point, direction, unit)[:80],
        id5="NONE",
        func_type=func_type,
        ver_num=0,
        load_case_id=0,
        rsp_ent_name=(point or "NONE")[:10],
        rsp_node=node,
        rsp_dir=code,
        ref_ent_name=(point or "NONE")[:10] if is_auto else "NONE",
        ref_node=node if is_auto else 0,
        ref_dir=code if is_auto else 0,
        abscissa_spacing=1,
        abscissa_spec_data_type=abscissa[0],
        abscissa_axis_units_lab=abscissa[2],
        ordinate_spec_data_type=_SPEC_TYPES.get(base_unit, 1),
        ordinate_axis_units_lab=unit[:20],
        orddenom_spec_data_type=0,
        z_axis_spec_data_type=0,
        data=np.asarray(data, dtype=np.float64),
        x=np.asarray(x, dtype=np.float64),
    )
    return record


def _spectrum_base_unit(unit: str) -> str:
    """The signal unit of a spectrum's unit: "(m/s^2)^2/Hz" (PSD) or "(m/s^2)^2" (autopower) -> "m/s^2"."""
    m = re.match(r"^\((.+)\)\^2(?:/Hz)?$", unit)
    return m.group(1) if m else unit


def write_uff(
    path: Path | str,
    channels: Sequence[Channel],
    spectra: Sequence[Spectrum] = (),
    *,
    binary: bool = False,
) -> Path:
    """Write `channels` as UFF 58 type-1 time records and `spectra` as type-9 (kind "psd", unit^2/Hz) or
    type-2 (kind "autopower") records, in that order, to `path` (ASCII, or 58b with `binary`).

    The spectra are written as given (the caller computes them, e.g. analysis.spectra.welch_psd, A-N8); each
    needs evenly spaced frequencies. ASCII stores 12 significant digits (E20.11); 58b stores the doubles
    exactly. Overwrites `path`."""
    out = Path(path)
    if not channels and not spectra:
        raise ValueError("no channels or spectra to write")
    stamp = _dt.datetime.now(_dt.UTC).strftime("%d-%b-%y %H:%M:%S")
    sets: list[dict[str, Any]] = []
    for ch in channels:
        sets.append(_record(
            func_type=_TIME, name=ch.name, point=ch.point, direction=ch.direction, x=ch.times(),
            data=ch.data, abscissa=(17, "Time", "s"), unit=ch.unit, base_unit=ch.unit, binary=binary,
            stamp=stamp,
        ))
    for spec in spectra:
        steps = np.diff(spec.frequencies)
        if steps.size == 0 or not np.allclose(steps, steps[0], rtol=1e-9, atol=0.0) or steps[0] <= 0:
            raise ValueError(f"spectrum {spec.name}: UFF 58 needs evenly spaced, increasing frequencies")
        sets.append(_record(
            func_type=_PSD if spec.kind == "psd" else _AUTO, name=spec.name, point=spec.point,
            direction=spec.direction, x=spec.frequencies, data=spec.values, abscissa=(18, "Frequency", "Hz"),
            unit=spec.unit, base_unit=_spectrum_base_unit(spec.unit), binary=binary, stamp=stamp,
        ))
    out.unlink(missing_ok=True)
    pyuff.UFF(str(out)).write_sets(sets, mode="add")
    return out


_WORD_BYTES = {2: 4, 4: 8, 5: 4, 6: 8}  # ordinate data type -> bytes per number (real / complex, single / double)


def _check_58b_size(d: dict[str, Any], p: Path, where: str) -> None:
    """A 58b record's declared byte count must be what its points need (field 6 of the 58b line)."""
    if not d.get("binary") or "n_bytes" not in d:
        return
    ord_type = int(d.get("ord_data_type", 0))
    word = _WORD_BYTES.get(ord_type)
    if word is None:
        raise fail(p, f"{where}: 58b ordinate data type {ord_type} unknown")
    numbers = (2 if ord_type in (5, 6) else 1) + (1 if int(d.get("abscissa_spacing", 1)) == 0 else 0)
    expected = int(d.get("num_pts", 0)) * numbers * word
    declared = int(d["n_bytes"])
    if declared != expected:
        raise fail(p, f"{where}: 58b header says {declared} bytes of data, {d.get('num_pts')} points of "
                      f"{numbers * word} bytes need {expected}")


def _ordinate_unit(d: dict[str, Any], rotational: bool, spectral: bool, path: Path) -> tuple[str, float]:
    meta = _parse_meta(str(d.get("id4", "")))
    label = meta.get("unit") or str(d.get("ordinate_axis_units_lab", "")).strip()
    if label and label.upper() != "NONE":
        return normalise_unit(label, path)
    base = _SI_BY_TYPE.get((int(d.get("ordinate_spec_data_type", 0)), rotational))
    if base is None:
        raise fail(path, f"record {d.get('id1', '')!r}: no unit label and unknown ordinate data type "
                         f"{d.get('ordinate_spec_data_type')}")
    return (f"({base})^2/Hz" if spectral else base), 1.0


def _sample_rate(increment: float) -> float:
    """1 / increment, snapped to the integer rate when within the E13.5 rounding of record 7 (6 digits)."""
    fs = 1.0 / increment
    return float(round(fs)) if abs(fs - round(fs)) <= 5e-6 * fs else fs


def read_uff(path: Path | str) -> Measurement:
    """Channels (type 1) and spectra (types 2, 9) of a UFF file; DataFormatError on any defect."""
    p = Path(path)
    if not p.is_file():
        raise fail(p, "file not found")
    if not p.read_bytes()[-160:].rstrip().endswith(b"    -1"):  # ASCII and 58b both close with it
        raise fail(p, "truncated or not UFF: the file does not end with a -1 dataset delimiter")
    try:
        uff = pyuff.UFF(str(p))
        n_sets = uff.get_n_sets()
        types = list(uff.get_set_types()) if n_sets else []
    except Exception as exc:
        raise fail(p, f"not a readable UFF file ({exc})") from exc
    if not n_sets:
        raise fail(p, "no UFF datasets found (expected '    -1' delimited blocks)")
    if 58 not in types:
        raise fail(p, f"no dataset 58 (found types {sorted({int(t) for t in types})})")
    channels: list[Channel] = []
    spectra: list[Spectrum] = []
    for i, t in enumerate(types):
        if int(t) != 58:
            continue
        try:
            d = uff.read_sets(i)
        except Exception as exc:
            raise fail(p, f"dataset #{i} (type 58) is corrupt or truncated ({exc})") from exc
        _one_record(d, i, p, channels, spectra)
    if not channels and not spectra:
        raise fail(p, "no time (type 1) or spectrum (type 2/9) records in dataset 58")
    return Measurement(path=p, channels=channels, spectra=spectra)


def _one_record(d: dict[str, Any], i: int, p: Path, channels: list[Channel], spectra: list[Spectrum]) -> None:
    func_type = int(d.get("func_type", -1))
    if func_type not in (_TIME, _AUTO, _PSD):
        return
    data = np.asarray(d.get("data"))
    num_pts = int(d.get("num_pts", -1))
    if data.ndim != 1 or len(data) != num_pts or num_pts < 2:
        raise fail(p, f"dataset #{i} is truncated: header says {num_pts} values, found {data.size}")
    where = f"dataset #{i} ({str(d.get('id1', '')).strip() or 'unnamed'})"
    if np.iscomplexobj(data):
        raise fail(p, f"{where}: complex ordinate for function type {func_type}")
    _check_58b_size(d, p, where)
    check_finite(np.asarray(data, dtype=np.float64), p, where)
    meta = _parse_meta(str(d.get("id4", "")))
    ent = str(d.get("rsp_ent_name", "")).strip()
    point = meta.get("point") or (ent if ent and ent.upper() != "NONE" else str(d.get("rsp_node", "")))
    code = int(d.get("rsp_dir", 0))
    direction = meta.get("dir", CODE_DIRECTIONS.get(code, ""))
    direction = "" if direction == "NONE" else direction
    name = str(d.get("id1", "")).strip() or f"{point}:{direction}"
    unit, scale = _ordinate_unit(d, abs(code) >= 4, func_type != _TIME, p)
    values = np.asarray(data, dtype=np.float64) * scale
    x = np.asarray(d["x"], dtype=np.float64)
    if func_type == _TIME:
        if int(d.get("abscissa_spacing", 1)) != 1:
            raise fail(p, f"dataset #{i}: uneven time abscissa is not supported")
        inc = float(d.get("abscissa_inc", 0.0))
        check_time_increment(inc, p, f"{where} abscissa")
        start = float(d.get("abscissa_min", 0.0))
        if not np.isfinite(start):
            raise fail(p, f"{where}: abscissa start {start} s is not finite")
        channels.append(Channel(name, point, direction, unit, _sample_rate(inc), start, values))
    else:
        if int(d.get("abscissa_spacing", 1)) == 1:
            inc = float(d.get("abscissa_inc", 0.0))
            if not (np.isfinite(inc) and inc > 0.0):
                raise fail(p, f"{where}: frequency increment {inc!r} Hz is not a positive finite number")
        check_frequency_axis(x, p, where)
        kind = "psd" if func_type == _PSD else "autopower"
        spectra.append(Spectrum(name, point, direction, unit, x, values, kind))
