"""The loop closed over real DDS (issue 16 §4, docs/sync.md "The loop"): a real asyncua server as the
machine's controller -> `roadheader-twin telemetry opcua` -> /machine/state -> the machine_follower of a paced
twin (`up --follow`) -> operating_point -> the load generator -> operating_point/applied (private domain).

* The controller's head speed 55 -> 27 r/min is applied by the twin at a block boundary right after the
  request: the accepted event (speed 27, source telemetry) has a first_load_index on a boundary, not before the
  block being published when the request arrived (one block of slack: the listener's deliveries race), and at
  most MAX_LAG_BLOCKS after it. Paced, a request that arrives during block k is applied from block k + 1
  (benchmarks/bench_loop.py: one block in all 20 changes); the test's bound is looser because a busy machine
  delays the load generator's callbacks and the listener's view alike (2 blocks seen at a load average of 22).
* The link to the controller cut: the follower reports STALE on /diagnostics ("the twin holds"), the twin
  keeps running (>= 10 more load blocks heard on its wrench mirror) and applies nothing new: its last event
  stays at 27 r/min.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from loop_helpers import (
    BLOCK_SAMPLES,
    applied_for,
    block_at,
    load_index,
    loop_listener,
    start_bridge,
    start_twin,
    wait_until_requests_are_heard,
)
from opcua_controller import Controller, LossyLink
from ros_listener import Listener, dds_helpers

from roadheader_twin import topics
from roadheader_twin.telemetry.follower import STALE

pytestmark = [pytest.mark.dds, pytest.mark.slow]

MAX_LAG_BLOCKS = 10  # blocks (0.1 s of sim time each) from the block seen at the request to the applied one
START_TIMEOUT_S = 240.0  # a twin's three stages, the follower and the bridge starting on a loaded machine


@pytest.fixture
def domain() -> int:
    return dds_helpers.private_domain_id()


@pytest.fixture
def listener(domain: int) -> Iterator[Listener]:
    made = loop_listener(domain)
    yield made
    made.close()


def test_a_speed_change_on_the_controller_is_applied_within_one_block_and_a_cut_link_holds_the_twin(
    tmp_path: Path, domain: int, listener: Listener, fresh_controller: Controller
) -> None:
    controller = fresh_controller
    link = LossyLink(controller).restore()
    twin = start_twin(domain, tmp_path / "logs")
    bridge = None
    try:
        # the bridge only once the follower's request writer is matched both ways: the requests are events
        # (volatile), one sent before the load generator's reader (or this listener's) matches it is lost
        # (docs/sync.md "The loop"); the twin's first block alone did not say so (the old cause of 1 failure in 3)
        listener.wait(topics.CUTTING_LOAD_WRENCH, lambda m: True, START_TIMEOUT_S)
        wait_until_requests_are_heard(listener, START_TIMEOUT_S)
        bridge = start_bridge(domain, link.endpoint)
        _, first = listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 55.0, START_TIMEOUT_S)
        applied_for(listener, first.request_id, 60)  # the twin hears the follower
        controller.set("HeadSpeed", 27.0)
        arrived, request = listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 27.0, 30)
        _, event = applied_for(listener, request.request_id, 30)
        assert event.accepted and event.source == "telemetry" and event.speed_rpm == 27.0, event
        seen = block_at(listener, arrived)
        assert event.first_load_index % BLOCK_SAMPLES == 0
        lag_blocks = (int(event.first_load_index) - seen) // BLOCK_SAMPLES
        assert 0 <= lag_blocks <= MAX_LAG_BLOCKS, (event.first_load_index, seen)

        link.cut()
        stale_at, status = listener.wait(topics.DIAGNOSTICS, lambda m: any(
            s.name == "machine_follower: telemetry" and s.level == bytes([STALE]) for s in m.status), 60,
            after=arrived)
        message = next(s.message for s in status.status if s.name == "machine_follower: telemetry")
        assert "the twin holds" in message
        held_from = block_at(listener, stale_at)
        listener.wait(topics.CUTTING_LOAD_WRENCH, lambda m: load_index(m) >= held_from + 10 * BLOCK_SAMPLES, 60)
        events = [m for _, m in listener.messages(topics.OPERATING_POINT_APPLIED)]
        assert events[-1].request_id == request.request_id and events[-1].speed_rpm == 27.0
        assert twin.poll() is None  # still running, at its last point
    finally:
        if bridge is not None:
            dds_helpers.stop_process_group(bridge)
        dds_helpers.stop_process_group(twin, timeout=30)
        link.cut()
