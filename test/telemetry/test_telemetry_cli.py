"""`roadheader-twin telemetry ...` on bad input: one line naming what and where, exit 2, nothing published.

The OPC UA cases run against a real asyncua server (the controller stand-in) or a port nothing listens on.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from opcua_controller import Controller, free_port, node_id
from ros_listener import dds_helpers

CLI = [sys.executable, "-m", "roadheader_twin.cli", "telemetry"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*CLI, *args], env=dds_helpers.dds_env(dds_helpers.private_domain_id()),
                          capture_output=True, text=True, timeout=180, check=False)


def assert_one_line(done: subprocess.CompletedProcess[str], text: str) -> None:
    assert done.returncode == 2, done.stdout + done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and text in lines[0] and "Traceback" not in done.stderr, done.stderr



@pytest.fixture
def log(tmp_path: Path) -> Path:
    path = tmp_path / "plc.csv"
    path.write_text("time,n\n0.0,55\n0.1,54\n", encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("args", "text"),
    [(["--map", "n_head=n"], "--map 'n_head=n': no machine quantity 'n_head'"),
     (["--map", "head_speed_rpm=Drehzahl"], "no column 'Drehzahl' (for head_speed_rpm); the columns are 'time', 'n'"),
     (["--map", "head_speed_rpm=n", "--time-column", "Zeit"], "no column 'Zeit' (for time)"),
     ([], "--map: give at least one FIELD=COLUMN"),
     (["--map", "head_speed_rpm=n", "--rate", "-1"], "argument --rate: must be a finite number >= 0")],
)
def test_bad_log_arguments(log: Path, args: list[str], text: str) -> None:
    assert_one_line(run("csv", str(log), *args), text)


def test_a_missing_file_and_a_parquet_that_is_not(tmp_path: Path) -> None:
    assert_one_line(run("csv", str(tmp_path / "nope.csv"), "--map", "head_speed_rpm=n"), "FILE: not found")
    fake = tmp_path / "log.parquet"
    fake.write_text("time,n\n0,55\n", encoding="utf-8")
    assert_one_line(run("parquet", str(fake), "--map", "head_speed_rpm=n"), "cannot be read as PARQUET")


def test_an_endpoint_that_is_down() -> None:
    endpoint = f"opc.tcp://127.0.0.1:{free_port()}"
    assert_one_line(run("opcua", "--endpoint", endpoint, "--node", "head_speed_rpm=ns=2;s=Machine.HeadSpeed"),
                    f"--endpoint {endpoint}: cannot connect")


def test_a_node_the_controller_does_not_have(controller: Controller) -> None:
    done = run("opcua", "--endpoint", controller.endpoint, "--node", f"head_speed_rpm={node_id('HeadSpeed')}",
               "--node", "motor_power_kw=ns=2;s=Machine.Missing:W")
    assert_one_line(done, "--node motor_power_kw=ns=2;s=Machine.Missing: ")
    assert "BadNodeIdUnknown" in done.stderr


@pytest.mark.parametrize(
    ("args", "text"),
    [(["--endpoint", "tcp://x:1", "--node", "head_speed_rpm=ns=2;i=5"], "expected opc.tcp://HOST:PORT"),
     (["--endpoint", "opc.tcp://127.0.0.1:1", "--node", "head_speed_rpm=ns=two;i=5"], "not an OPC UA node id"),
     (["--endpoint", "opc.tcp://127.0.0.1:1"], "give at least one FIELD=NODEID"),
     (["--endpoint", "opc.tcp://127.0.0.1:1", "--node", "speed=ns=2;i=5"], "no machine quantity 'speed'")],
)
def test_bad_bridge_arguments(args: list[str], text: str) -> None:
    assert_one_line(run("opcua", *args), text)


@pytest.mark.parametrize(
    ("node", "param", "text"),
    [("machine_follower", "stale_after_s:=-1.0", "stale_after_s = -1.0: expected a finite number > 0"),
     ("machine_follower", "speed_range_rpm:=[50.0, 10.0]", "speed_range_rpm"),
     ("machine_follower", "stale_after:=1.0", "not a parameter of machine_follower"),
     ("machine_telemetry", "source:=modbus", "expected one of csv, parquet, opcua"),
     ("machine_player", "rate:=-2.0", "rate = -2.0")],
)
def test_bad_node_parameters_are_one_line_exit_2(node: str, param: str, text: str) -> None:
    done = subprocess.run([sys.executable, "-m", "roadheader_twin.ros.run", node, "--ros-args", "-p", param],
                          env=dds_helpers.dds_env(dds_helpers.private_domain_id()), capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 2, done.stdout + done.stderr
    output = (done.stdout + done.stderr).strip()
    assert text in output and "Traceback" not in output
