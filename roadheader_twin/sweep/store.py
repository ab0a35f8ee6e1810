"""The sweep's rows on disk: loss-free while it runs, one sorted table when it ends.

While a sweep runs, finished rows are buffered on the driver and written every second (or every 256 rows) as a
small Parquet part file `DIR/parts/part-*.parquet`: written to a temporary name, fsynced, then renamed, so a
part is either whole or absent and a SIGKILL loses at most the last second of rows (those runs are simply
computed again). On start the store reads every part; a run whose row is `ok` or `diverged` is done, a `failed`
one is tried again. At the end (and on Ctrl-C) the rows of the current table are written, sorted by run_id,
to `DIR/runs.parquet` and `DIR/runs.csv` (atomic replace) and the parts are compacted into one.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import pyarrow as pa  # type: ignore[import-untyped]
import pyarrow.csv as pa_csv  # type: ignore[import-untyped]
import pyarrow.parquet as pq  # type: ignore[import-untyped]

from roadheader_twin.errors import PathError
from roadheader_twin.sweep.design import RunTable
from roadheader_twin.sweep.task import Row, float_columns, param_column

PARTS = "parts"
RUNS_PARQUET = "runs.parquet"
RUNS_CSV = "runs.csv"
FINAL_STATUSES = ("ok", "diverged")
FLUSH_ROWS = 256
FLUSH_SECONDS = 1.0


def row_schema(table: RunTable) -> Any:
    """The Arrow schema of a sweep's rows: identity, parameters typed from the design, measurements."""
    fields = [
        pa.field("run_id", pa.int64()),
        pa.field("point", pa.int64()),
        pa.field("seed", pa.int64()),
        pa.field("run_key", pa.string()),
    ]
    for index, key in enumerate(table.design.keys):
        values = [point[index][1] for point in table.design.points]
        kind = pa.array(values).type if values else pa.float64()
        fields.append(pa.field(param_column(key), pa.float64() if pa.types.is_null(kind) else kind))
    fields += [pa.field(name, pa.float64()) for name in float_columns(table.design.channel_names)]
    fields += [
        pa.field("newton_max", pa.int64()),
        pa.field("status", pa.string()),
        pa.field("reason", pa.string()),
        pa.field("timeseries", pa.string()),
    ]
    return pa.schema(fields)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):  # not every file system lets a directory be fsynced
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def atomic_write(path: Path, write: Any) -> None:
    """Call write(tmp_path), fsync it and rename it over `path` (a crash leaves the old file or the new)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        with tmp.open("rb") as handle:
            os.fsync(handle.fileno())
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    _fsync_dir(path.parent)


def _better(new: Row, old: Row | None) -> bool:
    """A final row replaces a failed one; otherwise the first row written stays."""
    if old is None:
        return True
    return old["status"] not in FINAL_STATUSES and new["status"] in FINAL_STATUSES


class RunStore:
    """Rows of one output folder; `add` buffers, `flush` writes a part atomically, `finish` writes the table."""

    def __init__(self, out_dir: Path, schema: Any) -> None:
        self.out_dir = out_dir
        self.parts_dir = out_dir / PARTS
        self.schema = schema
        self._buffer: list[Row] = []
        self._float_columns = [f.name for f in schema if pa.types.is_float64(f.type)]
        self._last_flush = time.monotonic()
        self._sequence = 0
        try:
            self.parts_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PathError(out_dir, f"cannot create the output folder ({exc.strerror})") from None

    def _part_files(self) -> list[Path]:
        return sorted(self.parts_dir.glob("part-*.parquet"))

    def load(self) -> dict[str, Row]:
        """Every stored row by run_key (final rows win over failed ones). An unreadable part is set aside."""
        rows: dict[str, Row] = {}
        for stale in self.parts_dir.glob(".*.tmp"):  # a writer killed before its rename
            stale.unlink(missing_ok=True)
        for part in self._part_files():
            try:
                stored = pq.read_table(part).to_pylist()
            except (OSError, pa.ArrowException):
                part.rename(part.with_suffix(".unreadable"))
                continue
            for row in stored:
                if _better(row, rows.get(row["run_key"])):
                    rows[row["run_key"]] = row
        return rows

    def complete(self, row: Row) -> Row:
        """`row` with NaN in every float column it lacks (a channel that its run's configuration does not have,
        or any channel of a failed run)."""
        missing = [name for name in self._float_columns if name not in row]
        return {**row, **dict.fromkeys(missing, math.nan)} if missing else row

    def add(self, row: Row) -> Row:
        """Buffer a finished row, completed; written within FLUSH_SECONDS (checked on every add)."""
        row = self.complete(row)
        self._buffer.append(row)
        if len(self._buffer) >= FLUSH_ROWS or time.monotonic() - self._last_flush >= FLUSH_SECONDS:
            self.flush()
        return row

    def flush(self) -> None:
        """Write the buffered rows as one new part file."""
        self._last_flush = time.monotonic()
        if not self._buffer:
            return
        self._sequence += 1
        name = f"part-{time.time_ns():020d}-{os.getpid()}-{self._sequence:06d}.parquet"
        table = pa.Table.from_pylist(self._buffer, schema=self.schema)
        atomic_write(self.parts_dir / name, lambda tmp: pq.write_table(table, tmp))
        self._buffer.clear()

    def finish(self, table: RunTable, stored: Mapping[str, Row]) -> list[Row]:
        """Write runs.parquet and runs.csv: the current table's rows sorted by run_id; compact the parts.

        `stored` holds the rows by run_key; identity and parameters are taken from the table, so rows
        reused from an earlier, differently ordered design get this design's run_id and point."""
        self.flush()
        rows = []
        for spec in table.runs:
            row = stored.get(spec.run_key)
            if row is None:
                continue
            row = dict(row, run_id=spec.run_id, point=spec.point, seed=spec.seed)
            row.update({param_column(k): v for k, v in spec.params})
            rows.append(row)
        arrow = pa.Table.from_pylist(rows, schema=self.schema)
        atomic_write(self.out_dir / RUNS_PARQUET, lambda tmp: pq.write_table(arrow, tmp))
        atomic_write(self.out_dir / RUNS_CSV, lambda tmp: pa_csv.write_csv(arrow, tmp))
        self._compact(stored.values())
        return rows

    def _compact(self, rows: Iterable[Row]) -> None:
        """Replace the part files by one holding every stored row (the new one is written first)."""
        old = self._part_files()
        if len(old) <= 1:
            return
        by_schema: list[Row] = list(rows)
        names = set(self.schema.names)
        if any(set(row) - names for row in by_schema):  # rows of another design keep their own parts
            return
        self._buffer = by_schema
        self.flush()
        for part in old:
            part.unlink(missing_ok=True)
        _fsync_dir(self.parts_dir)


def read_runs(out_dir: Path) -> list[Row]:
    """The rows of a finished sweep's runs.parquet, in run_id order."""
    path = out_dir / RUNS_PARQUET
    if not path.is_file():
        raise PathError(out_dir, f"no {RUNS_PARQUET}: not a `roadheader-twin sweep` output folder")
    rows: list[Row] = pq.read_table(path).to_pylist()
    return rows
