"""The player node as a real process, heard by a subscriber in this process over DDS (private domain).

Timing at rate 1 and 2 on the sample bag (bags/fp6_sample); topic filter; start offset; /clock on the
bag's time line; loop (every message seen again) and SIGINT -> exit 0.

Timing tolerance. Each message's lateness is measured at the subscriber as
e_k = (rx_k - rx_0) - (t_k - t_0) / rate, with rx the DDS reception time and t the log time. Measured on this
machine (2 shared cores, other suites running), Imu at 50 Hz over 2 s: median |e| 0.06-0.07 ms, max 0.7-3.0 ms
at 1x and 2x; but with both cores kept busy by other processes the median was 3 ms once, and a single message
can be late by a scheduler stall (26 ms once, while numba compiled in another test), which says nothing about
the player. A busy machine only ever delays a message, so the schedule the player keeps is the lower envelope
of e: the 5th percentile `floor`, and `late` = e - floor (pacing_failures). Bounds, in message periods P
(20 ms / rate): no message more than P/4 ahead of the floor (a burst, or a message sent a period early,
fails); the median `late` under 2P and at most half of the messages later than 2P (a player that sends most
messages two periods late fails; with the 2 cores at a load average of 20-40 the median was 8-9 ms and up to
29 % of the messages were later than P = 20 ms at 1x, so tighter bounds measure the machine); the floor of
the last quarter within 5 ms of the first quarter's (drift; a rate off by 1 % fails at 1x and 2x); no message
later than 1 s (a stall guard).
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import dds_helpers
import numpy as np
import numpy.typing as npt
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import MessageInfo

from roadheader_twin import topics
from roadheader_twin.io.bag.reader import bag_info, read_bag_raw
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.io.wire.messages import clock_fields
from roadheader_twin.ros import bag_qos

pytestmark = pytest.mark.dds

REPO = Path(__file__).resolve().parents[2]
SAMPLE = REPO / "bags" / "fp6_sample"
PLAYER = [sys.executable, "-m", "roadheader_twin.ros.player"]
IMU_HEAD = topics.imu_topic("head")
IMU_REAR = topics.imu_topic("spindle1")
IMU_PERIOD_S = 0.02  # the sample bag's Imu at 50 Hz
DRIFT_TOL_S, STALL_TOL_S, LATE_SHARE = 5e-3, 1.0, 0.5


class Listener:
    """Raw subscriptions in this process; collects (topic, reception ns, stamp ns) per message."""

    def __init__(self, domain_id: int, names: dict[str, str], reliable: bool = False) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain_id)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = rclpy.create_node("player_listener", context=self.context)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_ALL,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.VOLATILE,
        )
        self.received: list[tuple[str, int, int]] = []
        for topic, msgtype in names.items():
            self.node.create_subscription(
                bag_qos.message_class(msgtype), topic, self._callback(topic), qos, raw=True
            )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _callback(self, topic: str) -> Callable[[bytes, MessageInfo], None]:
        def on_message(data: bytes, info: MessageInfo) -> None:
            self.received.append((topic, int(info["received_timestamp"]), bag_qos.cdr_stamp_ns(data)))

        return on_message

    def spin_while(self, proc: subprocess.Popen[str], timeout: float, until: int | None = None) -> None:
        """Spin until the process exits (or `until` messages arrived), at most `timeout` s."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and proc.poll() is None:
            self.executor.spin_once(timeout_sec=0.01)
            if until is not None and len(self.received) >= until:
                return
        for _ in range(20):  # what is still queued
            self.executor.spin_once(timeout_sec=0.01)

    def on(self, topic: str) -> list[tuple[int, int]]:
        return [(rx, t) for name, rx, t in self.received if name == topic]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


MakeListener = Callable[..., Listener]


@pytest.fixture(scope="module", autouse=True)
def interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


@pytest.fixture
def domain() -> int:
    return dds_helpers.private_domain_id()


@pytest.fixture
def listener_factory(domain: int) -> Iterator[MakeListener]:
    made: list[Listener] = []

    def make(names: dict[str, str], reliable: bool = False) -> Listener:
        made.append(Listener(domain, names, reliable))
        return made[-1]

    yield make
    for listener in made:
        listener.close()


def start_player(domain: int, *params: str) -> subprocess.Popen[str]:
    args = [*PLAYER, "--ros-args", "-p", "wait_for_subscribers_s:=20.0"]
    for p in params:
        args += ["-p", p]
    return dds_helpers.spawn_node_process(args, dds_helpers.dds_env(domain))


def lateness(samples: list[tuple[int, int]], rate: float) -> npt.NDArray[np.float64]:
    rx = np.array([s[0] for s in samples], dtype=np.float64)
    t = np.array([s[1] for s in samples], dtype=np.float64)
    err: npt.NDArray[np.float64] = ((rx - rx[0]) - (t - t[0]) / rate) * 1e-9
    return err


