"""`roadheader-twin up --machine-emulator fp10` on one computer: the twin (fp6) and a second twin as the machine
(fp10, its own seed) in /machine, over real DDS (private domain), paced, 3 s of sim time.

The machine's controller emulator reports the fp10 point. Block by block the head speed and the motor power
scatter with the chi-square loads: offline at fp10 (seed 2, 2 s) the block values have a standard deviation
of 0.56 r/min (2 %) and 38 kW (15 %) about means of 26.9 r/min and 254 kW (the warm-up's transient
included). So: the mean over the >= 10 blocks heard within 1.5 % of 27 r/min (> 5 standard errors) and
within 6 % of P_cut = 260 kW (> 3 standard errors plus the 2.3 % measured offset), every block within 10 % /
50 %; swing 1.0 m/min, f 10; the
machine's accelerations arrive on /machine/acceleration besides the twin's own; the follower requests the
machine's point of the twin; and the run ends by itself, exit 0, with the machine's topics in its report.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from roadheader_twin_msgs.msg import AccelerationBlock, MachineState, OperatingPoint
from ros_listener import Listener, dds_helpers

from roadheader_twin import topics
from roadheader_twin.core.config import load_config

pytestmark = [pytest.mark.dds, pytest.mark.slow]

CLI = [sys.executable, "-m", "roadheader_twin.cli"]


@pytest.fixture
def listener() -> Iterator[Listener]:
    made = Listener(dds_helpers.private_domain_id(),
                    {topics.MACHINE_STATE: MachineState, topics.OPERATING_POINT: OperatingPoint,
                     topics.MACHINE_ACCELERATION: AccelerationBlock, topics.ACCELERATION: AccelerationBlock},
                    best_effort=(topics.MACHINE_ACCELERATION, topics.ACCELERATION))
    yield made
    made.close()


def test_the_whole_loop_runs_on_one_computer(tmp_path: Path, listener: Listener) -> None:
    fp10 = load_config("fp10")
    run = subprocess.run(
        [*CLI, "up", "--condition", "fp6", "--machine-emulator", "fp10", "--duration", "3", "--log-dir",
         str(tmp_path / "logs")],
        env=dds_helpers.dds_env(dds_helpers.private_domain_id()), capture_output=True, text=True, timeout=900,
        check=False,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "machine emulator fp10 (seed 2) in /machine" in run.stdout
    states = [m for _, m in listener.messages(topics.MACHINE_STATE)]
    assert len(states) >= 10  # 35 blocks in 3.5 s; the listener may join late
    speeds = np.array([m.head_speed_rpm for m in states])
    powers = np.array([m.motor_power_kw for m in states])
    p_cut_kw = fp10.load.P_cut * 1e-3
    assert abs(speeds.mean() - 27.0) < 0.015 * 27.0 and np.all(np.abs(speeds - 27.0) < 0.10 * 27.0)
    assert abs(powers.mean() - p_cut_kw) < 0.06 * p_cut_kw and np.all(np.abs(powers - p_cut_kw) < 0.5 * p_cut_kw)
    assert {m.swing_m_per_min for m in states} == {fp10.drive.swing_m_per_min}
    assert {m.rock_f for m in states} == {10.0} and {m.source for m in states} == {"emulator"}
    requests = [m for _, m in listener.messages(topics.OPERATING_POINT)]
    assert requests and abs(requests[-1].speed_rpm - 27.0) < 0.10 * 27.0 and requests[-1].rock_f == 10.0
    assert listener.messages(topics.MACHINE_ACCELERATION) and listener.messages(topics.ACCELERATION)
    assert "/machine/acceleration" in run.stdout and "/roadheader/acceleration" in run.stdout
    counts = json.loads((tmp_path / "logs" / "machine_follower.json").read_text())["counts"]
    # the machine streams from its own start: a follower slow to start on a loaded machine misses its first blocks
    assert counts["samples"] >= 10 and counts["held"] <= 0.1 * counts["samples"]  # the machine is plausible


def test_up_follow_runs_the_follower_for_a_real_machines_telemetry(tmp_path: Path) -> None:
    # the twin with --follow; the "machine" is a PLC log replayed by `telemetry csv` meanwhile
    log = tmp_path / "plc.csv"
    log.write_text("time,n,f\n" + "".join(f"{0.1 * k:.1f},{55.0 - 0.5 * k},{6 if k < 10 else 10}\n"
                                          for k in range(20)), encoding="utf-8")
    env = dds_helpers.dds_env(dds_helpers.private_domain_id())
    up = dds_helpers.spawn_node_process([*CLI, "up", "--follow", "--duration", "8", "--log-dir",
                                         str(tmp_path / "logs")], env)
    try:
        replay = subprocess.run([*CLI, "telemetry", "csv", str(log), "--map", "head_speed_rpm=n", "--map",
                                 "rock_f=f", "--wait-for-subscribers", "300"], env=env, capture_output=True,
                                text=True, timeout=400, check=False)
        assert replay.returncode == 0, replay.stderr
        output, _ = up.communicate(timeout=600)
    finally:
        dds_helpers.stop_process_group(up)
    assert up.returncode == 0, output[-3000:]
    assert "machine_follower /machine/state -> /roadheader/operating_point" in output
    summary = json.loads((tmp_path / "logs" / "machine_follower.json").read_text())
    assert summary["counts"]["samples"] == 20 and summary["counts"]["requests"] == 20  # 0.5 r/min steps
    assert summary["last_request"]["speed_rpm"] == 45.5 and summary["last_request"]["rock_f"] == 10.0


def test_fast_mode_and_a_bad_machine_condition_are_refused_before_anything_starts(tmp_path: Path) -> None:
    for extra, text in ((["--machine-emulator", "fp10", "--mode", "fast"], "--machine-emulator: paced mode only"),
                        (["--machine-emulator", "fp10", "--machine-set", "drive.speed_rpm=-3"],
                         "--machine-set drive.speed_rpm=-3: drive.speed_rpm = -3: out of range"),
                        (["--machine-emulator", "nope"], "--machine-emulator 'nope': expected one of fp6, fp10")):
        done = subprocess.run([*CLI, "up", "--duration", "1", *extra],
                              capture_output=True, text=True, timeout=120, check=False)
        assert done.returncode == 2 and text in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1
