"""The nodes' parameters as a ROS user meets them, through the real parameter services of node processes:
`ros2 param dump` output fed back with `--params-file`, another node's key in a shared file left alone, and
the monitor's typed parameters (an integer set on a double, a refused set keeps the type)."""

from __future__ import annotations

import math
import os
import subprocess
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import dds_helpers
import pipeline_helpers
import pytest
import rclpy
import yaml
from rcl_interfaces.msg import ParameterType  # type: ignore[import-untyped]
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions

pytestmark = pytest.mark.dds

ROTOR = "/roadheader/rotor_simulator"
MONITOR = "/roadheader/monitor"
FAULTS = ["faults.unbalance.mass_eccentricity=50"]


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


class ParamPeer:
    """A client node in its own context, on the test's private domain, talking to one node's services."""

    def __init__(self, domain: int, target: str) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(f"test_param_peer_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.client = AsyncParameterClient(self.node, target)
        assert self.client.wait_for_services(timeout_sec=90.0), f"parameter services of {target}"

    def _call(self, request: Callable[[], Any], timeout: float = 120.0) -> Any:
        """The answer to `request()`, asked again every 5 s: the node answers once its constructor is done
        (kernels loaded), and a request sent before its service has matched our client is lost."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            future = request()
            self.executor.spin_until_future_complete(future, timeout_sec=5.0)
            if future.done() and future.result() is not None:
                return future.result()
            future.cancel()
        raise AssertionError(f"no answer from the parameter service in {timeout:g} s")

    def dump(self) -> dict[str, Any]:
        """Every parameter, name -> Python value (what `ros2 param dump` reads)."""
        names = sorted(self._call(self.client.list_parameters).result.names)
        values = self._call(lambda: self.client.get_parameters(names)).values
        return {name: parameter_value_to_python(value) for name, value in zip(names, values, strict=True)}

    def set(self, param: Parameter[Any]) -> Any:
        return self._call(lambda: self.client.set_parameters([param])).results[0]

    def describe(self, name: str) -> Any:
        return self._call(lambda: self.client.describe_parameters([name])).descriptors[0]

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@contextmanager
def node_process(name: str, ros_args: list[str], domain: int) -> Iterator[subprocess.Popen[str]]:
    """`python -m roadheader_twin.ros.<name> --ros-args ...`, stopped (process group) at the end."""
    args = [*pipeline_helpers.node_args(name, {}), *ros_args]
    proc = dds_helpers.spawn_node_process(args, pipeline_helpers.node_env(domain))
    try:
        yield proc
    finally:
        dds_helpers.stop_process_group(proc)


def dump_document(node_name: str, values: dict[str, Any]) -> dict[str, Any]:
    """The YAML document `ros2 param dump` writes: the node's full name, `ros__parameters`, and dotted
    names nested (ros2param's DumpVerb.insert_dict)."""
    nested: dict[str, Any] = {}
    for name, value in values.items():
        *parents, leaf = name.split(".")
        level = nested
        for part in parents:
            level = level.setdefault(part, {})
        level[leaf] = value
    return {node_name: {"ros__parameters": nested}}


def peer_dump(domain: int, target: str) -> dict[str, Any]:
    peer = ParamPeer(domain, target)
    try:
        return peer.dump()
    finally:
        peer.close()


def test_a_dump_of_the_rotor_simulator_starts_it_again(tmp_path: Path) -> None:
    """Started with -p faults:=[...] (its own), a shared `/**` file holding other nodes' keys (clock_rate is
    its own, load_block_size and window_s are not); its dump, written as ros2 param dump writes it, starts a
    second rotor simulator with the same parameters, value for value."""
    domain = dds_helpers.private_domain_id()
    shared = tmp_path / "shared.yaml"
    shared.write_text(yaml.safe_dump({"/**": {"ros__parameters": {
        "seed": 7, "clock_rate": 50, "load_block_size": 200, "window_s": 2.0, "out_dir": "/tmp/unused"}}}))
    faults = f"faults:=[{FAULTS[0]!r}]"
    with node_process("rotor_simulator", ["--params-file", str(shared), "-p", faults], domain) as first:
        before = peer_dump(domain, ROTOR)
        assert first.poll() is None, "the rotor simulator exited"
    assert before["faults"] == FAULTS
    assert before["clock_rate"] == 50.0 and isinstance(before["clock_rate"], float)  # YAML 50 is an integer
    assert before["seed"] == 7 and before["overrides"] == []
    assert not {"load_block_size", "window_s", "out_dir"} & set(before)  # left alone, not declared
    dumped = tmp_path / "rotor_simulator.yaml"
    dumped.write_text(yaml.dump(dump_document(ROTOR, before), default_flow_style=False))
    assert "config:\n" in dumped.read_text()  # dotted names nested, as ros2 param dump writes them
    with node_process("rotor_simulator", ["--params-file", str(dumped)], domain) as second:
        after = peer_dump(domain, ROTOR)
        assert second.poll() is None, "the rotor simulator started from the dump exited"
    assert after == before


def test_a_bad_fault_at_start_exits_2_with_one_line() -> None:
    domain = dds_helpers.private_domain_id()
    with node_process("rotor_simulator", ["-p", "faults:=['rotor.m1=3']"], domain) as proc:
        output, _ = proc.communicate(timeout=90)
    lines = [line for line in output.splitlines() if line.strip()]
    assert proc.returncode == 2, lines
    assert len(lines) == 1 and "parameter faults: fault request 'rotor.m1=3': only faults.* keys" in lines[0], lines


def test_monitor_parameters_keep_their_types_through_sets() -> None:
    """ros2 param set ... alert_mm_s 150 sends an integer: stored as the double 150.0; a set of a string or
    one the monitor refuses leaves value and descriptor as they were; ranges are in the descriptor."""
    domain = dds_helpers.private_domain_id()
    with node_process("monitor", ["-p", "trip_mm_s:=200"], domain) as proc:
        peer = ParamPeer(domain, MONITOR)
        try:
            assert peer.dump()["trip_mm_s"] == 200.0
            assert peer.set(Parameter("alert_mm_s", Parameter.Type.INTEGER, 150)).successful
            assert peer.dump()["alert_mm_s"] == 150.0 and isinstance(peer.dump()["alert_mm_s"], float)
            described = peer.describe("alert_mm_s")
            assert described.type == ParameterType.PARAMETER_DOUBLE and not described.dynamic_typing
            assert (described.floating_point_range[0].from_value, described.floating_point_range[0].to_value) == (
                0.0, math.inf)  # fmt: skip
            text = peer.set(Parameter("alert_mm_s", Parameter.Type.STRING, "high"))
            assert not text.successful and "Wrong parameter type" in text.reason
            above = peer.set(Parameter("alert_mm_s", Parameter.Type.DOUBLE, 500.0))  # alert > trip: ours
            assert not above.successful and "expected 0 < alert <= trip" in above.reason
            assert peer.describe("alert_mm_s").type == ParameterType.PARAMETER_DOUBLE
            assert peer.dump()["alert_mm_s"] == 150.0
            edges = peer.set(Parameter("band_edges_hz", Parameter.Type.INTEGER_ARRAY, [2, 20, 200]))
            assert edges.successful, edges.reason
            assert peer.dump()["band_edges_hz"] == [2.0, 20.0, 200.0]
            out_of_range = peer.set(Parameter("deadband", Parameter.Type.DOUBLE, 1.5))
            assert not out_of_range.successful and "out of range" in out_of_range.reason
            orders = peer.describe("rotation_orders")
            assert orders.type == ParameterType.PARAMETER_INTEGER and orders.integer_range[0].from_value == 0
            assert peer.describe("zone_table").type == ParameterType.PARAMETER_STRING
            assert proc.poll() is None
        finally:
            peer.close()


def test_a_dump_of_the_monitor_starts_it_again(tmp_path: Path) -> None:
    """The monitor started with integers for doubles (-p trip_mm_s:=60, -p band_edges_hz:=[2, 20, 200]) dumps
    them as doubles, and its dump starts a second monitor with the same parameters."""
    domain = dds_helpers.private_domain_id()
    given = ["-p", "trip_mm_s:=60", "-p", "band_edges_hz:=[2, 20, 200]", "-p", "clock_rate:=50.0"]
    with node_process("monitor", given, domain) as first:
        before = peer_dump(domain, MONITOR)
        assert first.poll() is None, "the monitor exited"
    assert before["trip_mm_s"] == 60.0 and isinstance(before["trip_mm_s"], float)
    assert before["band_edges_hz"] == [2.0, 20.0, 200.0] and all(isinstance(v, float) for v in before["band_edges_hz"])
    assert "clock_rate" not in before  # the rotor's: left alone
    dumped = tmp_path / "monitor.yaml"
    dumped.write_text(yaml.dump(dump_document(MONITOR, before), default_flow_style=False))
    with node_process("monitor", ["--params-file", str(dumped)], domain) as second:
        after = peer_dump(domain, MONITOR)
        assert second.poll() is None, "the monitor started from the dump exited"
    assert after == before
