"""The twin's topics: one table (SPECS) of name, message type, QoS kind, publisher and rate per topic, from which
the nodes' publishers (ros/common.py, ros/qos.py), the recorder and the bag writer (io/bag/topics.py) and the
topic tables of README.md and docs/ros.md (`io.bag.topics.topic_table()`, checked by a test) are derived.

The nodes run in the namespace NAMESPACE (/roadheader) by default and use relative topic names
(`relative()`), so `--ros-args -r __ns:=/twin2` moves a whole twin and two twins can share a ROS domain.
/clock is global, as ROS requires. Bags keep the canonical names below (/roadheader/...) whatever namespace
a twin ran in (the recorder maps its namespace onto NAMESPACE, the player back onto its own), so every bag
reads the same. `topic_name(spec, namespace)` names a topic in another namespace, e.g. a second twin as the
machine emulator in MACHINE_NAMESPACE (/machine).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

MSG_PACKAGE = "roadheader_twin_msgs"
NAMESPACE = "/roadheader"  # default namespace of the twin's nodes
MACHINE_NAMESPACE = "/machine"  # namespace of the machine's own data (telemetry, its accelerations)
KINDS = ("block", "stream", "mirror", "clock", "event", "latched")  # QoS kinds (ros/qos.py, io/bag/topics.py)


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the twin: the only place its name, type, QoS kind and rate are written.

    relative: the name in the twin's namespace ("cutting_load"), or an absolute name ("/clock",
    "/diagnostics", "/machine/state") that no namespace moves; "imu/{point}" stands for one topic per sensor
    point. type: the ROS message type name. kind: the QoS kind (KINDS): block and event reliable, stream and
    mirror best effort (sensor data), clock reliable keep last 1 (paced mode); every kind reliable keep-all in
    fast mode; an event topic carries rare messages and waits for no reader at start-up. publisher: the node
    (or command) that publishes it; rate: what the docs say about its rate. recorded: part of the twin's
    default recording (the recorder subscribes before any producer exists)."""

    relative: str
    type: str
    kind: str
    publisher: str
    rate: str
    recorded: bool = True

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"topic {self.relative}: unknown QoS kind {self.kind!r}")

    @property
    def is_global(self) -> bool:
        """True for an absolute name, which no namespace moves."""
        return self.relative.startswith("/")

    @property
    def name(self) -> str:
        """The canonical name (in NAMESPACE), as bags keep it."""
        return topic_name(self)

    @property
    def waits_for_readers(self) -> bool:
        """False for an event topic: its publisher starts without waiting for readers."""
        return self.kind not in ("event", "latched")


_NAMESPACE_RE = re.compile(r"(/[A-Za-z][A-Za-z0-9_]*)+")


def check_namespace(text: str) -> str:
    """`text` if it is a ROS namespace the twin can run in (/roadheader, /machine, /site/twin2); ValueError
    naming the rule otherwise."""
    if len(text) > 200 or not _NAMESPACE_RE.fullmatch(text):
        raise ValueError(f"namespace {text!r}: expected /NAME[/NAME...], each NAME a letter then letters, digits, _")
    return text


def topic_name(spec: TopicSpec, namespace: str = NAMESPACE) -> str:
    """The full name of a topic in `namespace` (/machine/cutting_load); an absolute name stays as it is."""
    if spec.is_global:
        return spec.relative
    return f"{namespace.rstrip('/')}/{spec.relative}"


