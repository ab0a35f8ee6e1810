"""The twin's topics as a bag records them: message type and offered QoS per topic (one table, no ROS import).

Streams (AccelerationBlock, the Imu and WrenchStamped mirrors) are offered with the sensor-data profile
(best effort, keep last 5, volatile), like rclpy's `qos_profile_sensor_data`; the load and state blocks with
reliable, keep last 10, volatile, so a reliable subscriber (the recorder, the analysis) gets every block;
/clock with reliable, keep last 1, which both best-effort and reliable subscribers accept. The ROS nodes map
these `rosbags.interfaces.Qos` tuples to rclpy QoSProfile by enum name (`qos.reliability.name`, ...).
"""

from __future__ import annotations

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime

from roadheader_twin import topics

_DEFAULT_TIME = QosTime(0, 0)  # rmw "default": no deadline / lifespan / lease


def make_qos(
    reliability: QosReliability,
    depth: int,
    history: QosHistory = QosHistory.KEEP_LAST,
    durability: QosDurability = QosDurability.VOLATILE,
) -> Qos:
    """An automatic-liveliness QoS profile with the given reliability, depth and durability (volatile)."""
    return Qos(
        history=history,
        depth=depth,
        reliability=reliability,
        durability=durability,
        deadline=_DEFAULT_TIME,
        lifespan=_DEFAULT_TIME,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_DEFAULT_TIME,
        avoid_ros_namespace_conventions=False,
    )


SENSOR_DATA_QOS = make_qos(QosReliability.BEST_EFFORT, 5)
RELIABLE_QOS = make_qos(QosReliability.RELIABLE, 10)
CLOCK_QOS = make_qos(QosReliability.RELIABLE, 1)
# every message to a reader that joins late, in both modes (operating_point/applied: ros/qos.py latched_events)
LATCHED_QOS = make_qos(QosReliability.RELIABLE, 1, QosHistory.KEEP_ALL, QosDurability.TRANSIENT_LOCAL)

# QoS kind (topics.KINDS) -> the QoS offered in paced mode and recorded in bags; fast mode: reliable, keep all.
PACED_QOS: dict[str, Qos] = {
    "block": RELIABLE_QOS,
    "event": RELIABLE_QOS,
    "stream": SENSOR_DATA_QOS,
    "mirror": SENSOR_DATA_QOS,
    "clock": CLOCK_QOS,
    "latched": LATCHED_QOS,
}
FAST_QOS_TEXT = "reliable, keep all"

# canonical topic -> (message type, offered QoS) of every topic of the twin's default recording
# (topics.SPECS with `recorded`); the Imu mirrors are every topic under topics.IMU_PREFIX.
TWIN_TOPICS: dict[str, tuple[str, Qos]] = {
    spec.name: (spec.type, PACED_QOS[spec.kind]) for spec in topics.SPECS if spec.recorded and spec != topics.IMU_SPEC
}


def twin_topic(topic: str) -> tuple[str, Qos] | None:
    """(type, offered QoS) of one of the twin's recorded topics, None for a topic the twin does not record."""
    spec = topics.spec_of(topic)
    if spec is None or not spec.recorded:
        return None
    return spec.type, PACED_QOS[spec.kind]


def qos_text(qos: Qos) -> str:
    """A QoS as the docs write it, e.g. 'best effort, keep last 5'."""
    history = "keep all" if qos.history == QosHistory.KEEP_ALL else f"keep last {qos.depth}"
    latched = ", transient local" if qos.durability == QosDurability.TRANSIENT_LOCAL else ""
    return f"{qos.reliability.name.lower().replace('_', ' ')}, {history}{latched}"


def topic_table() -> str:
    """The Markdown topic table of README.md and docs/ros.md, generated from topics.SPECS (a test compares)."""
    lines = ["| topic | type | published by | rate | QoS paced | QoS fast |", "|---|---|---|---|---|---|"]
    for spec in topics.SPECS:
        name = topics.topic_name(spec).replace("{point}", "<point>")
        paced = qos_text(PACED_QOS[spec.kind]) + (" (event)" if not spec.waits_for_readers else "")
        fast = paced if spec.kind == "latched" else FAST_QOS_TEXT
        lines.append(f"| `{name}` | `{spec.type}` | {spec.publisher} | {spec.rate} | {paced} | {fast} |")
    return "\n".join(lines) + "\n"
