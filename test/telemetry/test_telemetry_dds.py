"""The machine's data in over real DDS: telemetry source processes -> /machine/state -> the machine_follower
process -> operating-point requests and /diagnostics, heard by a subscriber in this process (private domain).

* A bag of the machine's topics (MachineState) replayed by the existing player, and
* a PLC log (CSV) replayed by `roadheader-twin telemetry csv`: the follower node's requests are exactly those
  of the core Follower on the same rows (the node adds nothing and loses nothing), the ramp 55 -> 27 r/min
  and the step f 6 -> 10 included, and its one spike is held and reported STALE.
* A real asyncua server as the controller, `roadheader-twin telemetry opcua` as the bridge: a speed change on
  the controller becomes a request within FOLLOW_BOUND_S of wall time (one load block is 0.1 s; measured
  here ~30-60 ms, the bound is generous for a loaded 2-core machine), the boom angles arrive as JointState;
  a cut link turns the follower STALE ("no telemetry") and the bridge's status STALE, the link restored
  brings both back to OK; Ctrl-C ends the bridge with 130.
"""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from opcua_controller import Controller, LossyLink, node_id
from roadheader_twin_msgs.msg import OperatingPoint
from ros_listener import Listener, dds_helpers
from sensor_msgs.msg import JointState

from roadheader_twin import topics
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.telemetry.column_map import parse_map
from roadheader_twin.telemetry.follower import STALE, Follower, FollowerSettings
from roadheader_twin.telemetry.plc_log import LogFormat, read_plc_log
from roadheader_twin.telemetry.sample import MachineSample, machine_state_fields

pytestmark = pytest.mark.dds

CLI = [sys.executable, "-m", "roadheader_twin.cli"]
FOLLOWER = [sys.executable, "-m", "roadheader_twin.ros.run", "machine_follower", "--ros-args"]
FOLLOW_BOUND_S = 1.0
CSV_MAP = ["head_speed_rpm=n_kopf", "motor_power_kw=P_motor:W", "rock_f=f"]


def log_rows() -> list[tuple[float, float, float, float]]:
    """(t s, speed r/min, power W, f): 1 s at 55, a 1 s ramp to 27 (28 r/min/s), f 6 -> 10 at 2 s, a spike."""
    rows = []
    for k in range(31):
        t = round(0.1 * k, 1)
        speed = 55.0 if t <= 1.0 else max(27.0, 55.0 - 28.0 * (t - 1.0))
        power = 260e3 * speed / 55.0
        rows.append((t, speed, power, 6.0 if t < 2.0 else 10.0))
    rows[25] = (rows[25][0], 5.0, rows[25][2], rows[25][3])  # one implausible sample
    return rows


@pytest.fixture
def domain() -> int:
    return dds_helpers.private_domain_id()


@pytest.fixture
def listener(domain: int) -> Iterator[Listener]:
    # not /machine/state: a replay waits for one reader there, which must be the follower
    made = Listener(domain, {topics.OPERATING_POINT: OperatingPoint, topics.DIAGNOSTICS: DiagnosticArray,
                             topics.MACHINE_JOINT_STATES: JointState})
    yield made
    made.close()


def options(flag: str, items: list[str]) -> list[str]:
    return [word for item in items for word in (flag, item)]


def start(args: list[str], domain: int) -> subprocess.Popen[str]:
    return dds_helpers.spawn_node_process(args, dds_helpers.dds_env(domain))


def wait_for_follower(listener: Listener) -> None:
    for topic in (topics.OPERATING_POINT, topics.DIAGNOSTICS):
        dds_helpers.wait_until(lambda t=topic: listener.publishers(t) > 0, 60, f"the follower on {topic}")


def follower_counts(summary: Path) -> dict[str, int]:
    counts: dict[str, int] = json.loads(summary.read_text())["counts"]
    return counts


def follower_statuses(listener: Listener) -> list[tuple[float, object]]:
    return [(t, s) for t, m in listener.messages(topics.DIAGNOSTICS) for s in m.status
            if s.name == "machine_follower: telemetry"]


def test_a_plc_log_replayed_gives_the_cores_requests(tmp_path: Path, domain: int, listener: Listener) -> None:
    path = tmp_path / "plc.csv"
    path.write_text("time,n_kopf,P_motor,f\n" + "".join(f"{t},{n},{p},{f}\n" for t, n, p, f in log_rows()))
    summary = tmp_path / "follower.json"
    follower = start([*FOLLOWER, "-p", "stale_after_s:=30.0", "-p", f"summary_file:={summary}"], domain)
    try:
        wait_for_follower(listener)
        replay = subprocess.run(
            [*CLI, "telemetry", "csv", str(path), *options("--map", CSV_MAP),
             "--wait-for-subscribers", "60"],
            env=dds_helpers.dds_env(domain), capture_output=True, text=True, timeout=120, check=False,
        )
        assert replay.returncode == 0, replay.stderr
        assert "31 samples over 3.000 s, head speed 5..55 r/min" in replay.stdout
        expected = Follower(FollowerSettings(stale_after_s=30.0))
        samples = read_plc_log(path, "csv", parse_map(CSV_MAP), LogFormat())
        wanted = [r for s in samples if (r := expected.offer(s, s.t_s)) is not None]
        listener.wait(topics.OPERATING_POINT, lambda m: m.request_id == wanted[-1].request_id, 30)
    finally:
        dds_helpers.stop_process_group(follower)
    got = [m for _, m in listener.messages(topics.OPERATING_POINT)]
    assert [(m.request_id, m.speed_rpm, m.rock_f) for m in got] == [
        (r.request_id, r.speed_rpm, r.rock_f) for r in wanted
    ]
    assert got[0].speed_rpm == 55.0 and got[-1].speed_rpm == 27.0 and got[-1].rock_f == 10.0
    assert all(m.source == "telemetry" and math.isnan(m.swing_m_per_min) for m in got)
    assert 5.0 not in [m.speed_rpm for m in got]  # the spike was held
    held = [s for _, s in follower_statuses(listener) if s.level == bytes([STALE]) and "held" in s.message]
    assert held and "head speed jumped 27 -> 5" in held[0].message
    counts = follower_counts(summary)  # written at the follower's SIGINT
    assert counts["samples"] == 31 and counts["lost"] == 0 and counts["held"] == 1


