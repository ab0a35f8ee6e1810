"""One sample of the machine's state as its controller reports it, and its message fields (S-T1).

A `MachineSample` carries the quantities of roadheader_twin_msgs/MachineState in their units (r/min, kW, A,
m/min, rad, Protodyakonov f); what a source does not provide is NaN (rock_class ""). `t_s` is the source's
timestamp of the sample in s (a PLC log's time column, the OPC UA server's source timestamp, the emulated
machine's sim time). The boom angles also travel as sensor_msgs/JointState (joints BOOM_JOINTS).

Rock classes (S-T1): an operator-entered class without a number is mapped to the middle of its band of the
Protodyakonov scale (ROCK_CLASS_F); an unknown class leaves rock_f NaN (the twin keeps its rock).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from roadheader_twin.io.wire.messages import Fields, header_fields, stamp_ns

# The numeric quantities of MachineState: name -> unit. Order as in MachineState.msg.
QUANTITIES: dict[str, str] = {
    "head_speed_rpm": "r/min",
    "motor_power_kw": "kW",
    "motor_current_a": "A",
    "swing_m_per_min": "m/min",
    "boom_swing_rad": "rad",
    "boom_lift_rad": "rad",
    "rock_f": "-",
}
SOURCES = ("bag", "csv", "parquet", "opcua", "emulator")
BOOM_JOINTS = ("boom_swing", "boom_lift")  # sensor_msgs/JointState names of the boom angles (rad)
MACHINE_FRAME = "machine"

# Protodyakonov scale, middle of each class's band of f (S-T1).
ROCK_CLASS_F: dict[str, float] = {
    "very soft": 0.5,
    "soft": 1.0,
    "fairly soft": 1.75,
    "medium": 3.0,
    "medium-hard": 4.5,
    "fairly hard": 5.5,
    "hard": 8.0,
    "very hard": 15.0,
    "extremely hard": 20.0,
}


def rock_f_of_class(rock_class: str) -> float:
    """f for an operator-entered rock class (ROCK_CLASS_F, case and '_'/'-'/' ' insensitive); NaN if unknown."""
    key = " ".join(rock_class.strip().lower().replace("_", " ").split())
    for name, value in ROCK_CLASS_F.items():
        if key in (name, name.replace("-", " ")):
            return value
    return math.nan


@dataclass(frozen=True)
class MachineSample:
    """The machine's state at time t_s (s); units as in QUANTITIES, NaN = not provided."""

    t_s: float
    head_speed_rpm: float = math.nan
    motor_power_kw: float = math.nan
    motor_current_a: float = math.nan
    swing_m_per_min: float = math.nan
    boom_swing_rad: float = math.nan
    boom_lift_rad: float = math.nan
    rock_f: float = math.nan
    rock_class: str = ""
    source: str = ""
    sequence: int = 0

    def with_values(self, **values: Any) -> MachineSample:
        """A copy with some fields changed."""
        return replace(self, **values)

    @property
    def effective_rock_f(self) -> float:
        """rock_f, else the f of rock_class (S-T1), else NaN."""
        if math.isfinite(self.rock_f):
            return self.rock_f
        return rock_f_of_class(self.rock_class) if self.rock_class else math.nan

    def values(self) -> dict[str, float]:
        """The numeric quantities by name."""
        return {name: float(getattr(self, name)) for name in QUANTITIES}


SAMPLE_FIELDS = tuple(f.name for f in fields(MachineSample))


def machine_state_fields(sample: MachineSample, frame_id: str = MACHINE_FRAME) -> Fields:
    """MachineSample -> roadheader_twin_msgs/MachineState fields (header stamped at t_s)."""
    return {
        "header": header_fields(round(sample.t_s * 1e9), frame_id),
        **sample.values(),
        "rock_class": sample.rock_class,
        "source": sample.source,
        "sequence": int(sample.sequence),
    }


def joint_state_fields(sample: MachineSample, frame_id: str = MACHINE_FRAME) -> Fields | None:
    """The boom angles as sensor_msgs/JointState fields (position in rad); None if neither is known."""
    angles = (sample.boom_swing_rad, sample.boom_lift_rad)
    if not any(math.isfinite(a) for a in angles):
        return None
    return {
        "header": header_fields(round(sample.t_s * 1e9), frame_id),
        "name": list(BOOM_JOINTS),
        "position": [float(a) for a in angles],
        "velocity": [],
        "effort": [],
    }


def sample_from_msg(msg: Any) -> MachineSample:
    """A MachineState message (rclpy or rosbags) -> MachineSample."""
    values = {name: float(getattr(msg, name)) for name in QUANTITIES}
    return MachineSample(
        t_s=stamp_ns(msg.header.stamp) * 1e-9,
        rock_class=str(msg.rock_class),
        source=str(msg.source),
        sequence=int(msg.sequence),
        **values,
    )
