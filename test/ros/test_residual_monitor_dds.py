"""The residual_monitor node over real DDS: what ResidualMonitor computes on the same ConditionIndicators.

A synthetic baseline (one channel, known seed-to-seed bands, a 1 s residual window) and constant twin
indicators; the machine first equals the twin (residual 0: OK), then doubles (velocity residual +100 mm/s
against a trip band of 20 mm/s: ERROR on the residual topic and on /diagnostics).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import dds_helpers
import pipeline_helpers
import pytest
from dds_peer import DdsPeer
from diagnostic_msgs.msg import DiagnosticArray
from residual_helpers import EDGES, TWIN, synthetic_baseline
from roadheader_twin_msgs.msg import ConditionIndicators

from roadheader_twin.monitor.alarms import ERROR, OK, AlarmLimits
from roadheader_twin.monitor.baseline import indicator_names, write_baseline
from roadheader_twin.monitor.core import ChannelCondition
from roadheader_twin.monitor.residuals import ResidualMonitor, parse_pairs
from roadheader_twin.monitor.wire import condition_fields
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg

pytestmark = pytest.mark.dds

N_TWIN, N_SAME, N_DOUBLE = 32, 32, 48  # blocks of 1/16 s


def condition(k: int, scale: float, channel: str) -> ChannelCondition:
    return ChannelCondition(
        channel=channel, point="head", unit="m/s^2", t_s=(2048 + 128 * k) / 2048, window_s=1.0,
        first_sample_index=128 * k, samples=2048, rms=scale * TWIN["rms"], peak=1.0, crest_factor=1.0, kurtosis=3.0,
        velocity_rms=scale * TWIN["velocity_rms"], velocity_unit="mm/s", velocity_band_hz=(2.0, 1000.0),
        band_edges_hz=EDGES, band_rms=tuple(scale * TWIN[n] for n in indicator_names(EDGES)[2:]),
        rotation_hz=55 / 60, mesh_hz=49 * 55 / 60, order_labels=(), order_frequencies_hz=(), order_amplitude=(),
        zone="D", level=0,
    )


def machine_scales() -> list[float]:
    return [1.0] * N_SAME + [2.0] * N_DOUBLE


class Peer(DdsPeer):
    """Publishes both sides' ConditionIndicators, collects residual and /diagnostics."""

    def __init__(self, domain: int) -> None:
        super().__init__(domain, f"test_residual_peer_{os.getpid()}",
                         {"/roadheader/residual": ConditionIndicators, "/diagnostics": DiagnosticArray})
        reliable = qos.keep_all_reliable()
        self.pub_twin = self.node.create_publisher(ConditionIndicators, "/roadheader/condition", reliable)
        self.pub_machine = self.node.create_publisher(ConditionIndicators, "/machine/condition", reliable)


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    dds_helpers.ensure_interfaces_built()
    domain = dds_helpers.private_domain_id()
    path: Path = tmp_path_factory.mktemp("residual") / "baseline.yaml"
    write_baseline(synthetic_baseline(), path)
    params = {"baseline": str(path), "pairs": "head.ax=CH03", "reliable_input": True, "diagnostic_period_s": 0.25}
    proc = dds_helpers.spawn_node_process(pipeline_helpers.node_args("residual_monitor", params),
                                          pipeline_helpers.node_env(domain))
    peer = Peer(domain)
    try:
        dds_helpers.wait_for_subscribers(peer.pub_twin, timeout=60)
        dds_helpers.wait_for_subscribers(peer.pub_machine, timeout=60)
        dds_helpers.wait_until(lambda: peer.node.count_subscribers("/roadheader/residual") >= 0, 30, "matching")
        dds_helpers.wait_until(lambda: peer.node.count_publishers("/roadheader/residual") >= 1, 60, "residual")
        time.sleep(1.0)  # reader-side discovery (docs/ros.md: settle)
        for k in range(N_TWIN):
            peer.pub_twin.publish(to_msg(ConditionIndicators, condition_fields(condition(k, 1.0, "head.ax"))))
        time.sleep(1.0)  # the twin's window is full before the machine's first block
        for k, scale in enumerate(machine_scales()):
            peer.pub_machine.publish(to_msg(ConditionIndicators, condition_fields(condition(k, scale, "CH03"))))
            time.sleep(0.005)
        expected = N_SAME + N_DOUBLE - 15  # from the 16th machine block on, the machine's window is full
        dds_helpers.wait_until(lambda: peer.count("/roadheader/residual") >= expected, 60, "every residual")
        dds_helpers.wait_until(
            lambda: any(s.level == bytes([ERROR]) for m in peer.got("/diagnostics") for s in m.status), 30, "ERROR"
        )
        got = peer.snapshot()
    finally:
        output = dds_helpers.stop_process_group(proc)
        peer.close()
    return {"got": got, "output": output}


def test_residuals_equal_the_core_and_trip(session: dict[str, Any]) -> None:
    core = ResidualMonitor(parse_pairs(["head.ax=CH03"]), synthetic_baseline(), AlarmLimits(1.0, 1.0))
    for k in range(N_TWIN):
        core.twin(condition(k, 1.0, "head.ax"))
    expected = [r for k, s in enumerate(machine_scales()) if (r := core.machine(condition(k, s, "CH03"))[0])]
    msgs = session["got"]["/roadheader/residual"]
    assert len(msgs) == len(expected) == N_SAME + N_DOUBLE - 15, session["output"][-2000:]
    for msg, ref in zip(msgs, expected, strict=True):
        by_name = {i.indicator: i.residual for i in ref.indicators}
        assert msg.channel == "head.ax=CH03" and msg.level == ref.level
        assert (msg.rms, msg.velocity_rms) == (by_name["rms"], by_name["velocity_rms"])
        assert list(msg.band_rms) == [i.residual for i in ref.indicators[2:]]
    assert msgs[0].level == OK and msgs[0].velocity_rms == 0.0
    assert msgs[-1].level == ERROR and msgs[-1].velocity_rms == pytest.approx(100.0)


def test_diagnostics_name_the_pair_and_its_band(session: dict[str, Any]) -> None:
    every = [s for m in session["got"]["/diagnostics"] for s in m.status]
    statuses = [s for s in every if s.name.startswith("residual_monitor")]  # only this node's (a shared domain)
    assert {s.name for s in statuses} == {"residual_monitor: head.ax=CH03"}
    last = statuses[-1]
    # the worst indicator relative to its band: rms, +20 against +-1 (velocity: +100 against +-10)
    assert last.level == bytes([ERROR]) and last.message == "ERROR: rms machine - twin +20 (band +-1 alert, +-2 trip)"
    assert {v.key for v in last.values} >= {"rms", "velocity_rms", "band_rms_2_10"}
