"""CSV channels: one time column (s) and one column per channel, comma/semicolon/tab separated.

Header: `time [s], head.ax [m/s^2], head.ay [m/s^2]` (units in [] or ()). A column without a unit is an
error unless `default_unit` is given. Point and direction come from twin-style names (head.ax -> head +X)
or from `point:direction` names ("cutting_head:+Y"). The time column must be uniformly sampled.
Lines starting with '#' are comments.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from roadheader_twin.core.channels import Channel
from roadheader_twin.io.lms.common import (
    Measurement,
    check_uniform,
    fail,
    normalise_unit,
    point_direction_from_name,
)

_HEADER = re.compile(r"^\s*(.*?)\s*(?:[\[(]\s*(.*?)\s*[\])])?\s*$")
_TIME_NAMES = ("time", "t", "time_s", "times")


def parse_header_cell(cell: str) -> tuple[str, str]:
    """('head.ax', 'm/s^2') from 'head.ax [m/s^2]'; unit '' when absent."""
    m = _HEADER.match(cell)
    return (m.group(1), m.group(2) or "") if m else (cell.strip(), "")


def _point_dir(name: str) -> tuple[str, str]:
    point, direction = point_direction_from_name(name)
    if point:
        return point, direction
    m = re.match(r"^(.*?):([+-]R?[XYZ])$", name, re.IGNORECASE)
    return (m.group(1), m.group(2).upper()) if m else (name, "")


def read_csv_channels(path: Path | str, *, default_unit: str | None = None) -> Measurement:
    """Channels of a CSV file with a time column; DataFormatError on any defect."""
    p = Path(path)
    if not p.is_file():
        raise fail(p, "file not found")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise fail(p, f"cannot read as UTF-8 text ({exc})") from exc
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if len(lines) < 3:
        raise fail(p, "needs a header and at least 2 rows")
    try:
        dialect = csv.Sniffer().sniff(lines[0], delimiters=",;\t")
    except csv.Error as exc:
        raise fail(p, "cannot find the column separator in the header") from exc
    rows = list(csv.reader(lines, dialect))
    header = [parse_header_cell(c) for c in rows[0]]
    if len(header) < 2:
        raise fail(p, "needs a time column and at least one channel column")
    if header[0][0].lower() not in _TIME_NAMES:
        raise fail(p, f"first column must be time, found {header[0][0]!r}")
    ragged = next((i for i, r in enumerate(rows[1:], start=2) if len(r) != len(header)), None)
    if ragged is not None:
        raise fail(p, f"data line {ragged} does not have the header's {len(header)} columns")
    try:
        table = np.array([[float(c) for c in r] for r in rows[1:]], dtype=np.float64)
    except ValueError as exc:
        raise fail(p, f"non-numeric cell ({exc})") from exc
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        row, col = (int(v) for v in bad[0])
        raise fail(p, f"data line {row + 1}, column {header[col][0]!r}: {rows[row + 1][col].strip()!r} is not a "
                      "finite number")
    time_unit, time_scale = normalise_unit(header[0][1] or "s", p)
    if time_unit != "s":
        raise fail(p, f"time column unit {header[0][1]!r} is not a time")
    start, rate = check_uniform(table[:, 0] * time_scale, p)
    channels = []
    for col, (name, unit_text) in enumerate(header[1:], start=1):
        if not unit_text and default_unit is None:
            raise fail(p, f"column {name!r} has no unit (write e.g. '{name} [m/s^2]')")
        unit, scale = normalise_unit(unit_text or str(default_unit), p)
        point, direction = _point_dir(name)
        channels.append(Channel(name, point, direction, unit, rate, start, table[:, col] * scale))
    return Measurement(path=p, channels=channels, spectra=[])


def write_csv_channels(channels: list[Channel], path: Path | str) -> Path:
    """Write channels sharing one time base as CSV with `name [unit]` headers (17 significant digits)."""
    if not channels:
        raise ValueError("no channels")
    first = channels[0]
    base = (first.sample_rate, first.start_time, len(first.data))
    for ch in channels[1:]:
        if (ch.sample_rate, ch.start_time, len(ch.data)) != base:
            raise ValueError(f"{ch.name} does not share the time base of {first.name}")
    out = Path(path)
    table = np.column_stack([first.times(), *[c.data for c in channels]])
    header = ",".join(["time [s]", *[f"{c.name} [{c.unit}]" for c in channels]])
    np.savetxt(out, table, delimiter=",", header=header, comments="", fmt="%.17g")
    return out
