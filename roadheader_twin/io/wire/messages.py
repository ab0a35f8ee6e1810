"""Block <-> message conversions, written once as plain field values (nested dicts, ndarrays, numbers).

Forward: `*_fields(block)` returns the message's fields as nested dicts ({"header": {"stamp": {"sec",
"nanosec"}, "frame_id"}, "ra": ndarray, ...}) with ndarrays of the exact field dtype; `to_rosbags(store,
msgtype, fields)` builds the rosbags dataclass from them; the rclpy side can do the same with its message
classes (e.g. `rosidl_runtime_py.set_message_fields`). Reverse: `*_from_msg(msg)` reads any object with the
message's attributes - a rosbags dataclass or an rclpy message alike.

Units and conventions (MODEL.md, REP 103): sim time stamps; a block is stamped at its first sample,
t0 = first_index * period (s). Forces in N, torque in N*m, accelerations in m/s^2 (angular: rad/s^2).
WrenchStamped mirror: force = (Rb, Ra, Rc) - x is the swing direction, y is up (lift) - and
torque = (0, 0, -M): the load torque M resists the +z rotation of the head (E-M8).
Imu mirror (REP 145): linear_acceleration in m/s^2 from a point's "+X"/"+Y" channels (z = 0: planar model);
orientation_covariance[0] = -1 and angular_velocity_covariance[0] = -1 (not provided);
linear_acceleration_covariance diagonal = the channel's noise variance in (m/s^2)^2,
noise_density^2 * min(cutoff_hz, sample_rate / 2), and 0 (unknown) on z. The head's "+RZ" angular
acceleration has no Imu field and is only in AccelerationBlock.
Mirrors are decimated by picking every `step`-th sample of the run (global index % step == 0), no averaging,
so the mirror samples do not depend on how the run was cut into blocks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from dataclasses import fields as dc_fields
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt
from rosbags.interfaces import Nodetype
from rosbags.typesys.store import Typestore

from roadheader_twin.core.blocks import LoadBlock, SensorBlock, SensorChannelInfo, StateBlock
from roadheader_twin.topics import ROTOR_FRAME, frame_of

Fields = dict[str, Any]

# Primitive .msg types -> numpy dtypes (rosbags wants arrays of exactly these).
DTYPES: dict[str, type[np.generic]] = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}

# ChannelInfo.msg has exactly SensorChannelInfo's fields (name, point, direction, unit, sensitivity, ...).
_CHANNEL_FIELDS = tuple(f.name for f in dc_fields(SensorChannelInfo))

NO_DATA_COVARIANCE = np.array([-1.0, 0, 0, 0, 0, 0, 0, 0, 0])  # REP 145: element 0 = -1 -> field not provided


# ---------------------------------------------------------------------------------------------- time stamps


def time_ns(t_s: float) -> int:
    """Sim time in s -> integer ns (rounded to the nearest ns)."""
    return round(t_s * 1e9)


def stamp_fields(t_ns: int) -> Fields:
    """builtin_interfaces/Time fields of a time in ns."""
    sec, nanosec = divmod(int(t_ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def header_fields(t_ns: int, frame_id: str) -> Fields:
    """std_msgs/Header fields."""
    return {"stamp": stamp_fields(t_ns), "frame_id": frame_id}


def stamp_ns(stamp: Any) -> int:
    """A builtin_interfaces/Time (any object with sec, nanosec) -> ns."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def block_time_ns(block: LoadBlock | StateBlock | SensorBlock) -> int:
    """Stamp of a block (its first sample) in ns of sim time."""
    return time_ns(block.t0)


# ---------------------------------------------------------------------------------- blocks -> message fields


def cutting_load_fields(block: LoadBlock, frame_id: str = ROTOR_FRAME) -> Fields:
    """LoadBlock -> roadheader_twin_msgs/CuttingLoad fields (per-pick arrays sample-major)."""
    return {
        "header": header_fields(block_time_ns(block), frame_id),
        "sample_period": float(block.period),
        "first_index": int(block.first_index),
        "ra": _flat(block.ra, np.float64),
        "rb": _flat(block.rb, np.float64),
        "rc": _flat(block.rc, np.float64),
        "m": _flat(block.m, np.float64),
        "engaged_count": _flat(block.engaged, np.uint16),
        "pick_count": int(block.z_factor.shape[1]) if block.z_factor.ndim == 2 else 0,
        "pick_z_factor": _flat(block.z_factor, np.float32),
        "pick_y_factor": _flat(block.y_factor, np.float32),
    }


def rotor_state_fields(block: StateBlock, frame_id: str = ROTOR_FRAME) -> Fields:
    """StateBlock -> roadheader_twin_msgs/RotorState fields (2-D arrays sample-major)."""
    return {
        "header": header_fields(block_time_ns(block), frame_id),
        "sample_period": float(block.period),
        "first_index": int(block.first_index),
        "dof_count": int(block.q.shape[1]),  # 9, or 11 with the shell (S-H1)
        "q": _flat(block.q, np.float64),
        "qd": _flat(block.qd, np.float64),
        "qdd": _flat(block.qdd, np.float64),
        "bearing_force": _flat(block.bearing_force, np.float64),
        "head_load": _flat(block.head_load, np.float64),
        "newton_iterations": _flat(block.newton_iterations, np.uint8),
    }


