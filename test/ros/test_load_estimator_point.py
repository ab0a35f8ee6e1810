"""The load_estimator node at an operating-point change (X-R8, X-L5): an applied point with another speed and
swing rebuilds its model there (the rock stays the configured one), the estimates after the change are those of
an OnlineEstimator of that point, the bearing damage carries over and the rock estimate restarts from its
prior on the new point's table; the same point again rebuilds nothing. The node runs in this process (its
callbacks called directly, what it publishes recorded from its publishers)."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator
from typing import Any

import dds_helpers
import numpy as np
import pytest
import rclpy
from roadheader_twin_msgs.msg import AccelerationBlock, OperatingPoint

from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.operating import OperatingPoint as Point
from roadheader_twin.core.model.operating import point_config
from roadheader_twin.core.simulate import run
from roadheader_twin.estimation.online import OnlineEstimator, RockTracker
from roadheader_twin.estimation.rock_scenario import PACKAGED_TABLES, read_tables
from roadheader_twin.io.wire.messages import acceleration_block_fields
from roadheader_twin.ros.convert import to_msg
from roadheader_twin.ros.load_estimator import LoadEstimatorNode

pytestmark = pytest.mark.dds

OVERRIDES = ["shell.enabled=true"]
CHANNELS = ("shell.ax", "shell.ay")


@pytest.fixture
def node() -> Iterator[LoadEstimatorNode]:
    domain = dds_helpers.private_domain_id()
    with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
        rclpy.init(args=["--ros-args", "-p", f"overrides:={OVERRIDES}", "-p", "background_tuning:=false"])
    made = None
    try:
        made = LoadEstimatorNode()
        yield made
    finally:
        if made is not None:
            made.destroy_node()
        rclpy.try_shutdown()


def record(node: LoadEstimatorNode) -> dict[str, list[Any]]:
    """What the node publishes on its estimate, life and rock publishers, by name."""
    got: dict[str, list[Any]] = defaultdict(list)
    for name in ("pub_load", "pub_life", "pub_rock"):
        publisher = getattr(node, name)
        original = publisher.publish

        def keep(msg: Any, name: str = name, original: Any = original) -> None:
            got[name].append(msg)
            original(msg)

        publisher.publish = keep
    return got


def applied(speed: float, swing: float) -> OperatingPoint:
    return to_msg(OperatingPoint, {"speed_rpm": speed, "swing_m_per_min": swing, "rock_f": 10.0, "ramp_s": 0.0,
                                   "accepted": True, "source": "scenario"})


def test_an_operating_point_change_rebuilds_the_model(node: LoadEstimatorNode) -> None:
    config = load_config("fp6", OVERRIDES)
    blocks: list[SensorBlock] = run(config, 43, 4.5).sensor
    got = record(node)
    half = len(blocks) // 2
    for block in blocks[:half]:
        node._on_acceleration(to_msg(AccelerationBlock, acceleration_block_fields(block)))
    before = node.estimator
    assert before is not None and before.estimated_samples > 0
    node._on_operating_point(applied(55.0, 1.5))  # the configured point: nothing to rebuild
    assert node._rebuild is None
    node._on_operating_point(applied(27.0, 1.0))
    assert node._rebuild is not None
    node._rebuild[1].result(timeout=600)  # the worker's model (~10 s on a loaded machine)
    loads_before = len(got["pub_load"])
    for block in blocks[half:]:
        node._on_acceleration(to_msg(AccelerationBlock, acceleration_block_fields(block)))
    assert node.rebuilds == 1 and node.estimator is not before
    assert node.estimator.config.drive.speed_rpm == 27.0 and node.estimator.config.drive.swing_m_per_min == 1.0
    assert node.estimator.config.load.rock_f == config.load.rock_f  # the rock is estimated, not taken
    # after the change: exactly an estimator of the new point, fed the same blocks
    reference = OnlineEstimator(point_config(config, Point(27.0, 1.0, config.load.rock_f)), CHANNELS,
                                blocks[0].sample_rate, node.lag)
    expected = [e for b in blocks[half:] for e in reference.feed(b)]
    after = got["pub_load"][-len(expected):]  # the old model's last estimates (its flush) come before them
    assert len(got["pub_load"]) - loads_before > len(expected) > 0
    assert after[0].first_sample_index == blocks[half].first_index
    for msg, ref in zip(after, expected, strict=True):
        assert msg.first_sample_index == ref.first_index
        np.testing.assert_array_equal(np.asarray(msg.force).reshape(-1, 3), ref.force)
    # Miner's sum carries over: the life after the change counts the damage before it (the old model's, its
    # held estimates flushed at the change included)
    damage_before = [life.damage for life in before.life()]
    assert all(d > 0 for d in damage_before)
    assert node.estimator.prior_damage == pytest.approx(damage_before, rel=1e-12)
    life = node.estimator.life()
    assert all(life[b].damage > damage_before[b] for b in range(2))
    # the rock estimate: the new point's table, started again from the prior
    assert node.rock is not None
    table = read_tables(PACKAGED_TABLES)
    tracker = RockTracker(table, 27.0, 1.0)
    for e in expected:
        tracker.feed(e)
    np.testing.assert_array_equal(node.rock.estimator.table.mean, tracker.estimator.table.mean)
    assert tracker.updates >= 1
    assert node.rock.estimator.mean() == pytest.approx(tracker.estimator.mean(), rel=1e-12)
    assert got["pub_rock"] and got["pub_rock"][-1].rock_f == pytest.approx(tracker.estimator.mean(), rel=1e-12)