_ROTOR = "rotor_simulator"
_ACCEL = "virtual_accelerometer"
SPECS: tuple[TopicSpec, ...] = (
    TopicSpec("cutting_load", f"{MSG_PACKAGE}/msg/CuttingLoad", "block", "load_generator",
              "10 Hz of sim time (400 × 0.25 ms per block)"),
    TopicSpec("cutting_load/wrench", "geometry_msgs/msg/WrenchStamped", "mirror", "load_generator",
              "50 Hz (`wrench_rate`), sent with each block"),
    TopicSpec("rotor_state", f"{MSG_PACKAGE}/msg/RotorState", "block", _ROTOR,
              "one per CuttingLoad (1000 states at 10 kHz)"),
    TopicSpec("acceleration", f"{MSG_PACKAGE}/msg/AccelerationBlock", "stream", _ACCEL,
              "16 Hz (one row per channel × 128 samples at 2048 Hz)"),
    TopicSpec("imu/{point}", "sensor_msgs/msg/Imu", "mirror", _ACCEL,
              "one topic per sensor point (head, spindle2, spindle1 by default), 50 Hz (`config.sensor.imu_rate`)"),
    TopicSpec("/clock", "rosgraph_msgs/msg/Clock", "clock", _ROTOR, "100 Hz of sim time (`clock_rate`)"),
    TopicSpec("fault_events", "std_msgs/msg/String", "event", _ROTOR,
              "one JSON message per live fault switch (docs/faults.md)"),
    TopicSpec("condition", f"{MSG_PACKAGE}/msg/ConditionIndicators", "block", "monitor",
              "one per channel and AccelerationBlock"),
    TopicSpec("spectrum", f"{MSG_PACKAGE}/msg/Spectrum", "block", "monitor", "one per channel per s of sim time"),
    TopicSpec("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "block", "monitor",
              "1 Hz wall + each level change"),
    TopicSpec("order_spectrum", f"{MSG_PACKAGE}/msg/Spectrum", "block", "monitor",
              "one per channel per s of sim time: amplitude over orders of f_r (frequency fields in orders)"),
    TopicSpec("residual", f"{MSG_PACKAGE}/msg/ConditionIndicators", "block", "residual_monitor",
              "one per channel pair and machine window: machine - twin (docs/sync.md)"),
    TopicSpec("operating_point", f"{MSG_PACKAGE}/msg/OperatingPoint", "event", "a user or the telemetry follower",
              "requests: a new operating point, applied at the next block boundary"),
    TopicSpec("operating_point/applied", f"{MSG_PACKAGE}/msg/OperatingPoint", "latched", "load_generator",
              "one event per request (applied or refused), stamped in sim time"),
    TopicSpec("estimated_load", f"{MSG_PACKAGE}/msg/LoadEstimate", "block", "load_estimator",
              "one per AccelerationBlock: head force with its covariance"),
    TopicSpec("estimated_load/wrench", "geometry_msgs/msg/WrenchStamped", "block", "load_estimator",
              "the estimated head force as a wrench, with each estimate"),
    TopicSpec("estimated_bearing_load", f"{MSG_PACKAGE}/msg/BearingLoadEstimate", "block", "load_estimator",
              "one per AccelerationBlock: bearing forces with their covariance"),
    TopicSpec("rock_estimate", f"{MSG_PACKAGE}/msg/RockEstimate", "block", "load_estimator",
              "rock strength f with its uncertainty and class probabilities"),
    TopicSpec("bearing_life", f"{MSG_PACKAGE}/msg/BearingLife", "block", "load_estimator",
              "ISO 281 life per bearing from the estimated loads"),
    TopicSpec(f"{MACHINE_NAMESPACE}/state", f"{MSG_PACKAGE}/msg/MachineState", "block", "machine_telemetry",
              "the machine controller's state at its own rate (docs/sync.md)"),
    TopicSpec(f"{MACHINE_NAMESPACE}/joint_states", "sensor_msgs/msg/JointState", "block", "machine_telemetry",
              "the boom's swing and lift angles, with each MachineState"),
)
BY_RELATIVE: dict[str, TopicSpec] = {spec.relative: spec for spec in SPECS}
IMU_SPEC = BY_RELATIVE["imu/{point}"]
GLOBAL_NAMES = frozenset(spec.relative for spec in SPECS if spec.is_global)  # no namespace moves these


def spec(relative: str) -> TopicSpec:
    """The spec of a topic by its relative (or absolute) name; "imu/head" gives the Imu spec."""
    if relative in BY_RELATIVE:
        return BY_RELATIVE[relative]
    if relative.startswith("imu/") and len(relative) > len("imu/"):
        return IMU_SPEC
    raise KeyError(f"{relative!r} is not a topic of the twin")


def spec_of(topic: str) -> TopicSpec | None:
    """The spec of a canonical topic name (/roadheader/cutting_load, /clock, /roadheader/imu/head), or None."""
    try:
        return spec(relative(topic))
    except KeyError:
        return None


