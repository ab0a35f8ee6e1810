"""One sweep from table to output folder: resume from the store, run what is missing, write the results.

DIR/sweep.json      what the sweep is (settings, design, seeds), written before any run
DIR/parts/          the row store while it runs (store.py)
DIR/runs.parquet    one row per run, sorted by run_id; DIR/runs.csv the same as CSV
DIR/summary.json    summary.py (+ sensitivity.py with --sensitivity)
DIR/report.html     report.py
DIR/timeseries/     with --keep-timeseries: RUN_KEY/timeseries.npz per run (workers must see DIR)
"""

from __future__ import annotations

import contextlib
import dataclasses
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roadheader_twin.output import write_json
from roadheader_twin.sweep.design import RunTable
from roadheader_twin.sweep.engine import SweepEngine
from roadheader_twin.sweep.progress import SweepProgress
from roadheader_twin.sweep.store import FINAL_STATUSES, RunStore, row_schema
from roadheader_twin.sweep.summary import DEFAULT_TARGET_SEM, summarize
from roadheader_twin.sweep.task import Row

MANIFEST = "sweep.json"
SUMMARY = "summary.json"
REPORT = "report.html"
TIMESERIES = "timeseries"


@dataclass
class SweepOutcome:
    """What a sweep did: the table's rows (run_id order), the summary, and how many runs were computed now."""

    rows: list[Row]
    summary: dict[str, Any]
    computed: int
    reused: int
    wall_s: float
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def failed(self) -> int:
        """Runs recorded as failed (tried again by the next sweep into the same folder)."""
        return sum(r["status"] == "failed" for r in self.rows)


def manifest(table: RunTable) -> dict[str, Any]:
    """The content of sweep.json."""
    return {
        "settings": dataclasses.asdict(table.settings),
        "design": table.design.describe(),
        "seeds": list(table.seeds),
        "runs": len(table),
    }


def compute_rows(
    table: RunTable,
    store: RunStore,
    engine: SweepEngine,
    *,
    progress: bool = True,
    on_start: Callable[[int, int], None] | None = None,
) -> tuple[dict[str, Row], int, int]:
    """Load the stored rows, run every missing one; returns (rows by run_key, computed, reused).

    Rows are flushed to the store as they arrive and once more however this ends (Ctrl-C, a lost cluster)."""
    stored = store.load()
    missing = [s for s in table.runs if stored.get(s.run_key, {}).get("status") not in FINAL_STATUSES]
    reused = len(table) - len(missing)
    if on_start is not None:
        on_start(len(missing), reused)
    computed = 0

    with SweepProgress(len(table), already=reused, enabled=progress) as bar:

        def on_row(row: Row) -> None:
            nonlocal computed
            stored[row["run_key"]] = store.add(row)
            computed += 1
            bar.update(str(row["status"]))

        try:
            if missing:
                engine.map_rows(table.settings, missing, on_row)
        finally:
            store.flush()
    return stored, computed, reused


def write_results(
    table: RunTable, store: RunStore, stored: dict[str, Row], out_dir: Path, target_sem: float, report: bool
) -> tuple[list[Row], dict[str, Any], dict[str, Path]]:
    """runs.parquet / runs.csv, summary.json and report.html of the stored rows."""
    rows = store.finish(table, stored)
    data = summarize(table, rows, target_sem)
    if table.design.sensitivity:
        from roadheader_twin.sweep.sensitivity import sobol_indices

        data["sensitivity"] = sobol_indices(table, rows)
    files = {"runs": out_dir / "runs.parquet", "csv": out_dir / "runs.csv", "summary": out_dir / SUMMARY}
    write_json(files["summary"], data)
    if report:
        from roadheader_twin.sweep.report import write_report

        files["report"] = write_report(table, rows, data, out_dir / REPORT)
    return rows, data, files


def preload_report() -> threading.Thread:
    """Import the report's modules (matplotlib: ~0.5 s of CPU quiet) in a thread while the runs compute; the
    driver only waits then, and write_report finds them loaded. A failure shows at the real import."""

    def load() -> None:
        with contextlib.suppress(Exception):
            import roadheader_twin.sweep.report  # noqa: F401

    thread = threading.Thread(target=load, name="sweep-report-import", daemon=True)
    thread.start()
    return thread


def run_sweep(
    table: RunTable,
    out_dir: Path,
    engine: SweepEngine,
    *,
    target_sem: float = DEFAULT_TARGET_SEM,
    progress: bool = True,
    report: bool = True,
    on_start: Callable[[int, int], None] | None = None,
    close_engine_early: bool = False,
) -> SweepOutcome:
    """Run the missing runs of `table` into `out_dir` and write every result file.

    close_engine_early: once the runs are in, shut the engine down in the background while the results are
    written (the caller's `with` waits for it). On Ctrl-C the finished rows are written (runs.parquet,
    summary.json) before KeyboardInterrupt goes on."""
    start = time.perf_counter()
    store = RunStore(out_dir, row_schema(table))
    write_json(out_dir / MANIFEST, manifest(table))
    if report:
        preload_report()
    try:
        stored, computed, reused = compute_rows(table, store, engine, progress=progress, on_start=on_start)
    except KeyboardInterrupt:
        write_results(table, store, store.load(), out_dir, target_sem, report=False)
        raise
    if close_engine_early:
        engine.close_in_background()
    rows, data, files = write_results(table, store, stored, out_dir, target_sem, report)
    return SweepOutcome(rows, data, computed, reused, time.perf_counter() - start, files)
