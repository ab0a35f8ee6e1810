"""Topic names and message type names of the twin: one place, used by nodes, bags and tests.

The nodes run in the namespace NAMESPACE (/roadheader) by default and use relative topic names
(`relative()`), so `--ros-args -r __ns:=/twin2` moves a whole twin and two twins can share a ROS domain.
/clock is global, as ROS requires. Bags keep the canonical names below (/roadheader/...) whatever namespace
a twin ran in (the recorder maps its namespace onto NAMESPACE, the player back onto its own), so every bag
reads the same.
"""

from __future__ import annotations

MSG_PACKAGE = "roadheader_twin_msgs"
NAMESPACE = "/roadheader"  # default namespace of the twin's nodes

CUTTING_LOAD = "/roadheader/cutting_load"  # roadheader_twin_msgs/msg/CuttingLoad (blocks)
CUTTING_LOAD_WRENCH = "/roadheader/cutting_load/wrench"  # geometry_msgs/msg/WrenchStamped (mirror)
ROTOR_STATE = "/roadheader/rotor_state"  # roadheader_twin_msgs/msg/RotorState (blocks)
ACCELERATION = "/roadheader/acceleration"  # roadheader_twin_msgs/msg/AccelerationBlock
IMU_PREFIX = "/roadheader/imu/"  # + point: sensor_msgs/msg/Imu at a dashboard rate
CLOCK = "/clock"  # rosgraph_msgs/msg/Clock (sim time), global
HANDSHAKE = "handshake"  # std_msgs/msg/String, relative: start-up confirmations (ros/handshake.py), not recorded
# The monitor node's outputs (relative names "condition", "spectrum" in the twin's namespace; /diagnostics is global).
CONDITION = "/roadheader/condition"  # roadheader_twin_msgs/msg/ConditionIndicators, one per channel and block
SPECTRUM = "/roadheader/spectrum"  # roadheader_twin_msgs/msg/Spectrum, one per channel every second
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/msg/DiagnosticArray, one status per channel
FAULT_EVENTS = "/roadheader/fault_events"  # std_msgs/msg/String, JSON: a fault switched live (docs/faults.md)
# Operating-point requests to the load generator, and its events: applied or refused at a block (docs/sync.md).
OPERATING_POINT = "/roadheader/operating_point"  # roadheader_twin_msgs/msg/OperatingPoint, requests
OPERATING_POINT_APPLIED = "/roadheader/operating_point/applied"  # ... events (transient local: late readers get all)

CUTTING_LOAD_TYPE = f"{MSG_PACKAGE}/msg/CuttingLoad"
ROTOR_STATE_TYPE = f"{MSG_PACKAGE}/msg/RotorState"
ACCELERATION_TYPE = f"{MSG_PACKAGE}/msg/AccelerationBlock"
CHANNEL_INFO_TYPE = f"{MSG_PACKAGE}/msg/ChannelInfo"
WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"
IMU_TYPE = "sensor_msgs/msg/Imu"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
CONDITION_TYPE = f"{MSG_PACKAGE}/msg/ConditionIndicators"
SPECTRUM_TYPE = f"{MSG_PACKAGE}/msg/Spectrum"
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
FAULT_EVENTS_TYPE = "std_msgs/msg/String"
OPERATING_POINT_TYPE = f"{MSG_PACKAGE}/msg/OperatingPoint"

# REP 103 frame ids of the mount points (x forward along the swing direction, y up, z = x cross y).
FRAME_IDS = {
    "head": "cutting_head",
    "spindle2": "spindle_front",
    "spindle1": "spindle_rear",
    "arm": "cutting_arm",
    "cutting_arm": "cutting_arm",  # the cutting-arm point of the shell option (S-H4)
    "shell": "cantilever_shell",  # the shell at the spline end (S-H1)
}
ROTOR_FRAME = "cutting_head"


def frame_of(point: str) -> str:
    """REP 103 frame id of a measurement point (the point's own name where FRAME_IDS has none)."""
    return FRAME_IDS.get(point, point)


def imu_topic(point: str) -> str:
    """The Imu mirror topic of a measurement point."""
    return IMU_PREFIX + point


def relative(topic: str) -> str:
    """The name a node uses for a canonical topic: relative to NAMESPACE ('cutting_load'), /clock as is."""
    prefix = NAMESPACE + "/"
    return topic[len(prefix) :] if topic.startswith(prefix) else topic


def in_namespace(topic: str, namespace: str) -> str:
    """A canonical topic (/roadheader/...) as it is named in `namespace` (/twin2/...); others unchanged."""
    rel = relative(topic)
    if rel == topic:
        return topic
    return f"{namespace.rstrip('/')}/{rel}"


def canonical(topic: str, namespace: str) -> str:
    """A topic of `namespace` (/twin2/cutting_load) under its canonical name (/roadheader/cutting_load)."""
    prefix = namespace.rstrip("/") + "/"
    if topic == CLOCK or namespace.rstrip("/") == NAMESPACE or not topic.startswith(prefix):
        return topic
    return f"{NAMESPACE}/{topic[len(prefix) :]}"
