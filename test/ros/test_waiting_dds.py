"""A stage waiting for readers that are not there sleeps: it wakes a few times a second (WAIT_POLL_S), not
every 10 ms (docs/ros.md, start-up; the CPU it saves is in docs/BENCHMARKS.md). Wake-ups are counted by the
node itself (`spin_wakeups` in its summary), so the bound does not depend on the machine's load."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import dds_helpers
import pipeline_helpers
import pytest

from roadheader_twin.ros.common import WAIT_POLL_S

pytestmark = pytest.mark.dds
MAX_WAKEUPS_PER_S = 6 / WAIT_POLL_S  # 24: three times what the two pollers give, an eighth of the old polling


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


def _summary(path: Path) -> dict[str, Any] | None:
    try:
        data: dict[str, Any] = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return data


@pytest.mark.parametrize("node", ["rotor_simulator", "load_generator"])
def test_a_node_waiting_for_its_readers_sleeps(tmp_path: Path, node: str) -> None:
    """Alone on its domain, the node waits for ever (wait_timeout 0); over >= 3.5 s of that wait its spin loop
    ran at most MAX_WAKEUPS_PER_S times a second: two WAIT_POLL_S pollers (the loop's timeout, the node's
    timer) give 8, measured 8-9; the 10 ms polling it replaced gave >= 200 (10 ms timer + 10 ms timeout)."""
    summary = tmp_path / f"{node}.json"
    args = pipeline_helpers.node_args(node, {"summary_file": str(summary)})
    proc = dds_helpers.spawn_node_process(args, pipeline_helpers.node_env(dds_helpers.private_domain_id()))
    try:
        dds_helpers.wait_until(lambda: (_summary(summary) or {}).get("wall_ready") is not None, 120, "set-up")
        time.sleep(2.0)  # the start-up burst (BURST_S after the node's own endpoints matched) is over
        first = _summary(summary)
        time.sleep(4.5)
        last = _summary(summary)
        assert proc.poll() is None, "the node exited"
    finally:
        dds_helpers.stop_process_group(proc)
    assert first is not None and last is not None
    assert first["published"] == last["published"] == dict.fromkeys(first["published"], 0)  # still waiting
    seconds = last["wall_end"] - first["wall_end"]
    assert seconds >= 3.5  # heartbeats every 0.5 s (a loaded machine may delay one)
    rate = (last["spin_wakeups"] - first["spin_wakeups"]) / seconds
    assert 0 < rate <= MAX_WAKEUPS_PER_S, f"{rate:.1f} wake-ups per second while waiting"
