"""The node processes and `roadheader-twin up`: parameter errors, Ctrl-C without orphans, a crashed node,
paced mode at 1.0x wall clock, the launch file."""

from __future__ import annotations

import itertools
import json
import os
import py_compile
import signal
import subprocess
import sys
import time
from pathlib import Path

import dds_helpers
import numpy as np
import pipeline_helpers
import pytest

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import sensor_block_from_msg

pytestmark = pytest.mark.dds

UP = [sys.executable, "-m", "roadheader_twin.cli", "up"]
RUN_ID_ENV = "ROADHEADER_TWIN_RUN_ID"


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


@pytest.mark.parametrize(
    ("node", "args", "expected"),
    [
        ("load_generator", ["-p", "seed:=["], "bad ROS arguments: Couldn't parse parameter override rule"),
        ("rotor_simulator", ["--params-file"], "bad ROS arguments: Couldn't parse trailing --params-file flag"),
        ("load_generator", ["-p", "sede:=5"], "parameter sede = 5: not a parameter of load_generator"),
        ("virtual_accelerometer", ["-p", "clok_rate:=50.0"], "clok_rate = 50.0: not a parameter of virtual_acc"),
        # keys other twin nodes declare (shared params files) are left alone: only `sede` is named
        ("player", ["-p", "bag:=bags/fp6_sample", "-p", "clock_rate:=50.0", "-p", "window_s:=2.0", "-p", "seed:=3",
                    "-p", "sede:=1"], "parameter sede = 1: not a parameter of player nor of any other twin node ("),
        ("recorder", ["-p", "out_dir:=/tmp/x", "-p", "faults:=['faults.unbalance.mass_eccentricity=5']",
                      "-p", "sede:=1"], "parameter sede = 1: not a parameter of recorder nor of any other twin node ("),
        ("recorder", ["-p", "out_dir:=/tmp/x", "-p", "flush_period_s:=0.0"], "flush_period_s = 0.0: expected a numb"),
        ("player", ["-p", "bag:=bags/fp6_sample", "-p", "rate:=.nan"], "parameter rate = nan: expected a finite"),
        ("player", ["-p", "bag:=bags/fp6_sample", "-p", "clock_rate_hz:=0"], "clock_rate_hz = 0.0: expected a num"),
    ],
)
def test_bad_ros_arguments_exit_2_with_one_line(node: str, args: list[str], expected: str) -> None:
    """Malformed ROS arguments, an undeclared parameter, a non-finite or zero rate: one line, exit 2, through
    the executables' entry (ros/run.py)."""
    env = pipeline_helpers.node_env(dds_helpers.private_domain_id())
    cmd = [sys.executable, "-m", "roadheader_twin.ros.run", node, "--ros-args", *args]
    result = subprocess.run(cmd, env=env, cwd=dds_helpers.REPO, capture_output=True, text=True, timeout=60, check=False)
    lines = [line for line in (result.stdout + result.stderr).splitlines() if line.strip()]
    assert result.returncode == 2, lines
    assert len(lines) == 1, lines
    assert expected in lines[0], lines