def test_a_bag_of_the_machines_topics_replayed_by_the_player(tmp_path: Path, domain: int,
                                                               listener: Listener) -> None:
    bag = tmp_path / "machine_bag"
    samples = [MachineSample(t_s=100.0 + t, head_speed_rpm=n, motor_power_kw=p * 1e-3, rock_f=f, source="bag",
                             sequence=k + 1) for k, (t, n, p, f) in enumerate(log_rows())]
    with BagWriter(bag) as writer:
        for sample in samples:
            writer.write(topics.MACHINE_STATE, round(sample.t_s * 1e9), machine_state_fields(sample))
    summary = tmp_path / "follower.json"
    follower = start([*FOLLOWER, "-p", "stale_after_s:=30.0", "-p", f"summary_file:={summary}"], domain)
    try:
        wait_for_follower(listener)
        played = subprocess.run([*CLI, "play", str(bag), "--no-clock", "--wait-for-subscribers", "60"],
                                env=dds_helpers.dds_env(domain), capture_output=True, text=True, timeout=120,
                                check=False)
        assert played.returncode == 0, played.stderr
        expected = Follower(FollowerSettings(stale_after_s=30.0))
        wanted = [r for s in samples if (r := expected.offer(s, s.t_s)) is not None]
        listener.wait(topics.OPERATING_POINT, lambda m: m.request_id == wanted[-1].request_id, 30)
    finally:
        dds_helpers.stop_process_group(follower)
    got = [(m.request_id, m.speed_rpm, m.rock_f) for _, m in listener.messages(topics.OPERATING_POINT)]
    assert got == [(r.request_id, r.speed_rpm, r.rock_f) for r in wanted]
    assert follower_counts(summary)["samples"] == len(samples)


def test_opcua_controller_to_request_within_one_load_block_and_stale_on_a_cut_link(
    domain: int, listener: Listener, fresh_controller: Controller
) -> None:
    controller = fresh_controller
    link = LossyLink(controller).restore()
    follower = start([*FOLLOWER, "-p", "stale_after_s:=0.5", "-p", "diagnostic_period_s:=0.2"], domain)
    bridge: subprocess.Popen[str] | None = None
    try:
        wait_for_follower(listener)
        nodes = [f"head_speed_rpm={node_id('HeadSpeed')}", f"motor_power_kw={node_id('MotorPower')}:W",
                 f"boom_swing_rad={node_id('BoomSwing')}:deg", f"boom_lift_rad={node_id('BoomLift')}:deg"]
        bridge = start([*CLI, "telemetry", "opcua", "--endpoint", link.endpoint,
                        *options("--node", nodes)], domain)
        listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 55.0, 90)
        time.sleep(0.5)
        changed = time.monotonic()
        controller.set("HeadSpeed", 50.0)
        arrived, _ = listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 50.0, 30, after=changed)
        assert arrived - changed < FOLLOW_BOUND_S
        _, joints = listener.wait(topics.MACHINE_JOINT_STATES, lambda m: True, 10)
        assert list(joints.name) == ["boom_swing", "boom_lift"]
        assert list(joints.position) == pytest.approx([math.radians(3.0), math.radians(-2.0)])

        cut = time.monotonic()
        link.cut()
        _, status = listener.wait(topics.DIAGNOSTICS, lambda m: any(
            s.name == "machine_follower: telemetry" and s.level == bytes([STALE]) for s in m.status), 30, after=cut)
        stale = next(s for s in status.status if s.name == "machine_follower: telemetry")
        assert "no telemetry for" in stale.message and "the twin holds" in stale.message
        listener.wait(topics.DIAGNOSTICS, lambda m: any(
            s.name == "machine_telemetry: opcua" and s.level == bytes([STALE]) for s in m.status), 30, after=cut)
        requests_before = len(listener.messages(topics.OPERATING_POINT))
        restored = time.monotonic()
        link.restore()
        listener.wait(topics.DIAGNOSTICS, lambda m: any(
            s.name == "machine_follower: telemetry" and s.level == bytes([0]) for s in m.status), 60, after=restored)
        assert len(listener.messages(topics.OPERATING_POINT)) == requests_before  # still 50 r/min: no request
        values = {v.key: v.value for s in status.status if s.name == "machine_follower: telemetry" for v in s.values}
        assert values["stale_episodes"] == "1"
        bridge.send_signal(signal.SIGINT)
        assert bridge.wait(30) == 130
    finally:
        if bridge is not None:
            dds_helpers.stop_process_group(bridge)
        dds_helpers.stop_process_group(follower)
        link.cut()
