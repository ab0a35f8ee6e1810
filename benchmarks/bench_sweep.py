"""Benchmark of `sweep`: speedup from 1 to 2 workers, engine overhead, per-run figures, driver memory.

For each worker count: an embedded LocalCluster (one thread per worker process) runs a Monte Carlo table of
`--runs` seeds of fp6 with the sweep's default accelerated step (integrator.step_control=period_error) through
the real driver path (engine + loss-free store into a temporary folder). Measured:
  * startup_s   cluster start + kernel compilation on every worker (the CompileKernels plugin)
  * sweep_s     wall time of the runs on the driver (submission to the last row stored)
  * task_s      per run, the worker's whole task: model assembly (static equilibrium, modal analysis for the
                step), integration, statistics and PSD peaks; wall_s of that is integration alone
  * overhead    (workers x sweep_s - sum task_s) / sum task_s: whatever the engine adds to the runs' compute
                (scheduling, transfer, the driver's store, idle workers at the tail)
  * finish_s    runs.parquet / runs.csv / summary.json (report.html apart, it is one-off)
and from them the wall time on N workers: startup + runs / N * (task_s + per-run engine cost).

`--memory-runs N` runs N synthetic rows (no simulation: the worker returns a full-width row) through the same
engine and store and reports the driver's maximum resident set, the figure the 10,000-run target is about.

usage: .venv/bin/python benchmarks/bench_sweep.py [--runs 200] [--duration 20] [--workers 1 2]
       .venv/bin/python benchmarks/bench_sweep.py --memory-runs 10000
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from roadheader_twin.core.config import load_config, sensor_channels
from roadheader_twin.sweep.design import RunSpec, SweepSettings, build_design, build_table, config_digest
from roadheader_twin.sweep.engine import SweepEngine
from roadheader_twin.sweep.runner import compute_rows, write_results
from roadheader_twin.sweep.store import RunStore, row_schema
from roadheader_twin.sweep.task import Row, empty_row, float_columns

EXTRAPOLATE_WORKERS = (1, 2, 4, 8, 16, 32, 64)
FP6_CHANNELS = tuple(c.name for c in sensor_channels(load_config("fp6")))  # the synthetic rows' columns
EXTRAPOLATE_RUNS = (200, 1000, 10_000)


def table_of(runs: int, duration: float, condition: str = "fp6") -> Any:
    design = build_design(condition, ())
    settings = SweepSettings(condition, (), duration, True, None, config_digest(condition))
    return build_table(settings, design, list(range(1, runs + 1)))


def measure(workers: int, runs: int, duration: float) -> dict[str, Any]:
    """One sweep of `runs` seeds on `workers` local workers."""
    table = table_of(runs, duration)
    load_before = os.getloadavg()
    start = time.perf_counter()
    with SweepEngine(workers=workers, dashboard=False) as engine, tempfile.TemporaryDirectory() as tmp:
        startup = time.perf_counter() - start
        store = RunStore(Path(tmp), row_schema(table))
        begin = time.perf_counter()
        stored, computed, _ = compute_rows(table, store, engine, progress=False)
        sweep_s = time.perf_counter() - begin
        begin = time.perf_counter()
        rows, _, _ = write_results(table, store, stored, Path(tmp), 0.01, report=False)
        finish_s = time.perf_counter() - begin
    assert computed == runs and all(r["status"] == "ok" for r in rows), "a benchmark run did not finish ok"
    task = [float(r["task_s"]) for r in rows]
    wall = [float(r["wall_s"]) for r in rows]
    compute = sum(task)
    return {
        "workers": workers,
        "runs": runs,
        "duration_s": duration,
        "startup_s": startup,
        "sweep_s": sweep_s,
        "finish_s": finish_s,
        "task_s_mean": statistics.fmean(task),
        "task_s_median": statistics.median(task),
        "wall_s_mean": statistics.fmean(wall),
        "compute_s": compute,
        "overhead": (workers * sweep_s - compute) / compute,
        "engine_s_per_run": (workers * sweep_s - compute) / runs,
        "load_before": load_before,
        "load_after": os.getloadavg(),
    }


def extrapolate(reference: dict[str, Any]) -> list[dict[str, Any]]:
    """Wall time on N workers from the per-run figures of a measurement."""
    per_run = reference["task_s_mean"] + max(reference["engine_s_per_run"], 0.0)
    return [
        {"runs": n_runs, **{f"{n}": reference["startup_s"] + math.ceil(n_runs / n) * per_run
                            for n in EXTRAPOLATE_WORKERS}}
        for n_runs in EXTRAPOLATE_RUNS
    ]


def synthetic_row(settings: SweepSettings, spec: RunSpec) -> Row:
    """A full-width row without a simulation (for the driver memory measurement)."""
    row = empty_row(spec, "ok", "")
    for i, name in enumerate(float_columns(FP6_CHANNELS)):
        row[name] = float(spec.seed * 1000 + i)
    return row


def memory(runs: int, workers: int) -> dict[str, Any]:
    """Driver max RSS for a sweep of `runs` synthetic rows through the engine and the store."""
    table = table_of(runs, 1.0)
    rss_start = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    start = time.perf_counter()
    with (
        SweepEngine(workers=workers, dashboard=False, compile_on_start=False) as engine,
        tempfile.TemporaryDirectory() as tmp,
    ):
        store = RunStore(Path(tmp), row_schema(table))
        stored = store.load()

        def on_row(row: Row) -> None:
            stored[row["run_key"]] = row
            store.add(row)

        engine.map_rows(table.settings, table.runs, on_row, function=synthetic_row)
        rows = store.finish(table, stored)
        parquet_mb = (Path(tmp) / "runs.parquet").stat().st_size / 1e6
    return {
        "runs": len(rows),
        "driver_max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "driver_rss_at_start_mb": rss_start,
        "runs_parquet_mb": parquet_mb,
        "wall_s": time.perf_counter() - start,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--memory-runs", type=int, default=0, help="driver memory with N synthetic rows instead")
    parser.add_argument("--json", type=Path, help="also write the results here")
    args = parser.parse_args()
    out: dict[str, Any] = {"machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs"}
    if args.memory_runs:
        out["memory"] = memory(args.memory_runs, 2)
        print(json.dumps(out, indent=2))
    else:
        results = [measure(w, args.runs, args.duration) for w in args.workers]
        out["results"] = results
        for r in results:
            print(
                f"{r['workers']} workers: {r['runs']} runs of {r['duration_s']:g} s in {r['sweep_s']:.1f} s "
                f"(startup {r['startup_s']:.1f} s), task {r['task_s_mean']:.3f} s/run (integration "
                f"{r['wall_s_mean']:.3f}), engine overhead {100 * r['overhead']:.1f} %, "
                f"load {r['load_before'][0]:.1f} -> {r['load_after'][0]:.1f}"
            )
        if len(results) > 1:
            out["speedup"] = results[0]["sweep_s"] / results[-1]["sweep_s"]
            print(f"speedup {results[0]['workers']} -> {results[-1]['workers']} workers: {out['speedup']:.2f}x")
        out["extrapolation_s"] = extrapolate(results[0])
        print("extrapolated wall s (from the first measurement's per-run figures):")
        print("runs  " + "  ".join(f"{n:>7d}w" for n in EXTRAPOLATE_WORKERS))
        for line in out["extrapolation_s"]:
            print(f"{line['runs']:<6d}" + "  ".join(f"{line[str(n)]:8.1f}" for n in EXTRAPOLATE_WORKERS))
    if args.json is not None:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
