"""QoS of the twin's topics per timing mode: one table for the nodes, the bring-up and the docs.

| kind   | topics                         | paced                          | fast                   |
|--------|--------------------------------|--------------------------------|------------------------|
| block  | CuttingLoad, RotorState        | reliable, keep last 10         | reliable, keep all     |
| stream | AccelerationBlock              | best effort, keep last 5       | reliable, keep all     |
| mirror | WrenchStamped, Imu             | best effort, keep last 5       | reliable, keep all     |
| clock  | /clock                         | reliable, keep last 1          | reliable, keep all     |

All volatile. Paced mode offers what `io.bag.topics` records (a live twin: sensor-data QoS for the streams,
reliable for the blocks the pipeline itself must not lose). Fast mode offers every topic reliable with
keep-all history, so nothing is dropped however far a subscriber lags; the load generator's flow control
(at most `max_blocks_ahead` blocks in flight) bounds what is queued. A reliable publisher serves both
reliable and best-effort subscribers; a best-effort one only best-effort subscribers.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos

from roadheader_twin.io.bag.topics import CLOCK_QOS, RELIABLE_QOS, SENSOR_DATA_QOS

KINDS = ("block", "stream", "mirror", "clock")
_PACED: dict[str, Qos] = {
    "block": RELIABLE_QOS,
    "stream": SENSOR_DATA_QOS,
    "mirror": SENSOR_DATA_QOS,
    "clock": CLOCK_QOS,
}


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
    return keep_all_reliable() if fast else from_rosbags(_PACED[kind])


def describe(qos: QoSProfile) -> str:
    """Short text of a profile, e.g. 'reliable, keep last 10'."""
    history = "keep all" if qos.history == HistoryPolicy.KEEP_ALL else f"keep last {qos.depth}"
    return f"{qos.reliability.name.lower().replace('_', ' ')}, {history}"