def _canonical(relative_name: str) -> str:
    return topic_name(spec(relative_name))


CUTTING_LOAD = _canonical("cutting_load")
CUTTING_LOAD_WRENCH = _canonical("cutting_load/wrench")
ROTOR_STATE = _canonical("rotor_state")
ACCELERATION = _canonical("acceleration")
IMU_PREFIX = f"{NAMESPACE}/imu/"  # + point: sensor_msgs/msg/Imu at a dashboard rate
CLOCK = _canonical("/clock")
HANDSHAKE = "handshake"  # std_msgs/msg/String, relative: start-up confirmations (ros/handshake.py), not recorded
CONDITION = _canonical("condition")
SPECTRUM = _canonical("spectrum")
DIAGNOSTICS = _canonical("/diagnostics")
FAULT_EVENTS = _canonical("fault_events")
OPERATING_POINT = _canonical("operating_point")
OPERATING_POINT_APPLIED = _canonical("operating_point/applied")
ORDER_SPECTRUM = _canonical("order_spectrum")
RESIDUAL = _canonical("residual")
ESTIMATED_LOAD = _canonical("estimated_load")
ESTIMATED_LOAD_WRENCH = _canonical("estimated_load/wrench")
ESTIMATED_BEARING_LOAD = _canonical("estimated_bearing_load")
ROCK_ESTIMATE = _canonical("rock_estimate")
BEARING_LIFE = _canonical("bearing_life")
MACHINE_STATE = _canonical(f"{MACHINE_NAMESPACE}/state")
# the machine's accelerations: `play --as machine`, or the machine emulator's accelerometer (a twin in /machine)
MACHINE_ACCELERATION = topic_name(spec("acceleration"), MACHINE_NAMESPACE)

CUTTING_LOAD_TYPE = spec("cutting_load").type
ROTOR_STATE_TYPE = spec("rotor_state").type
ACCELERATION_TYPE = spec("acceleration").type
CHANNEL_INFO_TYPE = f"{MSG_PACKAGE}/msg/ChannelInfo"
WRENCH_TYPE = spec("cutting_load/wrench").type
IMU_TYPE = IMU_SPEC.type
CLOCK_TYPE = spec("/clock").type
CONDITION_TYPE = spec("condition").type
SPECTRUM_TYPE = spec("spectrum").type
DIAGNOSTICS_TYPE = spec("/diagnostics").type
FAULT_EVENTS_TYPE = spec("fault_events").type
OPERATING_POINT_TYPE = spec("operating_point").type
LOAD_ESTIMATE_TYPE = spec("estimated_load").type
BEARING_LOAD_ESTIMATE_TYPE = spec("estimated_bearing_load").type
ROCK_ESTIMATE_TYPE = spec("rock_estimate").type
BEARING_LIFE_TYPE = spec("bearing_life").type
MACHINE_STATE_TYPE = spec(f"{MACHINE_NAMESPACE}/state").type
MACHINE_JOINT_STATES = _canonical(f"{MACHINE_NAMESPACE}/joint_states")
JOINT_STATE_TYPE = spec(f"{MACHINE_NAMESPACE}/joint_states").type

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


def relative_in(topic: str, namespace: str) -> str:
    """The name a node in `namespace` uses for `topic` of that namespace ('/machine/state' -> 'state')."""
    prefix = namespace.rstrip("/") + "/"
    return topic[len(prefix) :] if topic.startswith(prefix) else topic


def in_namespace(topic: str, namespace: str) -> str:
    """A canonical topic (/roadheader/...) as it is named in `namespace` (/twin2/...); others unchanged."""
    rel = relative(topic)
    if rel == topic:
        return topic
    return f"{namespace.rstrip('/')}/{rel}"


def canonical(topic: str, namespace: str) -> str:
    """A topic of `namespace` (/twin2/cutting_load) under its canonical name (/roadheader/cutting_load); an
    absolute name of the table (/clock, /machine/state) stays as it is."""
    prefix = namespace.rstrip("/") + "/"
    if topic in GLOBAL_NAMES or namespace.rstrip("/") == NAMESPACE or not topic.startswith(prefix):
        return topic
    return f"{NAMESPACE}/{topic[len(prefix) :]}"