def pacing_failures(err: npt.NDArray[np.float64], period_s: float) -> list[str]:
    """What is wrong with the pacing seen in lateness `err` (s) of messages `period_s` apart (module text)."""
    floor = float(np.percentile(err, 5))
    late = err - floor
    quarter = max(1, len(err) // 4)
    drift = float(np.percentile(err[-quarter:], 5) - np.percentile(err[:quarter], 5))
    failures = []
    if late.min() < -period_s / 4:
        failures.append(f"a message {-late.min() * 1e3:.1f} ms ahead of the schedule")
    if np.median(late) > 2 * period_s:
        failures.append(f"median lateness {np.median(late) * 1e3:.1f} ms, over two periods")
    if np.mean(late > 2 * period_s) > LATE_SHARE:
        failures.append(f"{np.mean(late > 2 * period_s):.0%} of the messages more than two periods late")
    if abs(drift) > DRIFT_TOL_S:
        failures.append(f"drift {drift * 1e3:.1f} ms")
    if late.max() > STALL_TOL_S:
        failures.append(f"a message {late.max():.2f} s late")
    return failures


def test_pacing_check_passes_a_loaded_machine_and_fails_a_wrong_player() -> None:
    """pacing_failures on synthetic receptions: exponential scheduler delays (mean 3 ms) and stalls pass; a rate
    off by 1 %, one message a period early, a burst, every message a period late after the first one fail."""
    rng = np.random.default_rng(20221)
    n, period = 100, 0.01
    delays = rng.exponential(3e-3, n) + np.where(rng.random(n) < 0.05, rng.uniform(0.02, 0.2, n), 0.0)
    assert pacing_failures(delays - delays[0], period) == []
    schedule = np.arange(n) * period
    assert pacing_failures(schedule * 0.01 + delays, period)  # rate 1 % off: 10 ms over 1 s
    early = delays.copy()
    early[60] -= period
    assert pacing_failures(early, period)
    assert pacing_failures(-schedule, period)  # everything at once
    assert pacing_failures(np.r_[0.0, np.full(n - 1, period * 1.5)] + delays * 0.1, period)
    late = delays * 0.1 + np.where(np.arange(n) % 4 == 0, 0.0, 2.5 * period)  # three in four late
    assert pacing_failures(late, period)


@pytest.mark.parametrize("rate", [1.0, 2.0])
def test_timing_filter_offset_and_clock(rate: float, domain: int, listener_factory: MakeListener) -> None:
    offset = 2.5  # s: play the last 2 s of the 4.5 s sample
    listener = listener_factory({
        IMU_HEAD: topics.IMU_TYPE, IMU_REAR: topics.IMU_TYPE,
        topics.ACCELERATION: topics.ACCELERATION_TYPE, topics.CLOCK: topics.CLOCK_TYPE,
    })
    proc = start_player(domain, f"bag:={SAMPLE}", f"rate:={rate}", f"start_offset:={offset}",
                        f"topics:=[{IMU_HEAD},{topics.ACCELERATION}]")
    try:
        listener.spin_while(proc, timeout=60.0)
        output, _ = proc.communicate(timeout=10)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 0, output
    start = bag_info(SAMPLE).start_ns + round(offset * 1e9)
    expected = [m.t_ns for m in read_bag_raw(SAMPLE, [IMU_HEAD]) if m.t_ns >= start]
    imu = listener.on(IMU_HEAD)
    assert listener.on(IMU_REAR) == []  # filtered out
    assert [t for _, t in imu] == expected  # from the offset on, none lost (50 Hz, best effort)
    assert len(listener.on(topics.ACCELERATION)) >= 0.9 * 33
    err = lateness(imu, rate)
    late = err - np.percentile(err, 5)
    print(f"rate {rate}: late median {np.median(late) * 1e3:.2f} ms, p95 {np.percentile(late, 95) * 1e3:.2f} ms, "
          f"max {late.max() * 1e3:.2f} ms, min {late.min() * 1e3:.2f} ms")
    assert pacing_failures(err, IMU_PERIOD_S / rate) == []
    clock = [t for _, t in listener.on(topics.CLOCK)]
    assert clock[0] >= start and np.all(np.diff(clock) == 10_000_000)  # 100 Hz on the bag's time line
    assert "real time" in output


def test_loop_plays_every_message_again_until_sigint(
    tmp_path: Path, domain: int, listener_factory: MakeListener
) -> None:
    bag = tmp_path / "tiny"
    times = [k * 20_000_000 for k in range(5)]  # 5 clock messages, 20 ms apart
    with BagWriter(bag) as writer:
        for t in times:
            writer.write(topics.CLOCK, t, clock_fields(t))
    listener = listener_factory({topics.CLOCK: topics.CLOCK_TYPE}, reliable=True)
    proc = start_player(domain, f"bag:={bag}", "loop:=true", "publish_clock:=false")
    try:
        listener.spin_while(proc, timeout=60.0, until=3 * len(times))
        assert proc.poll() is None  # still looping
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=10)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 0, output
    seen = [t for _, t in listener.on(topics.CLOCK)]
    assert seen[: 2 * len(times)] == times + times  # reliable: the whole bag, then the whole bag again


@pytest.mark.parametrize(
    ("param", "code"),
    [("rate:=abc", 2), ("loop:=1", 2), (f"topics:={IMU_HEAD}", 2), ("rate:=-1.0", 2), ("rate:=0", 0)],
)
def test_parameter_types_one_line_error_and_integer_for_float(domain: int, param: str, code: int) -> None:
    # `-p rate:=0` (an integer, unpaced) and `start_offset:=4` are what a user types: accepted as floats
    args = [*PLAYER, "--ros-args", "-p", f"bag:={SAMPLE}", "-p", "start_offset:=4", "-p", param]
    proc = subprocess.run(args, env=dds_helpers.dds_env(domain), capture_output=True, text=True, timeout=60)
    assert proc.returncode == code, proc.stderr
    assert "Traceback" not in proc.stderr
    if code:
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("player: error:") and param.partition(":=")[0] in lines[0]