def acceleration_block_fields(block: SensorBlock, frame_id: str = ROTOR_FRAME) -> Fields:
    """SensorBlock -> roadheader_twin_msgs/AccelerationBlock fields (data channel-major)."""
    return {
        "header": header_fields(block_time_ns(block), frame_id),
        "sample_rate": float(block.sample_rate),
        "first_sample_index": int(block.first_index),
        "channels": [{k: getattr(c, k) for k in _CHANNEL_FIELDS} for c in block.channels],
        "samples_per_channel": len(block),
        "data": _flat(block.data, np.float64),
    }


def decimation_step(sample_rate_hz: float, rate_hz: float) -> int:
    """Samples of the run between two mirror messages (>= 1)."""
    if rate_hz <= 0.0:
        raise ValueError(f"mirror rate must be > 0 Hz, got {rate_hz}")
    return max(1, round(sample_rate_hz / rate_hz))


def _picked(first_index: int, n: int, step: int) -> npt.NDArray[np.intp]:
    """Positions within a block whose global sample index is a multiple of `step`."""
    start = (-first_index) % step
    return np.arange(start, n, step, dtype=np.intp)


def wrench_fields(block: LoadBlock, rate_hz: float, frame_id: str = ROTOR_FRAME) -> list[tuple[int, Fields]]:
    """LoadBlock -> (t_ns, geometry_msgs/WrenchStamped fields) decimated to about `rate_hz`."""
    out: list[tuple[int, Fields]] = []
    for k in _picked(block.first_index, len(block), decimation_step(1.0 / block.period, rate_hz)):
        t_ns = time_ns((block.first_index + int(k)) * block.period)
        force = {"x": float(block.rb[k]), "y": float(block.ra[k]), "z": float(block.rc[k])}
        torque = {"x": 0.0, "y": 0.0, "z": -float(block.m[k])}
        out.append(
            (t_ns, {"header": header_fields(t_ns, frame_id), "wrench": {"force": force, "torque": torque}})
        )
    return out


class PointChannel(Protocol):
    """What point_axes reads of a channel (a SensorChannelInfo or a configured SensorChannel)."""

    @property
    def point(self) -> str: ...
    @property
    def direction(self) -> str: ...
    @property
    def unit(self) -> str: ...


def point_axes(channels: Sequence[PointChannel]) -> dict[str, dict[str, int]]:
    """point -> {"x": index of its "+X" channel, "y": of "+Y"} for points with linear accelerations."""
    axes: dict[str, dict[str, int]] = {}
    for i, c in enumerate(channels):
        axis = {"+X": "x", "+Y": "y", "+Z": "z"}.get(c.direction)
        if axis is not None and c.unit == "m/s^2":
            axes.setdefault(c.point, {})[axis] = i
    return axes


def noise_variance(channel: SensorChannelInfo, sample_rate: float) -> float:
    """Variance of one sample's noise in unit^2: density^2 * bandwidth, bandwidth = min(cutoff, fs / 2)."""
    return float(channel.noise_density) ** 2 * min(float(channel.cutoff_hz), sample_rate / 2.0)


def imu_fields(block: SensorBlock, rate_hz: float) -> list[tuple[str, int, Fields]]:
    """SensorBlock -> (point, t_ns, sensor_msgs/Imu fields) per point, decimated to about `rate_hz`,
    in time order (points in channel order at equal times). Frame ids from topics.frame_of."""
    axes = point_axes(block.channels)
    picks = _picked(block.first_index, len(block), decimation_step(block.sample_rate, rate_hz))
    out: list[tuple[str, int, Fields]] = []
    for k in picks:
        t_ns = time_ns((block.first_index + int(k)) / block.sample_rate)
        for point, idx in axes.items():
            acc = {a: float(block.data[idx[a], k]) if a in idx else 0.0 for a in ("x", "y", "z")}
            cov = np.zeros(9)
            for j, a in enumerate(("x", "y", "z")):
                if a in idx:
                    cov[4 * j] = noise_variance(block.channels[idx[a]], block.sample_rate)
            out.append(
                (
                    point,
                    t_ns,
                    {
                        "header": header_fields(t_ns, frame_of(point)),
                        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
                        "orientation_covariance": NO_DATA_COVARIANCE.copy(),
                        "angular_velocity": {"x": 0.0, "y": 0.0, "z": 0.0},
                        "angular_velocity_covariance": NO_DATA_COVARIANCE.copy(),
                        "linear_acceleration": acc,
                        "linear_acceleration_covariance": cov,
                    },
                )
            )
    return out


def clock_fields(t_ns: int) -> Fields:
    """rosgraph_msgs/Clock fields."""
    return {"clock": stamp_fields(t_ns)}


# ---------------------------------------------------------------------------------- messages -> blocks


