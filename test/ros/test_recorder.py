"""The recorder node as a real process recording real publisher processes over DDS (private domain).

SIGINT -> exit 0 and a complete bag holding every published message (reliable, KEEP_ALL: nothing lost),
bit-equal, stamped in sim time, with the offered QoS; split by duration; SIGKILL mid-run ->
`roadheader-twin bag repair` recovers every message of the chunks written, and the bag reads cleanly.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import dds_helpers
import numpy as np
import pytest
from mcap.reader import make_reader

from roadheader_twin import topics
from roadheader_twin.cli import main as cli_main
from roadheader_twin.io.bag.reader import bag_info, read_sensor_blocks, read_state_blocks
from roadheader_twin.ros.recorder import RecentKeys

pytestmark = pytest.mark.dds

PUBLISHER = Path(__file__).with_name("bag_publisher.py")
RECORDER = [sys.executable, "-m", "roadheader_twin.ros.recorder"]
READY_TIMEOUT = 30.0  # s; the recorder subscribes to known twin topics without waiting for discovery


@pytest.fixture(scope="module", autouse=True)
def interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


@pytest.fixture
def env() -> Iterator[dict[str, str]]:
    yield dds_helpers.dds_env(dds_helpers.private_domain_id())


def start_recorder(out: Path, env: dict[str, str], *params: str) -> subprocess.Popen[str]:
    """A recorder process on `out`; returns once it wrote its ready file."""
    args = [*RECORDER, "--ros-args", "-p", f"out_dir:={out}", "--log-level", "roadheader.recorder:=debug"]
    for p in params:
        args += ["-p", p]
    proc = dds_helpers.spawn_node_process(args, env)
    ready = out / ".recorder_ready"
    dds_helpers.wait_until(lambda: ready.is_file() or proc.poll() is not None, READY_TIMEOUT, "recorder ready")
    assert proc.poll() is None, dds_helpers.stop_process_group(proc)
    assert topics.ROTOR_STATE in json.loads(ready.read_text())["topics"]
    return proc


def publish(env: dict[str, str], *args: str) -> subprocess.Popen[str]:
    return dds_helpers.spawn_node_process([sys.executable, str(PUBLISHER), *args], env)


def wait_flushed(recorder: subprocess.Popen[str], at_least: int, timeout: float = 60.0) -> str:
    """Read the recorder's (debug) log until it reports `flushed N messages` with N >= at_least; the log so far."""
    assert recorder.stdout is not None
    seen, deadline = "", time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = recorder.stdout.readline()
        if not line:
            break
        seen += line
        found = re.search(r"flushed (\d+) messages", line)
        if found and int(found.group(1)) >= at_least:
            return seen
    raise AssertionError(f"the recorder never flushed {at_least} messages:\n{seen[-2000:]}")


def read_until(proc: subprocess.Popen[str], prefix: str, timeout: float = 60.0) -> tuple[int, str]:
    """Read the process' output until a line "<prefix> <n>"; returns n and the output so far."""
    assert proc.stdout is not None
    seen, deadline = "", time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen += line
        if line.startswith(prefix + " "):
            return int(line.split()[1]), seen
    raise AssertionError(f"no {prefix} line:\n{seen}")


