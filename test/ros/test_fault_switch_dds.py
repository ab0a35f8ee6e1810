"""A fault switched on a running twin over DDS (the rotor simulator's `faults` parameter, docs/faults.md):
refused with its reason when bad; when accepted, recorded on /roadheader/fault_events and taking effect at
a block boundary, so that the recorded states equal, bit for bit, the offline run with that onset."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import dds_helpers
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from roadheader_twin import topics
from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
from roadheader_twin.io.bag.reader import read_bag, read_state_blocks

pytestmark = pytest.mark.dds

UP = [sys.executable, "-m", "roadheader_twin.cli", "up"]
REQUEST = ["faults.unbalance.mass_eccentricity=300", "faults.race_defect.depth=2e-5"]


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


def wait_for_sim_time(node: Node, executor: SingleThreadedExecutor, sim_s: float, timeout: float = 90.0) -> None:
    """Spin until /clock has passed `sim_s` s of sim time."""
    now = [0.0]
    node.create_subscription(Clock, "/clock", lambda m: now.__setitem__(0, m.clock.sec + 1e-9 * m.clock.nanosec), 10)
    deadline = time.monotonic() + timeout
    while now[0] < sim_s:
        assert time.monotonic() < deadline, f"/clock did not reach {sim_s} s of sim time"
        executor.spin_once(timeout_sec=0.05)


def set_faults(node: Node, executor: SingleThreadedExecutor, client: AsyncParameterClient,
               overrides: list[str]) -> tuple[bool, str]:
    future = client.set_parameters([Parameter("faults", Parameter.Type.STRING_ARRAY, overrides)])
    executor.spin_until_future_complete(future, timeout_sec=20.0)
    result = future.result()
    assert result is not None, "no answer from the rotor simulator's parameter service"
    return result.results[0].successful, result.results[0].reason


def test_a_live_fault_over_dds_is_recorded_and_equals_the_offline_run_with_that_onset(tmp_path: Path) -> None:
    domain = dds_helpers.private_domain_id()
    record = tmp_path / "rec"
    proc = subprocess.Popen(
        [*UP, "--log-dir", str(tmp_path), "--duration", "3", "--seed", "3", "--record", str(record)],
        env=dds_helpers.dds_env(domain), cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, start_new_session=True,
    )
    try:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            context = Context()
            rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
            node = Node("test_fault_client", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            client = AsyncParameterClient(node, f"{topics.NAMESPACE}/rotor_simulator")
            assert client.wait_for_services(timeout_sec=60.0), "rotor_simulator's parameter services"
            ok, reason = set_faults(node, executor, client, ["rotor.m1=3"])
            assert not ok and "only faults.* keys can change while the twin runs" in reason
            wait_for_sim_time(node, executor, 1.0)  # the run is under way (start-up takes a varying time)
            ok, reason = set_faults(node, executor, client, REQUEST)
            assert ok, reason
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown(context=context)
        output, _ = proc.communicate(timeout=90)
    finally:
        dds_helpers.stop_process_group(proc)
    assert proc.returncode == 0, output
    events = [json.loads(msg.data) for _, _, msg in read_bag(record / "bag", [topics.FAULT_EVENTS])]
    assert len(events) == 1 and events[0]["request"] == REQUEST
    assert events[0]["active"] == ["race_defect", "unbalance"]
    t_switch = float(events[0]["t_s"])
    assert 0.0 < t_switch < 3.5
    config = load_config("fp6")
    onset = t_switch + 0.5 * config.integrator.dt  # from the first step after the block boundary
    offline = run(load_config("fp6", [*REQUEST, f"faults.unbalance.onset={onset}",
                                      f"faults.race_defect.onset={onset}"]), 3, 3.0)
    healthy = run(config, 3, 3.0)
    states = read_state_blocks(record / "bag")
    assert states.q.tobytes() == offline.state().q.tobytes()
    switch = round(t_switch / states.period)
    assert states.q[:switch].tobytes() == healthy.state().q[:switch].tobytes()
    assert states.q[switch + 1:].tobytes() != healthy.state().q[switch + 1:].tobytes()