def test_command_line_parameter_wins_over_the_params_file(tmp_path: Path) -> None:
    """twin_params.yaml's node section sets clock_rate; `-p clock_rate:=...` after it still wins (here a bad
    value, so the node names it and exits 2 at once)."""
    shipped = dds_helpers.REPO / "config" / "twin_params.yaml"
    args = [sys.executable, "-m", "roadheader_twin.ros.rotor_simulator", "--ros-args"]
    args += ["--params-file", str(shipped), "-p", "clock_rate:=-5.0"]
    env = pipeline_helpers.node_env(dds_helpers.private_domain_id())
    result = subprocess.run(args, env=env, capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "parameter clock_rate = -5.0: expected a number > 0" in result.stderr


@pytest.mark.parametrize(
    ("node", "param", "expected"),
    [
        ("load_generator", "seed:=abc", "parameter seed = 'abc': expected an integer"),
        ("load_generator", "load_block_size:=0", "parameter load_block_size = 0: expected an integer >= 1"),
        ("rotor_simulator", "mode:=slow", "parameter mode = 'slow': expected one of paced, fast"),
        ("rotor_simulator", "duration:=-1.0", "parameter duration = -1.0: expected a number > 0"),
        ("virtual_accelerometer", "overrides:=['foo.bar=1']", "unknown key 'foo.bar'"),
        ("virtual_accelerometer", "config.sensor.sample_rate:=abc", "parameter config.sensor.sample_rate = 'abc'"),
    ],
)
def test_bad_parameter_exits_2_with_one_line(node: str, param: str, expected: str) -> None:
    """A wrong type, value or configuration key: one log line naming the parameter, exit code 2, no traceback."""
    env = pipeline_helpers.node_env(dds_helpers.private_domain_id())
    args = [sys.executable, "-m", f"roadheader_twin.ros.{node}", "--ros-args", "-p", param]
    result = subprocess.run(args, env=env, capture_output=True, text=True, timeout=60, check=False)
    lines = [line for line in (result.stdout + result.stderr).splitlines() if line.strip()]
    assert result.returncode == 2, lines
    assert len(lines) == 1, lines
    assert expected in lines[0] and f"[{node}]" in lines[0] and "[ERROR]" in lines[0]


def test_params_file_is_read(tmp_path: Path) -> None:
    """config/twin_params.yaml + a `/**/node` section: the node reads it (a bad value there names itself)."""
    params = tmp_path / "p.yaml"
    params.write_text("/**/rotor_simulator:\n  ros__parameters:\n    clock_rate: -5.0\n")  # any namespace
    shipped = dds_helpers.REPO / "config" / "twin_params.yaml"
    args = [sys.executable, "-m", "roadheader_twin.ros.rotor_simulator", "--ros-args"]
    args += ["--params-file", str(shipped), "--params-file", str(params)]
    env = pipeline_helpers.node_env(dds_helpers.private_domain_id())
    result = subprocess.run(args, env=env, capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 2
    assert "parameter clock_rate = -5.0: expected a number > 0" in result.stderr


def _processes_of_run(up_pid: int) -> list[int]:
    """Live processes whose environment carries this bring-up's run id (any node, any child of one)."""
    marker = f"{RUN_ID_ENV}={up_pid}-".encode()
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / "environ").read_bytes()
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if marker in environ and state != "Z":
            found.append(int(entry.name))
    return found


def _start_up(tmp_path: Path, *args: str) -> subprocess.Popen[str]:
    env = dds_helpers.dds_env(dds_helpers.private_domain_id())
    return subprocess.Popen(
        [*UP, "--log-dir", str(tmp_path), *args],
        env=env,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def _read_until(proc: subprocess.Popen[str], text: str, timeout: float = 40.0) -> str:
    """The process' output up to and including the first line that contains `text` (AssertionError if none)."""
    assert proc.stdout is not None
    seen, deadline = "", time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen += line
        if text in line:
            return seen
    raise AssertionError(f"no line with {text!r}:\n{seen}")


def _wait_running(tmp_path: Path, proc: subprocess.Popen[str]) -> dict[str, int]:
    """Until the three nodes run and the load generator publishes; node -> pid."""
    dds_helpers.wait_until(
        lambda: (
            proc.poll() is not None
            or all("readers confirmed" in _read(tmp_path / f"{n}.log") for n in ("load_generator", "rotor_simulator"))
        ),
        60,
        "the load generator and the rotor simulator to publish",
    )
    assert proc.poll() is None, proc.communicate()[0]
    pids: dict[str, int] = json.loads((tmp_path / "processes.json").read_text())
    return pids


def _sim_time(summary: Path) -> float:
    """sim_time_s of a node's summary file (its heartbeat), 0 before the first."""
    try:
        return float(json.loads(summary.read_text())["sim_time_s"])
    except (OSError, ValueError, KeyError):
        return 0.0


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except OSError:
        return ""


def test_up_sigint_stops_everything(tmp_path: Path) -> None:
    """SIGINT to `up`: the run ends early through the end-of-run marker, a report, exit 130, no process left.

    A second Ctrl-C while `up` is stopping the nodes changes nothing (it escalates by itself)."""
    proc = _start_up(tmp_path, "--duration", "60")
    try:
        pids = _wait_running(tmp_path, proc)
        assert set(pids) == {"load_generator", "rotor_simulator", "virtual_accelerometer"}
        assert len(_processes_of_run(proc.pid)) >= 3
        time.sleep(1.0)
        os.kill(proc.pid, signal.SIGINT)
        # the second Ctrl-C once `up` says it is stopping (a fixed 0.3 s could land before, on a busy machine)
        seen = _read_until(proc, "interrupted, ending the run")
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGINT)
        output, _ = proc.communicate(timeout=40)
        output = seen + output
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 130, output
    assert "run interrupted" in output and "/roadheader/rotor_state" in output, output
    assert _processes_of_run(proc.pid) == []
    for pid in pids.values():
        assert not Path(f"/proc/{pid}").exists()
    for node in pids:  # every node ended through the marker and wrote its summary
        assert "end of run" in _read(tmp_path / f"{node}.log"), node
        assert json.loads((tmp_path / f"{node}.json").read_text())["exit_code"] == 0


def test_up_reports_a_crashed_node(tmp_path: Path) -> None:
    """A node killed mid-run: `up` names it with its exit code and log tail, stops the rest, exit 1."""
    proc = _start_up(tmp_path, "--duration", "60")
    try:
        pids = _wait_running(tmp_path, proc)
        dds_helpers.wait_until(lambda: _sim_time(tmp_path / "rotor_simulator.json") >= 1.0, 60, "1 s of sim time")
        os.kill(pids["rotor_simulator"], signal.SIGKILL)
        output, _ = proc.communicate(timeout=40)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 1, output
    assert "rotor_simulator exited with code -9" in output, output
    assert "readers confirmed" in output  # the tail of its log
    reached = float(output.split("run failed: sim time ")[1].split()[0])
    assert reached >= 1.0, output  # what was reached (the last heartbeat, or the accelerometer's), not 0
    assert _processes_of_run(proc.pid) == []


def test_up_fails_a_stopped_node(tmp_path: Path) -> None:
    """A node that stops responding (SIGSTOP) in a paced run: `up` kills it, names it, stops the rest, exit 1."""
    proc = _start_up(tmp_path, "--duration", "60", "--silence-timeout", "2")
    try:
        pids = _wait_running(tmp_path, proc)
        os.kill(pids["rotor_simulator"], signal.SIGSTOP)
        output, _ = proc.communicate(timeout=60)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 1, output
    assert "rotor_simulator stopped responding (no heartbeat for" in output, output
    assert "T (stopped)" in output, output
    assert _processes_of_run(proc.pid) == []


def test_paced_mode_runs_at_wall_clock_rate(tmp_path: Path) -> None:
    """Paced: /clock sim time advances at 1.0x wall time within 2 % over >= 10 s; no AccelerationBlock lost."""
    domain = dds_helpers.private_domain_id()
    wanted = [topics.CLOCK, topics.ACCELERATION]
    with pipeline_helpers.collector(domain, wanted, fast=False) as c:
        time.sleep(0.5)  # the collector is discovered while the nodes discover each other
        proc = _start_up(tmp_path, "--duration", "11", "--domain-id", str(domain))
        try:
            output, _ = proc.communicate(timeout=90)
        finally:
            dds_helpers.stop_process_group(proc)
        clock = c.messages(topics.CLOCK)
        blocks = [sensor_block_from_msg(m) for m in c.got(topics.ACCELERATION)]
    assert proc.returncode == 0, output
    ticks = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in clock]
    (w0, _), (w1, _) = ticks[0], ticks[-1]
    assert w1 - w0 >= 10.0, (ticks[0], ticks[-1])
    # the rate from the lower envelope of reception - sim time in the first and the last quarter: a busy
    # machine only delays a tick, and one stalled end tick must not move the rate (it did by ~1 % per 100 ms)
    wall, sim = np.array([t for t, _ in ticks]), np.array([s for _, s in ticks])
    quarter = len(ticks) // 4
    first, last = slice(0, quarter), slice(len(ticks) - quarter, len(ticks))
    span = float(np.median(sim[last]) - np.median(sim[first]))
    lag = float(np.percentile(wall[last] - sim[last], 5) - np.percentile(wall[first] - sim[first], 5))
    rate = span / (span + lag)
    assert rate == pytest.approx(1.0, rel=0.02), rate
    for before, after in itertools.pairwise(blocks):
        assert after.first_index == before.first_index + len(before), "a block was lost"
    assert {len(b) for b in blocks[:-2]} == {128}
    assert len(blocks[-1]) == 0 and blocks[-1].first_index == 23553  # the marker after 11.5 s * 2048 Hz + 1


