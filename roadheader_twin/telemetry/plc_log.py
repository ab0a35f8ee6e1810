"""A PLC log export (CSV or Parquet) as machine samples (S-T4): columns mapped by column_map, one sample per row.

The time column (`time_column`) is either numbers (s, or `time_unit` ms / us / ns / min) or date-times
(ISO 8601 text or a Parquet timestamp; naive times are UTC), giving t_s in s (epoch s for date-times). Rows
must be in time order, strictly increasing: a log replayed at its timestamps cannot go back. A mapped cell
that is empty is NaN (not provided in that row); text in a numeric column, a missing column, a file that is
not CSV / Parquet or holds no rows is a DataFormatError naming the file and what: one line, exit 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from roadheader_twin.io.lms.common import fail
from roadheader_twin.telemetry.column_map import TEXT_FIELDS, ColumnSpec
from roadheader_twin.telemetry.sample import MachineSample

TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "min": 60.0}
MAX_ROWS = 50_000_000


@dataclass(frozen=True)
class LogFormat:
    """How to read the file: which time column, its unit, the CSV delimiter and decimal mark."""

    time_column: str = "time"
    time_unit: str = "s"  # for a numeric time column
    delimiter: str | None = None  # CSV: None = sniffed (',' ';' tab)
    decimal: str = "."


def _read_table(path: Path, kind: str, fmt: LogFormat) -> Any:
    import pandas as pd  # type: ignore[import-untyped]

    try:
        if kind == "parquet":
            return pd.read_parquet(path)
        return pd.read_csv(path, sep=fmt.delimiter, engine="python", decimal=fmt.decimal, skipinitialspace=True)
    except (OSError, ValueError, UnicodeDecodeError) as error:
        first = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise fail(path, f"cannot be read as {kind.upper()}: {first}") from None
    except Exception as error:  # pyarrow / pandas parser errors have no common public base class
        raise fail(path, f"cannot be read as {kind.upper()}: {type(error).__name__}: {error}") from None


def _times(path: Path, column: Any, fmt: LogFormat) -> np.ndarray[Any, np.dtype[np.float64]]:
    """t_s of every row: numbers x time_unit, or date-times as epoch s (naive = UTC)."""
    import pandas as pd

    where = f"time column {fmt.time_column!r}"
    if pd.api.types.is_numeric_dtype(column) and not pd.api.types.is_datetime64_any_dtype(column):
        values = column.to_numpy(dtype=np.float64) * TIME_UNITS[fmt.time_unit]
    else:
        try:
            stamps = pd.to_datetime(column, utc=True, format="ISO8601")
        except (ValueError, TypeError) as error:
            first = str(error).splitlines()[0]
            raise fail(path, f"{where}: neither numbers nor ISO 8601 date-times ({first})") from None
        epoch = pd.Timestamp(0, tz="UTC")
        values = ((stamps - epoch) / pd.Timedelta(1, "s")).to_numpy(dtype=np.float64, na_value=np.nan)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise fail(path, f"{where}: row {int(bad[0]) + 2} has no time")
    return np.asarray(values, dtype=np.float64)


def _numeric(path: Path, table: Any, spec: ColumnSpec) -> np.ndarray[Any, np.dtype[np.float64]]:
    import pandas as pd

    column = table[spec.column]
    values = pd.to_numeric(column, errors="coerce")
    text = values.isna() & column.notna() & (column.astype(str).str.strip() != "")
    if text.any():
        row = int(np.flatnonzero(text.to_numpy())[0])
        raise fail(path, f"column {spec.column!r} ({spec.field}): row {row + 2} holds {column.iloc[row]!r}, "
                         "not a number")
    return np.asarray(values.to_numpy(dtype=np.float64) * spec.scale(), dtype=np.float64)


def read_plc_log(path: Path, kind: str, specs: list[ColumnSpec], fmt: LogFormat) -> list[MachineSample]:
    """The samples of a CSV / Parquet export (module text); `kind` is "csv" or "parquet"."""
    if fmt.time_unit not in TIME_UNITS:
        raise fail(path, f"time unit {fmt.time_unit!r} is not one of {', '.join(TIME_UNITS)}")
    table = _read_table(path, kind, fmt)
    columns = [str(c) for c in table.columns]
    for name, field in ((fmt.time_column, "time"), *((s.column, s.field) for s in specs)):
        if name not in columns:
            shown = ", ".join(repr(c) for c in columns[:12]) + (" ..." if len(columns) > 12 else "")
            raise fail(path, f"no column {name!r} (for {field}); the columns are {shown}")
    if len(table) == 0:
        raise fail(path, "holds no rows")
    if len(table) > MAX_ROWS:
        raise fail(path, f"holds {len(table)} rows, more than {MAX_ROWS}")
    times = _times(path, table[fmt.time_column], fmt)
    steps = np.diff(times)
    if steps.size and not np.all(steps > 0):
        i = int(np.flatnonzero(~(steps > 0))[0])
        raise fail(path, f"time column {fmt.time_column!r}: row {i + 3} ({times[i + 1]:.6f} s) is not after "
                         f"row {i + 2} ({times[i]:.6f} s); the log must be in time order")
    numeric = {s.field: _numeric(path, table, s) for s in specs if s.field not in TEXT_FIELDS}
    text = {s.field: table[s.column].fillna("").astype(str).to_numpy() for s in specs if s.field in TEXT_FIELDS}
    samples = []
    for row, t_s in enumerate(times):
        values: dict[str, Any] = {name: float(v[row]) for name, v in numeric.items()}
        values.update({name: str(v[row]).strip() for name, v in text.items()})
        samples.append(MachineSample(t_s=float(t_s), source=kind, sequence=row + 1, **values))
    return samples


def describe(samples: list[MachineSample]) -> str:
    """One line: rows, span in s, the speed range."""
    speeds = [s.head_speed_rpm for s in samples if math.isfinite(s.head_speed_rpm)]
    span = samples[-1].t_s - samples[0].t_s if samples else 0.0
    speed = f", head speed {min(speeds):g}..{max(speeds):g} r/min" if speeds else ""
    return f"{len(samples)} samples over {span:.3f} s{speed}"
