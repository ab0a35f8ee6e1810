"""`roadheader-twin play ... --as machine` over real DDS (private domain): an LMS recording as
/machine/acceleration with its own sample rate and start time, and a DAQ bag remapped into /machine.

The recording is a UFF 58 file written by the twin's own writer: two channels at 2048 Hz from t0 = 12.5 s,
1.5 s long (3072 samples = 24 blocks of 128). Played unpaced (reliable, keep all), every sample arrives, in
order, as written, stamped t0 + k x 128 / 2048 s, under the twin's channel name given by --map. Played at
1.0x, the player cannot be faster than the recording: its wall time is >= 0.95 x 1.5 s (a lower bound that
load cannot break).
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from roadheader_twin_msgs.msg import AccelerationBlock, ConditionIndicators
from ros_listener import Listener, dds_helpers

from roadheader_twin import topics
from roadheader_twin.core.channels import Channel
from roadheader_twin.io.bag.topics import RELIABLE_QOS
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.io.lms.uff import write_uff
from roadheader_twin.io.wire.messages import acceleration_block_fields, sensor_block_from_msg, stamp_ns
from roadheader_twin.telemetry.recording import recording_blocks

pytestmark = pytest.mark.dds

CLI = [sys.executable, "-m", "roadheader_twin.cli"]
FS, T0, N = 2048.0, 12.5, 3072


@pytest.fixture
def recording(tmp_path: Path) -> Path:
    t = T0 + np.arange(N) / FS
    rng = np.random.default_rng(7)
    channels = [
        Channel("CH03_head_x", "head", "+X", "m/s^2", FS, T0, 3.0 * np.sin(2 * np.pi * 44.9 * t)),
        Channel("CH04_head_y", "head", "+Y", "m/s^2", FS, T0, rng.normal(0.0, 1.0, N)),
    ]
    return write_uff(tmp_path / "scadas.uff", channels)


@pytest.fixture
def listener() -> Iterator[Listener]:
    made = Listener(dds_helpers.private_domain_id(),
                    {topics.MACHINE_ACCELERATION: AccelerationBlock, topics.ACCELERATION: AccelerationBlock})
    yield made
    made.close()


def play(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*CLI, "play", *args, "--as", "machine", "--wait-for-subscribers", "60"],
                          env=dds_helpers.dds_env(dds_helpers.private_domain_id()), capture_output=True, text=True,
                          timeout=180, check=False)


def test_a_recording_is_played_sample_for_sample_with_its_start_time(recording: Path, listener: Listener) -> None:
    done = play(str(recording), "--map", "head.ax=CH03_head_x", "--map", "head.ay=CH04_head_y", "--rate", "0")
    assert done.returncode == 0, done.stderr
    assert "2 channels (head.ax, head.ay) at 2048 Hz, 1.500 s from 12.5 s" in done.stdout
    listener.wait(topics.MACHINE_ACCELERATION, lambda m: int(m.first_sample_index) == round(T0 * FS) + N - 128, 30)
    blocks = [sensor_block_from_msg(m) for _, m in listener.messages(topics.MACHINE_ACCELERATION)]
    stamps = [stamp_ns(m.header.stamp) for _, m in listener.messages(topics.MACHINE_ACCELERATION)]
    assert len(blocks) == N // 128
    assert stamps == [round((T0 + k * 128 / FS) * 1e9) for k in range(N // 128)]
    assert [c.name for c in blocks[0].channels] == ["head.ax", "head.ay"]
    assert blocks[0].channels[0].cutoff_hz == pytest.approx(FS / 2.56)
    data = np.hstack([b.data for b in blocks])
    expected = recording_blocks(recording, {"head.ax": "CH03_head_x", "head.ay": "CH04_head_y"})
    assert np.array_equal(data, np.hstack([b.data for b in expected.blocks]))
    assert not listener.messages(topics.ACCELERATION)  # the twin's own topic untouched


def test_a_monitor_instance_on_the_machine_gives_the_recordings_own_numbers(recording: Path) -> None:
    # a monitor in /machine (as `baseline` / side-by-side run it) hears /machine/acceleration; its last window's
    # RMS and peak of head.ax are those of the file's samples in that window
    domain = dds_helpers.private_domain_id()
    listener = Listener(domain, {"/machine/condition": ConditionIndicators})
    monitor = dds_helpers.spawn_node_process(
        [sys.executable, "-m", "roadheader_twin.ros.run", "monitor", "--ros-args", "-r", "__ns:=/machine",
         "-p", "reliable_input:=true"], dds_helpers.dds_env(domain))
    try:
        done = play(str(recording), "--map", "head.ax=CH03_head_x", "--rate", "0")
        assert done.returncode == 0, done.stderr
        last_index = round(T0 * FS) + N - 128
        _, last = listener.wait(  # the window that ends with the recording's last sample
            "/machine/condition", lambda m: round(stamp_ns(m.header.stamp) * 1e-9 * FS) == last_index + 127, 60)
    finally:
        dds_helpers.stop_process_group(monitor)
        listener.close()
    data = recording_blocks(recording, {"head.ax": "CH03_head_x"})
    samples = np.hstack([b.data for b in data.blocks])[0]
    start = int(last.first_sample_index) - round(T0 * FS)
    window = samples[start : start + int(last.samples)]
    assert last.channel == "head.ax" and int(last.samples) == round(1.0 * FS)  # window_s 1 s
    assert last.rms == pytest.approx(np.sqrt(np.mean(window**2)), rel=1e-12)
    assert last.peak == pytest.approx(np.max(np.abs(window)), rel=1e-12)
    assert last.rms == pytest.approx(3.0 / np.sqrt(2), rel=0.01)  # a 3 m/s^2 sine


@pytest.fixture
def best_effort_listener() -> Iterator[Listener]:
    """A listener a paced player matches: paced, /machine/acceleration is a best-effort stream (docs/ros.md), which
    a reliable reader does not match (the player then waited its whole --wait-for-subscribers, 60 s)."""
    made = Listener(dds_helpers.private_domain_id(), {topics.MACHINE_ACCELERATION: AccelerationBlock},
                    best_effort=(topics.MACHINE_ACCELERATION,))
    yield made
    made.close()


def test_paced_playback_takes_at_least_the_recordings_duration(recording: Path,
                                                               best_effort_listener: Listener) -> None:
    done = play(str(recording))
    assert done.returncode == 0, done.stderr
    wall_s = float(done.stdout.split(" in ")[1].split(" s")[0])
    assert wall_s >= 0.95 * (N - 128) / FS  # the last block is due 23 x 128 / fs s after the first
    best_effort_listener.wait(topics.MACHINE_ACCELERATION, lambda m: True, 30)  # it played to a matched reader


def test_a_daq_bag_is_remapped_into_the_machine_namespace(tmp_path: Path, recording: Path,
                                                           listener: Listener) -> None:
    bag = tmp_path / "daq"
    blocks = recording_blocks(recording).blocks[:6]
    with BagWriter(bag) as writer:
        writer.add_topic("/daq/accel", topics.ACCELERATION_TYPE, [RELIABLE_QOS])  # a driver recording reliable
        for block in blocks:
            writer.write("/daq/accel", round(block.t0 * 1e9), acceleration_block_fields(block, "daq"))
    done = play(str(bag), "--remap", "/daq/accel:=/machine/acceleration", "--rate", "4")
    assert done.returncode == 0, done.stderr
    listener.wait(topics.MACHINE_ACCELERATION, lambda m: int(m.first_sample_index) == blocks[-1].first_index, 30)
    got = [int(m.first_sample_index) for _, m in listener.messages(topics.MACHINE_ACCELERATION)]
    assert got == [b.first_index for b in blocks]


@pytest.mark.parametrize(
    ("extra", "text"),
    [(["--map", "head.ax=NOPE"], "has no channel 'NOPE'"), (["--remap", "/a:=/b"], "only for a bag"),
     (["--map", "head.ax"], "expected TWIN=MEASURED")],
)
def test_bad_play_arguments_are_one_line(recording: Path, extra: list[str], text: str) -> None:
    done = play(str(recording), *extra)
    assert done.returncode == 2 and text in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
