"""The load_estimator node over real DDS gives what OnlineEstimator gives on the same blocks, and loses none.

The test process runs 3 s of the shell-enabled twin, publishes its AccelerationBlocks (reliable) to a
load_estimator process and collects LoadEstimate, WrenchStamped, BearingLoadEstimate, BearingLife and
RockEstimate; the same blocks go through the core in this process."""

from __future__ import annotations

import json
import os
import time
from typing import Any

import dds_helpers
import numpy as np
import pipeline_helpers
import pytest
from dds_peer import DdsPeer
from geometry_msgs.msg import WrenchStamped
from roadheader_twin_msgs.msg import AccelerationBlock, BearingLife, BearingLoadEstimate, LoadEstimate, RockEstimate

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
from roadheader_twin.estimation.online import OnlineEstimator, RockTracker
from roadheader_twin.estimation.rock import CLASS_LABELS
from roadheader_twin.estimation.rock_scenario import PACKAGED_TABLES, read_tables
from roadheader_twin.io.wire.messages import acceleration_block_fields
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg

pytestmark = pytest.mark.dds

OVERRIDES = ["shell.enabled=true"]
ESTIMATED = "/roadheader/estimated_load"
SETTLE_S = 60.0  # s for the estimator's last estimates to arrive after the twin ended
OUT_TOPICS = {
    "/roadheader/estimated_load": LoadEstimate,
    "/roadheader/estimated_load/wrench": WrenchStamped,
    "/roadheader/estimated_bearing_load": BearingLoadEstimate,
    "/roadheader/bearing_life": BearingLife,
    "/roadheader/rock_estimate": RockEstimate,
}


class Peer(DdsPeer):
    """Publishes the blocks, collects the outputs."""

    def __init__(self, domain: int) -> None:
        super().__init__(domain, f"test_estimator_peer_{os.getpid()}", OUT_TOPICS)
        self.pub = self.node.create_publisher(AccelerationBlock, "/roadheader/acceleration", qos.keep_all_reliable())

    def samples(self) -> int:
        return sum(m.samples for m in self.got("/roadheader/estimated_load"))


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    config = load_config("fp6", OVERRIDES)
    blocks: list[SensorBlock] = run(config, 41, 2.5).sensor
    domain = dds_helpers.private_domain_id()
    out = tmp_path_factory.mktemp("estimator")
    params = {"reliable_input": True, "background_tuning": False, "overrides": str(OVERRIDES),
              "summary_file": str(out / "est.json")}
    proc = dds_helpers.spawn_node_process(pipeline_helpers.node_args("load_estimator", params),
                                          pipeline_helpers.node_env(domain))
    peer = Peer(domain)
    try:
        dds_helpers.wait_for_subscribers(peer.pub, timeout=120)
        for topic in OUT_TOPICS:
            dds_helpers.wait_until(lambda t=topic: peer.node.count_publishers(t) >= 1, 60, f"publisher of {topic}")
        time.sleep(1.0)  # reader-side discovery (docs/ros.md: settle)
        for block in blocks:
            peer.pub.publish(to_msg(AccelerationBlock, acceleration_block_fields(block)))
            time.sleep(0.002)
        end = SensorBlock(blocks[-1].first_index + len(blocks[-1]), blocks[0].sample_rate, blocks[0].channels,
                          np.zeros((len(blocks[0].channels), 0)))
        peer.pub.publish(to_msg(AccelerationBlock, acceleration_block_fields(end)))
        total = sum(len(b) for b in blocks)
        dds_helpers.wait_until(lambda: peer.samples() >= total, 180, "every estimate")
        time.sleep(0.5)
        got = peer.snapshot()
    finally:
        output = dds_helpers.stop_process_group(proc)
        peer.close()
    return {"blocks": blocks, "got": got, "config": config, "output": output, "summary": out / "est.json"}


