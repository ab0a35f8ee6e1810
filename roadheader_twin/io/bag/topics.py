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


def make_qos(reliability: QosReliability, depth: int, history: QosHistory = QosHistory.KEEP_LAST) -> Qos:
    """A volatile, automatic-liveliness QoS profile with the given reliability and depth."""
    return Qos(
        history=history,
        depth=depth,
        reliability=reliability,
        durability=QosDurability.VOLATILE,
        deadline=_DEFAULT_TIME,
        lifespan=_DEFAULT_TIME,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_DEFAULT_TIME,
        avoid_ros_namespace_conventions=False,
    )


SENSOR_DATA_QOS = make_qos(QosReliability.BEST_EFFORT, 5)
RELIABLE_QOS = make_qos(QosReliability.RELIABLE, 10)
CLOCK_QOS = make_qos(QosReliability.RELIABLE, 1)

# topic -> (message type, offered QoS). Imu mirrors: every topic under topics.IMU_PREFIX.
TWIN_TOPICS: dict[str, tuple[str, Qos]] = {
    topics.CUTTING_LOAD: (topics.CUTTING_LOAD_TYPE, RELIABLE_QOS),
    topics.CUTTING_LOAD_WRENCH: (topics.WRENCH_TYPE, SENSOR_DATA_QOS),
    topics.ROTOR_STATE: (topics.ROTOR_STATE_TYPE, RELIABLE_QOS),
    topics.ACCELERATION: (topics.ACCELERATION_TYPE, SENSOR_DATA_QOS),
    topics.CLOCK: (topics.CLOCK_TYPE, CLOCK_QOS),
    topics.CONDITION: (topics.CONDITION_TYPE, RELIABLE_QOS),  # the monitor node's outputs (docs/monitoring.md)
    topics.SPECTRUM: (topics.SPECTRUM_TYPE, RELIABLE_QOS),
    topics.DIAGNOSTICS: (topics.DIAGNOSTICS_TYPE, RELIABLE_QOS),
    topics.FAULT_EVENTS: (topics.FAULT_EVENTS_TYPE, RELIABLE_QOS),  # the rotor simulator's live faults
    topics.OPERATING_POINT: (topics.OPERATING_POINT_TYPE, RELIABLE_QOS),  # requests (docs/sync.md)
    topics.OPERATING_POINT_APPLIED: (topics.OPERATING_POINT_TYPE, RELIABLE_QOS),  # the load generator's events
}


def twin_topic(topic: str) -> tuple[str, Qos] | None:
    """(type, offered QoS) of one of the twin's topics, None for a topic the twin does not publish."""
    if topic in TWIN_TOPICS:
        return TWIN_TOPICS[topic]
    if topic.startswith(topics.IMU_PREFIX) and len(topic) > len(topics.IMU_PREFIX):
        return topics.IMU_TYPE, SENSOR_DATA_QOS
    return None
