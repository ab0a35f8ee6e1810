"""roadheader_twin_msgs over a real DDS graph: a publisher process, a subscriber in this process.

Needs the compiled interfaces in the venv; the module fixture runs tools/build_interfaces.sh, which is a
no-op when they are up to date (and takes ~12 s from scratch).
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import dds_helpers
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.signals import SignalHandlerOptions

pytestmark = pytest.mark.dds

PUBLISHER_SCRIPT = Path(__file__).with_name("interfaces_publisher.py")
RECEIVE_TIMEOUT = 30.0  # s; discovery alone takes 0.5-2.5 s


@pytest.fixture(scope="module")
def publisher_module() -> Any:
    """The built interfaces, and interfaces_publisher imported (it imports roadheader_twin_msgs)."""
    dds_helpers.ensure_interfaces_built()
    import interfaces_publisher

    return interfaces_publisher


@pytest.fixture
def private_domain() -> Iterator[int]:
    """This process on a private, localhost-only domain for the duration of one test."""
    domain_id = dds_helpers.private_domain_id()
    with dds_helpers.environ_set(dds_helpers.dds_overrides(domain_id)):
        yield domain_id


def installed_type_hash(type_name: str) -> str:
    """The RIHS01 hash rosidl wrote for `type_name` ("pkg/msg/Name") into the package's share dir."""
    from ament_index_python.packages import get_package_share_directory

    package, _, name = type_name.split("/")
    description = Path(get_package_share_directory(package)) / "msg" / f"{name}.json"
    hashes = json.loads(description.read_text())["type_hashes"]
    return next(str(h["hash_string"]) for h in hashes if h["type_name"] == type_name)


def test_cdr_roundtrip_in_process(publisher_module: Any) -> None:
    """The C typesupport serialises and deserialises every message type losslessly (no DDS involved)."""
    for key, message in publisher_module.sample_messages().items():
        msg_type = publisher_module.MESSAGE_TYPES[key]
        restored = deserialize_message(serialize_message(message), msg_type)
        assert dds_helpers.message_to_plain(restored) == dds_helpers.message_to_plain(message), key


def test_messages_cross_process_over_dds(publisher_module: Any, private_domain: int) -> None:
    """AccelerationBlock, CuttingLoad and RotorState sent by another process arrive unchanged."""
    prefix = f"/test_interfaces_{os.getpid()}"
    keys = list(publisher_module.MESSAGE_TYPES)
    topics = {key: publisher_module.topic_name(prefix, key) for key in keys}
    received: dict[str, Any] = {}
    endpoint_info: dict[str, list[Any]] = {}

    proc = dds_helpers.spawn_node_process(
        [sys.executable, str(PUBLISHER_SCRIPT), "--prefix", prefix, "--timeout", str(RECEIVE_TIMEOUT)],
        dds_helpers.dds_env(private_domain),
    )
    output = ""
    try:
        context = Context()
        rclpy.init(context=context, domain_id=private_domain, signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node("interfaces_subscriber", context=context)
        executor = SingleThreadedExecutor(context=context)
        try:
            executor.add_node(node)
            for key in keys:
                node.create_subscription(
                    publisher_module.MESSAGE_TYPES[key],
                    topics[key],
                    lambda msg, key=key: received.setdefault(key, msg),
                    dds_helpers.reliable_qos(),
                )
            deadline = time.monotonic() + RECEIVE_TIMEOUT
            while len(received) < len(keys) and time.monotonic() < deadline and proc.poll() is None:
                executor.spin_once(timeout_sec=0.1)
            if len(received) == len(keys):
                name = publisher_module.NODE_NAME
                endpoint_info = {key: dds_helpers.publishers_info(node, topics[key], name) for key in keys}
        finally:
            executor.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=context)
    finally:
        output = dds_helpers.stop_process_group(proc)

    assert sorted(received) == sorted(keys), f"received only {sorted(received)}; publisher said:\n{output}"
    assert proc.returncode == 0, f"publisher exited with {proc.returncode}:\n{output}"
    assert "published" in output

    sent = publisher_module.sample_messages()
    for key in keys:
        assert dds_helpers.message_to_plain(received[key]) == dds_helpers.message_to_plain(sent[key]), key

    block = received["acceleration"]
    assert [c.name for c in block.channels] == ["head.ax", "head.alpha"]
    assert len(block.data) == 2 * block.samples_per_channel == 256
    assert block.first_sample_index == 2**33 + 5
    assert received["cutting_load"].engaged_count.tolist()[-1] == 65535
    assert len(received["rotor_state"].q) == 4 * 9

    # The graph carries the publisher's type hash; it must be the one rosidl generated for our .msg.
    for key in keys:
        (info,) = endpoint_info[key]
        type_name = f"roadheader_twin_msgs/msg/{publisher_module.MESSAGE_TYPES[key].__name__}"
        assert info.node_name == publisher_module.NODE_NAME
        assert info.topic_type == type_name
        assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
        assert str(info.topic_type_hash) == installed_type_hash(type_name)