def test_sigint_bag_is_complete_with_every_message(tmp_path: Path, env: dict[str, str]) -> None:
    out = tmp_path / "rec"
    recorder = start_recorder(out, env, "split_duration_s:=0.5")
    n_state, n_accel = 150, 40
    state_pub = publish(env, "--topic", topics.ROTOR_STATE, "--count", str(n_state), "--rate", "300")
    accel_pub = publish(env, "--topic", topics.ACCELERATION, "--count", str(n_accel), "--rate", "100",
                        "--best-effort", "--depth", "5")
    t_start_ns = time.time_ns()
    try:
        assert read_until(state_pub, "PUBLISHED")[0] == n_state  # reliable: every reader acknowledged
        assert read_until(accel_pub, "PUBLISHED")[0] == n_accel
        time.sleep(0.5)  # best effort has no acknowledgement: give the last samples time to arrive
    finally:
        dds_helpers.stop_process_group(state_pub)
        dds_helpers.stop_process_group(accel_pub)
    recorder.send_signal(signal.SIGINT)
    log, _ = recorder.communicate(timeout=20)
    assert recorder.returncode == 0, log
    assert not (out / ".recorder_ready").exists()

    info = bag_info(out)  # complete: reads through the summaries of every file
    assert len(info.files) >= 3  # 1.5 s of sim time split every 0.5 s
    state_topic = info.topic(topics.ROTOR_STATE)
    assert state_topic.count == n_state
    # the offered QoS as the graph reports it (rmw does not tell a publisher's history / depth: UNKNOWN, 0)
    assert [q.reliability.name for q in state_topic.qos] == ["RELIABLE"]
    assert state_topic.qos[0].durability.name == "VOLATILE"
    assert state_topic.type_hash.startswith("RIHS01_")
    block = read_state_blocks(out)  # contiguous: no gap, no duplicate
    assert block.first_index == 0 and len(block) == 100 * n_state
    accel_topic = info.topic(topics.ACCELERATION)
    assert [q.reliability.name for q in accel_topic.qos] == ["BEST_EFFORT"]
    assert 0.9 * n_accel <= accel_topic.count <= n_accel  # best effort on localhost: expect all
    assert read_sensor_blocks(out).first_index == 0 or accel_topic.count < n_accel

    # log time = the header stamp (sim time of the block's first sample); publish time = wall receive time
    state_messages = []
    for path in out.glob("*.mcap"):
        with path.open("rb") as stream:
            reader = make_reader(stream)
            state_messages += [m for _s, c, m in reader.iter_messages() if c.topic == topics.ROTOR_STATE]
    # every block once, at its sim time (100 x 0.1 ms apart). Not asserted in publish-time order: the DDS
    # reception timestamp of a sample the reliable protocol had to resend is later than that of the samples
    # after it, although rmw delivers them in order (seen in CI: blocks 120-132 resent after 133-149).
    assert sorted(m.log_time for m in state_messages) == [k * 10_000_000 for k in range(n_state)]
    publish_times = sorted(m.publish_time for m in state_messages)
    assert t_start_ns - 30e9 < publish_times[0] < publish_times[-1] < time.time_ns()