def test_launch_file_compiles(tmp_path: Path) -> None:
    """launch/twin.launch.py is valid Python (launch itself is not installed here)."""
    py_compile.compile(str(dds_helpers.REPO / "launch" / "twin.launch.py"), cfile=str(tmp_path / "x.pyc"), doraise=True)


def test_up_record_fast_bag_equals_simulate(tmp_path: Path) -> None:
    """`up --mode fast --record DIR`: recorder first, stopped last; the bag's rotor states and loads are
    run()'s, bit for bit, and every reliable topic is complete (one end-of-run marker per block topic)."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.core.simulate import run
    from roadheader_twin.io.bag.reader import bag_info, read_load_blocks, read_state_blocks

    record = tmp_path / "rec"
    proc = _start_up(tmp_path, "--mode", "fast", "--duration", "1.0", "--seed", "2", "--record", str(record))
    try:
        output, _ = proc.communicate(timeout=90)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 0, output
    assert "recorded" in output, output
    info = {t.name: t.count for t in bag_info(record / "bag").topics}
    assert info[topics.ROTOR_STATE] == info[topics.CUTTING_LOAD] == 17  # 16 blocks + the marker
    assert info[topics.CLOCK] == 151
    table = [line.split() for line in output.splitlines() if line.startswith("  /")]  # topic published recorded
    assert len(table) >= 8 and all(int(pub) == int(rec) for _, pub, rec in table), output  # nothing twice
    ref = run(load_config("fp6"), 2, 1.0)
    states, loads = read_state_blocks(record / "bag"), read_load_blocks(record / "bag")
    assert states.q.tobytes() == ref.state().q.tobytes()
    assert states.qdd.tobytes() == ref.state().qdd.tobytes()
    assert loads.z_factor.tobytes() == np.concatenate([b.z_factor for b in ref.loads]).tobytes()
    assert _processes_of_run(proc.pid) == []


def test_up_record_into_an_existing_bag_keeps_the_earlier_logs(tmp_path: Path) -> None:
    """`up --record DIR` twice: the second stops with one line and exit 2 before it starts a node or writes
    DIR/logs, so the first run's bag keeps its logs (config.yaml, node logs, report.json)."""
    (tmp_path / "bag").mkdir()
    (tmp_path / "logs").mkdir()
    (tmp_path / "logs" / "report.json").write_text("first run")
    env = pipeline_helpers.node_env(dds_helpers.private_domain_id())
    result = subprocess.run(
        [*UP, "--mode", "fast", "--duration", "0.2", "--record", str(tmp_path)],
        env=env, capture_output=True, text=True, timeout=120, check=False,
    )
    assert result.returncode == 2, result.stdout + result.stderr
    assert result.stderr.strip().splitlines() == [
        f"roadheader-twin: error: {tmp_path / 'bag'}: exists already, not overwriting (use another --record DIR)"
    ]
    assert sorted(p.name for p in (tmp_path / "logs").iterdir()) == ["report.json"]
    assert (tmp_path / "logs" / "report.json").read_text() == "first run"


def test_up_fast_run_past_its_timeout_is_reported_failed(tmp_path: Path) -> None:
    """A fast run that has not ended by --timeout is stopped, every process ends, and it is not 'complete'."""
    proc = _start_up(tmp_path, "--duration", "60", "--mode", "fast", "--timeout", "1")
    try:
        output, _ = proc.communicate(timeout=60)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 1, output
    assert "run failed" in output and "did not finish within 1 s of wall time" in output, output
    assert _processes_of_run(proc.pid) == []
