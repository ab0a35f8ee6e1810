"""Block <-> message field conversions: exact round trips, mirror conventions, rclpy-like inputs."""

from __future__ import annotations

import array
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import synthetic_blocks as sb

from roadheader_twin import topics
from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.io.wire import messages as m
from roadheader_twin.io.wire.typestore import twin_typestore


def _roundtrip(msgtype: str, fields: m.Fields) -> Any:
    store = twin_typestore()
    obj = m.to_rosbags(store, msgtype, fields)
    return store.deserialize_cdr(store.serialize_cdr(obj, msgtype), msgtype)


def _same(a: object, b: object) -> None:
    for name, value in vars(a).items():
        other = getattr(b, name)
        if isinstance(value, np.ndarray):
            assert value.dtype == other.dtype and np.array_equal(value, other), name
        else:
            assert value == other, name


def test_load_block_roundtrip_bit_equal() -> None:
    block = sb.load_block(800, 400, np.random.default_rng(0))
    msg = _roundtrip(topics.CUTTING_LOAD_TYPE, m.cutting_load_fields(block))
    assert msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 200_000_000  # 800 * 0.25 ms
    assert msg.header.frame_id == topics.ROTOR_FRAME and msg.pick_count == sb.N_PICKS
    _same(block, m.load_block_from_msg(msg))


def test_state_block_roundtrip_bit_equal() -> None:
    block = sb.state_block(10_000, 1000, np.random.default_rng(1))
    msg = _roundtrip(topics.ROTOR_STATE_TYPE, m.rotor_state_fields(block))
    assert m.stamp_ns(msg.header.stamp) == 1_000_000_000 and msg.dof_count == 9
    _same(block, m.state_block_from_msg(msg))


def test_sensor_block_roundtrip_bit_equal() -> None:
    block = sb.sensor_block(2048, 128, np.random.default_rng(2))
    msg = _roundtrip(topics.ACCELERATION_TYPE, m.acceleration_block_fields(block))
    assert m.stamp_ns(msg.header.stamp) == 1_000_000_000 and msg.samples_per_channel == 128
    assert msg.data[128] == block.data[1, 0]  # channel-major
    _same(block, m.sensor_block_from_msg(msg))


def test_reverse_accepts_rclpy_like_objects() -> None:
    """rclpy messages expose the same attributes with array.array sequences: the same reverse works."""
    block = sb.sensor_block(0, 16, np.random.default_rng(3))
    f = m.acceleration_block_fields(block)
    msg = SimpleNamespace(
        **{
            **f,
            "data": array.array("d", f["data"]),
            "channels": [SimpleNamespace(**c) for c in f["channels"]],
        }
    )
    _same(block, m.sensor_block_from_msg(msg))


def test_wrench_mirror_axes_and_sign() -> None:
    block = sb.load_block(0, 400, np.random.default_rng(4))
    mirrors = m.wrench_fields(block, rate_hz=100.0)  # 4 kHz / 100 Hz -> every 40th sample
    assert [t for t, _ in mirrors] == [round(k * 0.25e-3 * 1e9) for k in range(0, 400, 40)]
    t_ns, fields = mirrors[1]
    w = _roundtrip(topics.WRENCH_TYPE, fields)
    assert (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z) == (
        block.rb[40],
        block.ra[40],
        block.rc[40],
    )
    assert w.wrench.torque.z == -block.m[40]  # M resists the +z rotation (E-M8)
    back = m.wrench_sample_from_msg(w)
    assert (back.t_ns, back.ra, back.rb, back.rc, back.m) == (
        t_ns,
        block.ra[40],
        block.rb[40],
        block.rc[40],
        block.m[40],
    )


def test_imu_mirror_rep145() -> None:
    block = sb.sensor_block(0, 128, np.random.default_rng(5))
    mirrors = m.imu_fields(block, rate_hz=2048.0 / 64)
    points = [p for p, _, _ in mirrors]
    assert points == ["head", "spindle2", "spindle1"] * 2  # picks at samples 0 and 64
    point, t_ns, fields = mirrors[3]
    imu = _roundtrip(topics.IMU_TYPE, fields)
    assert point == "head" and t_ns == round(64 / 2048 * 1e9)
    assert imu.header.frame_id == topics.FRAME_IDS["head"]
    assert imu.orientation_covariance[0] == -1.0 and imu.angular_velocity_covariance[0] == -1.0
    assert (imu.linear_acceleration.x, imu.linear_acceleration.y) == (block.data[0, 64], block.data[1, 64])
    var = 1e-3**2 * 800.0  # noise_density^2 * min(cutoff, fs / 2)
    assert imu.linear_acceleration_covariance[[0, 4, 8]] == pytest.approx([var, var, 0.0])
    assert m.imu_sample_from_msg(imu).accel == (block.data[0, 64], block.data[1, 64], 0.0)


def test_mirror_decimation_independent_of_block_cut() -> None:
    rng = np.random.default_rng(6)
    whole = sb.sensor_block(0, 300, rng)
    parts = [
        SensorBlock(a, whole.sample_rate, whole.channels, whole.data[:, a:b]) for a, b in ((0, 77), (77, 300))
    ]
    times = [(p, t) for p, t, _ in m.imu_fields(whole, 50.0)]
    assert times == [(p, t) for part in parts for p, t, _ in m.imu_fields(part, 50.0)]


def test_defaults_fill_missing_fields() -> None:
    clock = m.to_rosbags(twin_typestore(), topics.CLOCK_TYPE, m.clock_fields(1_500_000_000))
    assert (clock.clock.sec, clock.clock.nanosec) == (1, 500_000_000)
    imu = m.to_rosbags(twin_typestore(), topics.IMU_TYPE, {})
    assert imu.orientation_covariance.shape == (9,) and imu.header.frame_id == ""