def test_sigkill_then_cli_repair_recovers_the_written_chunks(
    tmp_path: Path, env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "killed"
    recorder = start_recorder(out, env, "flush_period_s:=0.2")
    pub = publish(env, "--topic", topics.ROTOR_STATE, "--count", "0", "--rate", "300", "--ack-every", "25")
    try:
        acked = 0
        while acked < 200:
            acked, _ = read_until(pub, "ACKED")
        # until the recorder says everything acknowledged so far is in a chunk on disk (a fixed 0.6 s, 3 flush
        # periods, was not always enough on 2 busy cores)
        seen = wait_flushed(recorder, acked)
        recorder.send_signal(signal.SIGKILL)
        log, _ = recorder.communicate(timeout=10)
        log = seen + log
    finally:
        dds_helpers.stop_process_group(pub)
        dds_helpers.stop_process_group(recorder)
    assert recorder.returncode == -signal.SIGKILL
    flushed = [int(n) for n in re.findall(r"flushed (\d+) messages", log)]
    assert flushed, log

    assert cli_main(["bag", "repair", str(out)]) == 0
    said = capsys.readouterr().out
    info = bag_info(out)
    recovered = info.topic(topics.ROTOR_STATE).count
    rewritten = [int(n) for n in re.findall(r"rewritten, (\d+) messages", said)]
    assert rewritten and sum(rewritten) >= recovered, said  # the repair's report names what it kept
    assert recovered >= max(flushed[-1], acked) > 0
    block = read_state_blocks(out)  # a gap-free prefix of what was published
    assert block.first_index == 0 and len(block) == 100 * recovered
    assert np.isfinite(block.q).all()


@pytest.mark.parametrize(
    "param",
    ["log_time:=foo", "split_size_mb:=1.5", "split_duration_s:=-3.0", "discovery_period_s:=-1.0", "topics:=/clock"],
)
def test_bad_parameter_is_one_line_exit_2_and_leaves_no_bag(
    tmp_path: Path, env: dict[str, str], param: str
) -> None:
    out = tmp_path / "bag"
    proc = subprocess.run(
        [*RECORDER, "--ros-args", "-p", f"out_dir:={out}", "-p", param],
        env=env, capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("recorder: error:") and param.partition(":=")[0] in lines[0]
    assert not out.exists()  # checked before the bag directory is created


def test_qos_switch_mid_stream_writes_every_message_once(tmp_path: Path, env: dict[str, str]) -> None:
    # the recorder subscribes to the known acceleration topic best effort (its paced QoS) and upgrades to
    # reliable at its next graph poll once it sees a reliable publisher: with a 1 s poll, mid-stream
    out = tmp_path / "switch"
    recorder = start_recorder(out, env, "discovery_period_s:=1.0")
    n = 6000
    pub = publish(env, "--topic", topics.ACCELERATION, "--count", str(n), "--rate", "2000", "--depth", "5000",
                  "--ack-every", "1000")
    try:
        assert read_until(pub, "PUBLISHED")[0] == n  # reliable: the new subscription acknowledged every one
    finally:
        dds_helpers.stop_process_group(pub)
    recorder.send_signal(signal.SIGINT)
    log, _ = recorder.communicate(timeout=20)
    assert recorder.returncode == 0, log
    assert re.search(r"subscribed to \S*acceleration \S+ \(reliable\)", log), log  # the switch happened

    stamps = []
    for path in out.glob("*.mcap"):
        with path.open("rb") as stream:
            stamps += [m.log_time for _s, c, m in make_reader(stream).iter_messages() if c.topic == topics.ACCELERATION]
    # every block once: none lost in the switch (the old subscription covers it) and none twice (both
    # subscriptions deliver the samples of the overlap; in fast mode the reliable writer also resent a few
    # from before the switch, which is why the recorder remembers keys beyond it: test_recent_keys_*)
    assert len(stamps) == len(set(stamps)) == n


def test_recent_keys_drop_a_repeat_and_forget_beyond_their_size() -> None:
    recent = RecentKeys(3)
    gid = b"\x01" * 16
    assert [recent.add((gid, k)) for k in (1, 2, 1, 3, 2)] == [True, True, False, True, False]
    assert recent.add((b"\x02" * 16, 1))  # another publisher's sample 1 is not a repeat
    assert recent.add((gid, 1))  # 4 keys since: sample 1 is forgotten (bounded memory)
    assert not recent.add((gid, 3))


def test_readiness_waits_for_the_imu_of_every_configured_point(tmp_path: Path, env: dict[str, str]) -> None:
    """The recorder's readiness set comes from the run's configuration (config_file): an added sensor point and
    the shell's points are waited for like the base ones; nothing is read from a fixed channel list."""
    import yaml

    from roadheader_twin.core.config import load_config

    config = load_config("fp6", ["shell.enabled=true", "sensor_points.mid.ax.x2=0.5", "sensor_points.mid.ax.xh=0.5"])
    config_file = tmp_path / "config.yaml"
    config_file.write_text(yaml.safe_dump(config.to_dict(), sort_keys=False))
    out = tmp_path / "rec"
    recorder = start_recorder(out, env, f"config_file:={config_file}")
    try:
        ready = set(json.loads((out / ".recorder_ready").read_text())["topics"])
    finally:
        recorder.send_signal(signal.SIGTERM)
        recorder.wait(timeout=60)
    imu = {t.removeprefix(topics.IMU_PREFIX) for t in ready if t.startswith(topics.IMU_PREFIX)}
    assert imu == {"head", "spindle2", "spindle1", "shell", "cutting_arm", "mid"}
    assert {topics.FAULT_EVENTS, topics.OPERATING_POINT_APPLIED, topics.CLOCK} <= ready
