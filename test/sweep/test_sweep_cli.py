"""`roadheader-twin sweep` as a user runs it: the output folder, Monte Carlo = mean of `simulate` runs,
one-line errors before any run, and a driver killed with SIGKILL that a re-run completes exactly once."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from sweep_helpers import twin
from twin_cli import REPO, twin_command

from roadheader_twin.cli import main
from roadheader_twin.sweep.store import PARTS, read_runs


def test_eight_seed_mean_equals_the_mean_of_eight_simulate_runs(tmp_path: Path) -> None:
    out = tmp_path / "mc"
    done = twin("sweep", "--condition", "fp6", "--seeds", "1-8", "--duration", "1", "--workers", "2",
                "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "8 runs: 8 ok, 0 diverged, 0 failed (8 computed now, 0 reused)" in done.stdout
    assert "Dask dashboard http://127.0.0.1:" in done.stderr
    rows = read_runs(out)
    simulated = {}
    for seed in range(1, 9):  # the sweep's default step is the accelerated one: simulate with the same --set
        run_dir = tmp_path / f"sim{seed}"
        assert main(["simulate", "--condition", "fp6", "--duration", "1", "--seed", str(seed), "--no-bag",
                     "--set", "integrator.step_control=period_error", "--out", str(run_dir)]) == 0
        simulated[seed] = json.loads((run_dir / "summary.json").read_text())["channels"]
    summary = json.loads((out / "summary.json").read_text())
    (point,) = summary["points"]
    for channel in ("head.ax", "head.ay"):
        per_run = [simulated[s][channel]["rms"] for s in range(1, 9)]
        assert [r[f"{channel}.rms"] for r in rows] == per_run  # bit for bit, run by run
        mc = point["channels"][channel]["rms"]
        assert mc["n"] == 8 and mc["mean"] == pytest.approx(float(np.mean(per_run)), rel=1e-14)
        assert mc["std"] == pytest.approx(float(np.std(per_run, ddof=1)), rel=1e-12)
    report = (out / "report.html").read_text()
    assert report.count("data:image/png;base64,") >= 2 and "<script" not in report
    assert (out / "runs.csv").read_text().count("\n") == 9


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--grid", "rotor.xi_hh=0.03,0.05"], "--grid rotor.xi_hh=0.03,0.05: unknown configuration key 'rotor.xi_hh'"),
        (["--grid", "rotor.xi_h=0.03,1.5"], "--grid rotor.xi_h=0.03,1.5: rotor.xi_h = 1.5: out of range"),
        (["--sample", "load.V_Z=0.4:0.1", "--samples", "4"], "--sample load.V_Z=0.4:0.1: LO = 0.4 must be smaller"),
        (["--sample", "load.V_Z=0.1:1.4", "--samples", "4"], "--sample load.V_Z=0.1:1.4: load.V_Z = 1.4: out of range"),
        (["--seeds", "9-1"], "--seeds '9-1': range 9-1 runs backwards"),
        (["--set", "rotor.xi_h=7"], "--set rotor.xi_h=7: rotor.xi_h = 7: out of range"),
    ],
)
def test_bad_input_is_one_line_exit_2_before_any_run(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "never"
    done = twin("sweep", *args, "--duration", "1", "--out", str(out), timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("roadheader-twin: error: ") and message in lines[0], done.stderr
    assert not out.exists()  # nothing was started, nothing written


def test_a_driver_killed_mid_sweep_finishes_every_run_exactly_once(tmp_path: Path) -> None:
    out = tmp_path / "resume"
    args = ["sweep", "--seeds", "1-16", "--duration", "1", "--workers", "2", "--out", str(out)]
    driver = subprocess.Popen([*twin_command(), *args], cwd=REPO, start_new_session=True,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while not list((out / PARTS).glob("part-*.parquet")):
        assert driver.poll() is None and time.monotonic() < deadline, "the sweep ended before a part was written"
        time.sleep(0.05)
    os.killpg(driver.pid, signal.SIGKILL)  # the driver and its LocalCluster, with no chance to clean up
    driver.wait()
    assert not (out / "runs.parquet").exists()
    stored = sum(pq.read_table(p).num_rows for p in (out / PARTS).glob("part-*.parquet"))
    assert 0 < stored < 16
    done = twin(*args)
    assert done.returncode == 0, done.stderr
    assert f"16 runs: 16 ok, 0 diverged, 0 failed ({16 - stored} computed now, {stored} reused)" in done.stdout
    rows = read_runs(out)
    assert [r["run_id"] for r in rows] == list(range(16)) and [r["seed"] for r in rows] == list(range(1, 17))
    assert len({r["run_key"] for r in rows}) == 16 and all(r["status"] == "ok" for r in rows)
    again = twin(*args)
    assert "(0 computed now, 16 reused)" in again.stdout
    assert re.search(r"head.ax rms [\d.]+ ± [\d.]+ m/s\^2 \(n = 16\)", again.stdout)


def test_ctrl_c_writes_the_finished_rows_and_exits_130(tmp_path: Path) -> None:
    out = tmp_path / "interrupted"
    driver = subprocess.Popen([*twin_command(), "sweep", "--seeds", "1-16", "--duration", "1", "--workers", "2",
                               "--out", str(out)], cwd=REPO, start_new_session=True, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not list((out / PARTS).glob("part-*.parquet")):
        assert driver.poll() is None and time.monotonic() < deadline, "the sweep ended before a part was written"
        time.sleep(0.05)
    os.killpg(driver.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the driver and its local workers
    _, err = driver.communicate(timeout=120)
    assert driver.returncode == 130 and err.strip().splitlines()[-1] == "roadheader-twin: interrupted"
    assert "Traceback" not in err  # the workers ignore it; the driver closes them
    summary = json.loads((out / "summary.json").read_text())
    rows = read_runs(out)
    assert 0 < len(rows) == summary["runs"]["ok"] < 16 and summary["runs"]["missing"] == 16 - len(rows)


def test_an_added_point_and_the_shell_channels_are_columns_of_the_sweep(tmp_path: Path) -> None:
    """The configuration's sensor points are the sweep's only channel list: an added point and the shell's three
    channels get their columns, finite, and their summary; a grid point without the shell has NaN for those."""
    out = tmp_path / "points"
    done = twin("sweep", "--condition", "fp6", "--seeds", "1", "--duration", "0.2", "--workers", "1",
                "--set", "sensor_points.mid.ax.x2=0.5", "--set", "sensor_points.mid.ax.xh=0.5",
                "--grid", "shell.enabled=true,false", "--out", str(out))
    assert done.returncode == 0, done.stderr
    with_shell, without = read_runs(out)
    added = ("mid.ax", "shell.ax", "shell.ay", "cutting_arm.ay")
    for channel in ("head.ax", "head.alpha", *added):
        assert np.isfinite(with_shell[f"{channel}.rms"]) and with_shell[f"{channel}.rms"] > 0, channel
    assert np.isfinite(without["mid.ax.rms"]) and all(np.isnan(without[f"{c}.rms"]) for c in added[1:])
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["points"][0]["channels"]) == [*(
        "head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay", "head.alpha"),
        "shell.ax", "shell.ay", "cutting_arm.ay", "mid.ax"]
    assert summary["points"][1]["channels"]["shell.ax"]["rms"]["n"] == 0
    assert "cutting_arm.ay RMS" in (out / "report.html").read_text()
