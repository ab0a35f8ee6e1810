"""A live operating-point change over DDS (docs/sync.md): requests through the load generator's
`operating_point` parameter and topic are applied at a block boundary, or refused with their reason; the
events are recorded, and the bag's scenario (`bag scenario`) rerun offline reproduces the run bit for bit.

Nothing here may depend on an idle machine: the first service request is repeated until answered (one sent
before the service matched the client is lost), the topic requests wait for the load generator's handshake
confirmation of this test's writer (a writer sees a reader before the reader matches it: a volatile sample
sent in between is lost), and the run is 6 s, so requests made at 1-1.6 s of sim time as heard on a lagging
/clock still fall well inside it."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import dds_helpers
import pytest
import rclpy
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from roadheader_twin_msgs.msg import OperatingPoint
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from twin_cli import run_twin

from roadheader_twin import topics
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.scenario import read_scenario
from roadheader_twin.core.model.schedule import OperatingRequest
from roadheader_twin.core.simulate import run
from roadheader_twin.io.bag.reader import read_bag, read_state_blocks
from roadheader_twin.io.wire.operating import request_fields
from roadheader_twin.ros import handshake
from roadheader_twin.ros.convert import to_msg

pytestmark = pytest.mark.dds

UP = [sys.executable, "-m", "roadheader_twin.cli", "up"]
RUN_S = 6.0  # sim s of the live run
CLIENT = "test_operating_point_client"
LOAD_GENERATOR = f"{topics.NAMESPACE}/load_generator"


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


def sim_time_waiter(node: Node, executor: SingleThreadedExecutor) -> object:
    """A function that spins until /clock has passed a sim time (s)."""
    now = [0.0]
    node.create_subscription(Clock, "/clock", lambda m: now.__setitem__(0, m.clock.sec + 1e-9 * m.clock.nanosec), 10)

    def wait(sim_s: float, timeout: float = 90.0) -> None:
        deadline = time.monotonic() + timeout
        while now[0] < sim_s:
            assert time.monotonic() < deadline, f"/clock did not reach {sim_s} s of sim time"
            executor.spin_once(timeout_sec=0.05)

    return wait


def set_point(executor: SingleThreadedExecutor, client: AsyncParameterClient, text: str,
              repeat: bool = False) -> tuple[bool, str]:
    """The load generator's answer to `operating_point := text`; `repeat`: ask again every 5 s until answered
    (only for a request that is refused, so a duplicate cannot change the run)."""
    deadline = time.monotonic() + 60.0
    while True:
        future = client.set_parameters([Parameter("operating_point", Parameter.Type.STRING, text)])
        executor.spin_until_future_complete(future, timeout_sec=5.0 if repeat else 20.0)
        result = future.result() if future.done() else None
        if result is not None or not repeat or time.monotonic() > deadline:
            break
        future.cancel()
    assert result is not None, "no answer from the load generator's parameter service"
    return result.results[0].successful, result.results[0].reason


def wait_for_confirmation(node: Node, executor: SingleThreadedExecutor, timeout: float = 60.0) -> None:
    """Spin until the load generator has confirmed (ros/handshake.py) that it matches our OperatingPoint writer."""
    confirmed: list[frozenset[str]] = []

    def on_confirmation(msg: String) -> None:
        data = json.loads(msg.data)
        if data["reader"] == LOAD_GENERATOR and data["topic"] == topics.OPERATING_POINT:
            confirmed.append(frozenset(data["writers"]))

    node.create_subscription(String, f"{topics.NAMESPACE}/{topics.HANDSHAKE}", on_confirmation, handshake.QOS)
    infos = dds_helpers.publishers_info(node, topics.OPERATING_POINT, CLIENT)
    own = next(handshake.gid_text(i.endpoint_gid) for i in infos if i.node_name == CLIENT)
    deadline = time.monotonic() + timeout
    while not any(own in writers for writers in confirmed):
        assert time.monotonic() < deadline, "the load generator did not confirm the test's OperatingPoint writer"
        executor.spin_once(timeout_sec=0.05)


def test_live_changes_are_recorded_and_rerun_offline_bit_for_bit(tmp_path: Path) -> None:
    domain = dds_helpers.private_domain_id()
    record = tmp_path / "rec"
    proc = subprocess.Popen(
        [*UP, "--log-dir", str(tmp_path), "--duration", f"{RUN_S:g}", "--seed", "3", "--record", str(record)],
        env=dds_helpers.dds_env(domain), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, start_new_session=True,
    )
    try:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            context = Context()
            rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
            node = Node(CLIENT, context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            client = AsyncParameterClient(node, f"{topics.NAMESPACE}/load_generator")
            assert client.wait_for_services(timeout_sec=60.0), "load_generator's parameter services"
            publisher = node.create_publisher(OperatingPoint, topics.OPERATING_POINT, dds_helpers.reliable_qos())
            wait = sim_time_waiter(node, executor)
            ok, reason = set_point(executor, client, "{speed_rpm: fast}", repeat=True)
            assert not ok and "speed_rpm = 'fast': expected a number" in reason
            wait(1.0)  # type: ignore[operator]
            ok, reason = set_point(executor, client, "{speed_rpm: 40, rock_f: 8, ramp_s: 0.3}")
            assert ok, reason
            wait(1.6)  # type: ignore[operator]
            dds_helpers.wait_for_subscribers(publisher)
            wait_for_confirmation(node, executor)
            publisher.publish(to_msg(OperatingPoint, request_fields(OperatingRequest(speed_rpm=-5.0, request_id=7))))
            publisher.publish(to_msg(OperatingPoint, request_fields(OperatingRequest(swing_m_per_min=1.2,
                                                                                     request_id=8))))
            # reliable is not delivered once the writer is gone: keep it until the load generator acknowledged both
            assert publisher.wait_for_all_acked(Duration(seconds=60)), "the requests were not acknowledged"
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
        output, _ = proc.communicate(timeout=120)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 0, output
    events = [msg for _, _, msg in read_bag(record / "bag", [topics.OPERATING_POINT_APPLIED])]
    assert [(e.source, e.accepted) for e in events] == [("parameter", True), ("topic", False), ("topic", True)]
    refused = events[1]
    assert refused.request_id == 7 and "speed_rpm = -5" in refused.reason and refused.speed_rpm == 40.0
    assert events[2].request_id == 8 and (events[2].speed_rpm, events[2].swing_m_per_min) == (40.0, 1.2)
    config = load_config("fp6")
    for event in events:
        assert event.first_load_index % 400 == 0  # a block boundary
        stamp = event.header.stamp.sec + 1e-9 * event.header.stamp.nanosec
        assert math.isclose(stamp, event.first_load_index * config.load.dt, abs_tol=1e-9)
    scenario_file = tmp_path / "live.yaml"
    done = run_twin("bag", "scenario", str(record), "--out", str(scenario_file))
    assert done.returncode == 0, done.stderr
    scenario = read_scenario(scenario_file)
    assert len(scenario) == 2 and scenario[0].ramp_s == pytest.approx(0.3)
    offline = run(config, 3, RUN_S, scenario=scenario)
    states = read_state_blocks(record / "bag")
    assert states.q.tobytes() == offline.state().q.tobytes()
    assert states.qdd.tobytes() == offline.state().qdd.tobytes()