def load_block_from_msg(msg: Any) -> LoadBlock:
    """CuttingLoad (rosbags or rclpy object) -> LoadBlock. Arrays may be read-only views of the message."""
    picks = int(msg.pick_count)
    return LoadBlock(
        first_index=int(msg.first_index),
        period=float(msg.sample_period),
        ra=_arr(msg.ra, np.float64),
        rb=_arr(msg.rb, np.float64),
        rc=_arr(msg.rc, np.float64),
        m=_arr(msg.m, np.float64),
        engaged=_arr(msg.engaged_count, np.uint16),
        z_factor=_arr(msg.pick_z_factor, np.float32).reshape(-1, picks),
        y_factor=_arr(msg.pick_y_factor, np.float32).reshape(-1, picks),
    )


def state_block_from_msg(msg: Any) -> StateBlock:
    """RotorState -> StateBlock."""
    dof = int(msg.dof_count)
    return StateBlock(
        first_index=int(msg.first_index),
        period=float(msg.sample_period),
        q=_arr(msg.q, np.float64).reshape(-1, dof),
        qd=_arr(msg.qd, np.float64).reshape(-1, dof),
        qdd=_arr(msg.qdd, np.float64).reshape(-1, dof),
        bearing_force=_arr(msg.bearing_force, np.float64).reshape(-1, 4),
        head_load=_arr(msg.head_load, np.float64).reshape(-1, 4),
        newton_iterations=_arr(msg.newton_iterations, np.uint8),
    )


def sensor_block_from_msg(msg: Any) -> SensorBlock:
    """AccelerationBlock -> SensorBlock."""
    channels = tuple(SensorChannelInfo(**{k: getattr(c, k) for k in _CHANNEL_FIELDS}) for c in msg.channels)
    n = int(msg.samples_per_channel)
    return SensorBlock(
        first_index=int(msg.first_sample_index),
        sample_rate=float(msg.sample_rate),
        channels=channels,
        data=_arr(msg.data, np.float64).reshape(len(channels), n),
    )


@dataclass(frozen=True)
class WrenchSample:
    """One WrenchStamped mirror sample mapped back to the paper's loads: ra, rb, rc in N, m in N*m."""

    t_ns: int
    ra: float
    rb: float
    rc: float
    m: float


def wrench_sample_from_msg(msg: Any) -> WrenchSample:
    """WrenchStamped mirror -> loads (inverse of `wrench_fields`)."""
    f, tq = msg.wrench.force, msg.wrench.torque
    return WrenchSample(stamp_ns(msg.header.stamp), float(f.y), float(f.x), float(f.z), -float(tq.z))


@dataclass(frozen=True)
class ImuSample:
    """One Imu mirror sample: frame id, time in ns, linear acceleration (x, y, z) in m/s^2."""

    frame_id: str
    t_ns: int
    accel: tuple[float, float, float]


def imu_sample_from_msg(msg: Any) -> ImuSample:
    """Imu mirror -> its acceleration sample."""
    a = msg.linear_acceleration
    return ImuSample(
        str(msg.header.frame_id), stamp_ns(msg.header.stamp), (float(a.x), float(a.y), float(a.z))
    )


# ---------------------------------------------------------------------------------- fields -> rosbags objects


def to_rosbags(store: Typestore, msgtype: str, fields: Fields) -> Any:
    """Build the rosbags dataclass of `msgtype` from nested field values; missing fields get ROS defaults."""
    cls = store.types[msgtype]
    kwargs: Fields = {}
    for name, (node, detail) in store.fielddefs[msgtype][1]:
        value = fields.get(name)
        if value is None:
            kwargs[name] = _default(store, node, detail)
        else:
            kwargs[name] = _convert(store, node, detail, value)
    return cls(**kwargs)


def _convert(store: Typestore, node: int, detail: Any, value: Any) -> Any:
    if node == Nodetype.NAME:
        return value if not isinstance(value, dict) else to_rosbags(store, detail, value)
    if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        (sub_node, sub_detail), _ = detail
        if sub_node == Nodetype.BASE and sub_detail[0] in DTYPES:
            return np.asarray(value, dtype=DTYPES[sub_detail[0]])
        return [_convert(store, sub_node, sub_detail, v) for v in value]
    return value


def _default(store: Typestore, node: int, detail: Any) -> Any:
    if node == Nodetype.NAME:
        return to_rosbags(store, detail, {})
    if node == Nodetype.BASE:
        return "" if detail[0] in ("string", "wstring") else DTYPES.get(detail[0], np.float64)(0).item()
    (sub_node, sub_detail), count = detail
    count = count if node == Nodetype.ARRAY else 0
    if sub_node == Nodetype.BASE and sub_detail[0] in DTYPES:
        return np.zeros(count, dtype=DTYPES[sub_detail[0]])
    return [_default(store, sub_node, sub_detail) for _ in range(count)]


def _flat(a: npt.NDArray[Any], dtype: type[np.generic]) -> npt.NDArray[Any]:
    """Row-major flattened contiguous copy-free (when possible) array of `dtype`."""
    return np.ascontiguousarray(a, dtype=dtype).reshape(-1)


def _arr(values: Any, dtype: type[np.generic]) -> Any:
    """A message array (ndarray, array.array, list) as an ndarray of `dtype`, not copied if possible."""
    return np.asarray(values, dtype=dtype)
