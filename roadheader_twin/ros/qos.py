"""QoS of the twin's topics per timing mode, as rclpy profiles: each topic's kind is in topics.SPECS, each
kind's paced QoS in io.bag.topics.PACED_QOS (block, event: reliable, keep last 10; stream, mirror: best effort,
keep last 5; clock: reliable, keep last 1; fast mode: every kind reliable, keep all).

All volatile. Paced mode offers what `io.bag.topics` records (a live twin: sensor-data QoS for the streams,
reliable for the blocks the pipeline itself must not lose). Fast mode offers every topic reliable with
keep-all history, so nothing is dropped however far a subscriber lags; the load generator's flow control
(at most `max_blocks_ahead` blocks in flight) bounds what is queued. A reliable publisher serves both
reliable and best-effort subscribers; a best-effort one only best-effort subscribers.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos

from roadheader_twin import topics
from roadheader_twin.io.bag.topics import PACED_QOS
from roadheader_twin.topics import KINDS


def from_rosbags(qos: Qos) -> QoSProfile:
    """rosbags' Qos tuple (io.bag.topics) -> rclpy QoSProfile, by enum name."""
    return QoSProfile(
        history=HistoryPolicy[qos.history.name],
        depth=max(int(qos.depth), 1),
        reliability=ReliabilityPolicy[qos.reliability.name],
        durability=DurabilityPolicy[qos.durability.name],
    )


def keep_all_reliable() -> QoSProfile:
    """Reliable, keep all, volatile: lock-step (fast) mode."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def latched_events() -> QoSProfile:
    """Reliable, keep all, transient local: an event topic whose every message a reader joining late still
    gets (operating_point/applied: the rotor simulator needs each change before the block it concerns)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def profile(kind: str, fast: bool) -> QoSProfile:
    """The QoS that publishers and the pipeline's own subscriptions of a topic kind use."""
    if kind not in KINDS:
        raise ValueError(f"unknown topic kind {kind!r}")
    if kind == "latched":
        return latched_events()  # the same in both modes: a late reader must get every event
    return keep_all_reliable() if fast else from_rosbags(PACED_QOS[kind])


def topic_profile(topic: str, fast: bool) -> QoSProfile:
    """The QoS of a canonical twin topic (topics.SPECS) in the timing mode; KeyError for an unknown topic."""
    spec = topics.spec_of(topic)
    if spec is None:
        raise KeyError(f"{topic!r} is not a topic of the twin (topics.SPECS)")
    return profile(spec.kind, fast)


def describe(qos: QoSProfile) -> str:
    """Short text of a profile, e.g. 'reliable, keep last 10'."""
    history = "keep all" if qos.history == HistoryPolicy.KEEP_ALL else f"keep last {qos.depth}"
    return f"{qos.reliability.name.lower().replace('_', ' ')}, {history}"
