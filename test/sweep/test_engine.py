"""The engine on real Dask clusters: an embedded LocalCluster with 1 and 2 workers, a worker killed mid-sweep,
and a real `dask scheduler` with two `dask worker` processes on localhost, all giving the same rows."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from distributed import Client
from sweep_helpers import deterministic, small_table, twin

from roadheader_twin.sweep.api import evaluate, evaluate_table
from roadheader_twin.sweep.engine import SweepEngine
from roadheader_twin.sweep.runner import run_sweep
from roadheader_twin.sweep.store import read_runs
from roadheader_twin.sweep.task import Row


@pytest.fixture(scope="module")
def reference_rows() -> list[Row]:
    """The small table's rows on one local worker."""
    with SweepEngine(workers=1, dashboard=False) as engine:
        return evaluate_table(small_table(), engine)


def test_one_worker_rows_are_complete_and_physical(reference_rows: list[Row]) -> None:
    table = small_table()
    assert [r["run_key"] for r in reference_rows] == [s.run_key for s in table.runs]
    assert all(r["status"] == "ok" and r["reason"] == "" for r in reference_rows)
    for row in reference_rows:
        for channel in table.design.channel_names:
            rms, var, peak = row[f"{channel}.rms"], row[f"{channel}.variance"], row[f"{channel}.max"]
            assert 0 < rms <= peak and var <= rms**2 * (1 + 1e-12)  # variance removes the mean, RMS keeps it
        assert row["dt"] == 2.5e-4  # the accelerated step is the sweep default (period_error -> 250 us)
        assert 0.3 < row["head.ax.peak1_hz"] < 300 and row["head.ax.peak1_db"] >= row["head.ax.peak2_db"]
    # more damping of the head (A-D2) lowers the mean head RMS of the same four load realisations
    low, high = reference_rows[:4], reference_rows[4:]
    assert sum(r["head.ax.rms"] for r in high) < sum(r["head.ax.rms"] for r in low)


def test_two_workers_give_identical_rows(reference_rows: list[Row]) -> None:
    with SweepEngine(workers=2, dashboard=False) as engine:
        assert engine.threads() == 2
        rows = evaluate_table(small_table(), engine)
    assert [deterministic(r) for r in rows] == [deterministic(r) for r in reference_rows]


def test_a_run_lost_with_a_killed_worker_is_retried(reference_rows: list[Row]) -> None:
    table = small_table()
    arrived: list[Row] = []
    killed: list[str] = []
    with SweepEngine(workers=2, dashboard=False) as engine:
        client = engine.client

        def on_row(row: Row) -> None:
            arrived.append(row)
            if killed:
                return
            busy = [address for address, keys in client.processing().items() if keys]
            if busy:
                pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed.append(busy[0])

        engine.map_rows(table.settings, table.runs, on_row)
    assert killed, "no worker was busy when the first row arrived"
    assert sorted(r["run_key"] for r in arrived) == sorted(s.run_key for s in table.runs)  # each exactly once
    arrived.sort(key=lambda r: r["run_id"])
    assert [deterministic(r) for r in arrived] == [deterministic(r) for r in reference_rows]


def test_api_evaluates_parameter_sets_with_common_random_numbers(reference_rows: list[Row]) -> None:
    rows = evaluate([{"rotor.xi_h": 0.05}, {"rotor.xi_h": 0.03}], seeds=[1, 2, 3, 4], duration=1.0, workers=1)
    assert [(r["point"], r["seed"]) for r in rows] == [(p, s) for p in (0, 1) for s in (1, 2, 3, 4)]
    # the same runs as the grid sweep (candidate 0 is the grid's point 1): same keys, same numbers
    by_key = {r["run_key"]: deterministic(r) for r in reference_rows}
    for row in rows:
        expected = dict(by_key[row["run_key"]], run_id=row["run_id"], point=row["point"])
        assert deterministic(row) == expected


def test_equal_parameter_sets_run_once_and_each_gets_its_row(reference_rows: list[Row]) -> None:
    # two candidates with equal values have equal run keys, i.e. one Dask task key: calibrate's before/after
    # rows of a fit that could not move crashed with KeyError before the engine shared the row
    rows = evaluate([{"rotor.xi_h": 0.03}, {"rotor.xi_h": 0.03}], seeds=[1, 2], duration=1.0, workers=1)
    assert sorted((r["run_id"], r["point"], r["seed"]) for r in rows) == [(0, 0, 1), (1, 0, 2), (2, 1, 1), (3, 1, 2)]
    by_id = {r["run_id"]: deterministic(r) for r in rows}
    assert dict(by_id[2], run_id=0, point=0) == by_id[0] and dict(by_id[3], run_id=1, point=0) == by_id[1]


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _stop(process: subprocess.Popen[bytes]) -> None:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


@pytest.fixture
def dask_cluster(tmp_path: Path) -> Iterator[str]:
    """`dask scheduler` and `dask worker --nworkers 2` on 127.0.0.1 only, each in its own process group."""
    dask = str(Path(sys.executable).parent / "dask")
    address = f"tcp://127.0.0.1:{_free_port()}"
    logs = {name: (tmp_path / f"{name}.log").open("wb") for name in ("scheduler", "worker")}
    port = address.rsplit(":", 1)[1]
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"],
        stdout=logs["scheduler"], stderr=subprocess.STDOUT, start_new_session=True,
    )
    worker = subprocess.Popen(
        [dask, "worker", address, "--nworkers", "2", "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"],
        stdout=logs["worker"], stderr=subprocess.STDOUT, start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                with Client(address, timeout=5) as client:
                    client.wait_for_workers(2, timeout=max(1.0, deadline - time.monotonic()))
                break
            except OSError:
                if time.monotonic() > deadline or scheduler.poll() is not None:
                    raise
                time.sleep(0.5)
        yield address
    finally:
        _stop(worker)
        _stop(scheduler)
        for log in logs.values():
            log.close()


def test_sweep_on_a_real_scheduler_with_two_worker_processes(
    dask_cluster: str, reference_rows: list[Row], tmp_path: Path
) -> None:
    out = tmp_path / "sweep"
    done = twin("sweep", "--seeds", "1-4", "--grid", "rotor.xi_h=0.03,0.05", "--duration", "1",
                "--scheduler", dask_cluster, "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert f"to compute on 2 workers of scheduler {dask_cluster}" in done.stderr
    rows: list[dict[str, Any]] = read_runs(out)
    assert [deterministic(r) for r in rows] == [deterministic(r) for r in reference_rows]


def test_the_engine_closes_while_the_results_are_written(reference_rows: list[Row], tmp_path: Path) -> None:
    """run_sweep(close_engine_early=True): the workers shut down in the background while runs.parquet, summary
    and report are written; leaving the `with` waits for it, so no worker process outlives the sweep."""
    table = small_table()
    with SweepEngine(workers=1, dashboard=False) as engine:
        pids = list(engine.client.run(os.getpid).values())
        outcome = run_sweep(table, tmp_path, engine, progress=False, close_engine_early=True)
    assert engine._closer is None and engine._client is None and engine._cluster is None
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert (tmp_path / "report.html").stat().st_size > 10_000 and (tmp_path / "runs.parquet").is_file()
    assert [deterministic(r) for r in read_runs(tmp_path)] == [deterministic(r) for r in reference_rows]
    assert outcome.computed == len(table)
    engine.close()  # idempotent