def test_estimates_equal_the_core_and_none_is_lost(session: dict[str, Any]) -> None:
    blocks = session["blocks"]
    core = OnlineEstimator(session["config"], ("shell.ax", "shell.ay"), blocks[0].sample_rate, lag=256)
    expected = [e for b in blocks for e in core.feed(b)] + core.flush()
    msgs = session["got"]["/roadheader/estimated_load"]
    assert len(msgs) == len(expected)
    index = blocks[0].first_index
    for msg, ref in zip(msgs, expected, strict=True):
        assert msg.first_sample_index == ref.first_index == index  # contiguous: no sample lost
        index += msg.samples
        np.testing.assert_array_equal(np.asarray(msg.force).reshape(-1, 3), ref.force)
        assert list(msg.channels) == ["shell.ax", "shell.ay"]
    assert index == blocks[-1].first_index + len(blocks[-1])
    bearing = session["got"]["/roadheader/estimated_bearing_load"]
    assert sum(m.samples for m in bearing) == index - blocks[0].first_index
    wrench = session["got"]["/roadheader/estimated_load/wrench"]
    assert len(wrench) == len(msgs)
    assert wrench[-1].wrench.force.x == pytest.approx(expected[-1].force[-1, 0], rel=1e-12)
    lives = session["got"]["/roadheader/bearing_life"]
    assert lives and list(lives[-1].bearing) == ["b1", "b2"] and all(v > 0 for v in lives[-1].l10_h)
    summary = json.loads(session["summary"].read_text())
    assert summary["lost_samples"] == 0 and summary["restarts"] == 0
    # the rock strength: one posterior per whole second after the first, the core's tracker's on the same estimates
    config = session["config"]
    tracker = RockTracker(read_tables(PACKAGED_TABLES), config.drive.speed_rpm, config.drive.swing_m_per_min)
    means = []
    for block in expected:
        if tracker.feed(block):
            means.append(tracker.estimator.mean())
    rocks = session["got"]["/roadheader/rock_estimate"]
    assert len(rocks) == len(means) >= 1
    for msg, mean in zip(rocks, means, strict=True):
        assert msg.rock_f == mean and msg.rock_f_std > 0
        assert list(msg.class_labels) == list(CLASS_LABELS) and sum(msg.class_probability) == pytest.approx(1.0)


@pytest.fixture(scope="module")
def paced(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A paced three-node twin (shell enabled, 4 s) with the load_estimator on its best-effort acceleration."""
    domain = dds_helpers.private_domain_id()
    out = tmp_path_factory.mktemp("paced")
    overrides = "['shell.enabled=true']"
    estimator = dds_helpers.spawn_node_process(
        pipeline_helpers.node_args("load_estimator", {"overrides": overrides, "summary_file": str(out / "est.json")}),
        pipeline_helpers.node_env(domain))
    try:
        with pipeline_helpers.collector(domain, list(pipeline_helpers.TOPIC_TYPES), fast=False) as c:
            c.subscribe(ESTIMATED, LoadEstimate)
            # the estimator builds its model first, then subscribes: wait for it before the twin starts
            dds_helpers.wait_until(lambda: c.node.count_subscribers("/roadheader/acceleration") >= 2, 180,
                                   "the load_estimator's subscription")
            time.sleep(1.0)
            params = {"mode": "paced", "duration": 4.0, "seed": 5, "extra_subscribers": 1, "wait_timeout": 60.0,
                      "overrides": overrides}
            results = pipeline_helpers.run_pipeline(domain, params, out, timeout=180)
            # what the twin published, from its accelerometer's summary: the collector's best-effort reader (the
            # paced QoS) may drop blocks on a busy machine, and did (36 of 73), so it cannot count them
            sent = json.loads((out / "virtual_accelerometer.json").read_text())
            # the estimator's last blocks: until its estimates cover every sample sent (or SETTLE_S: the asserts
            # below then say what is missing)
            deadline = time.monotonic() + SETTLE_S
            while sum(m.samples for m in c.got(ESTIMATED)) < sent["samples_per_channel"]:
                if time.monotonic() > deadline:
                    break
                time.sleep(0.05)
    finally:
        output = dds_helpers.stop_process_group(estimator)
    completed = sent["exit_code"] == 0  # then its last message was the end-of-run marker (an empty block)
    return {"results": results, "published": sent["published"].get("/roadheader/acceleration", 0),
            "markers": int(completed), "samples_sent": sent["samples_per_channel"],
            "summary": json.loads((out / "est.json").read_text()), "output": output}


def test_keeps_pace_with_a_paced_twin(paced: dict[str, Any]) -> None:
    """Every AccelerationBlock the paced twin published (its accelerometer's count, end-of-run marker aside) is
    estimated - none lost, no restart - each in well under a block period (62.5 ms) of CPU time. Whether the
    paced twin itself completes on a loaded machine is test_pipeline_dds's concern, not this one's."""
    summary = paced["summary"]
    blocks_sent = paced["published"] - paced["markers"]
    if blocks_sent < 8:
        pytest.skip(f"the paced twin published only {blocks_sent} blocks on this machine: {paced['results']}")
    assert summary["lost_samples"] == 0 and summary["restarts"] == 0, (summary, paced["output"][-3000:])
    assert summary["blocks"] == blocks_sent, (summary, paced["published"], paced["output"][-3000:])
    assert summary["estimated_samples"] == paced["samples_sent"], summary
    assert summary["cpu_ms_per_block"]["p95"] < 62.5 / 2
