"""roadheader_twin.ros.convert: io.messages field dicts -> rclpy messages, nested and with fast arrays."""

from __future__ import annotations

import array

import dds_helpers
import numpy as np
import pytest

pytestmark = pytest.mark.dds  # needs the compiled roadheader_twin_msgs


@pytest.fixture(scope="module", autouse=True)
def _interfaces() -> None:
    dds_helpers.ensure_interfaces_built()


def test_nested_fields_and_arrays() -> None:
    """Nested messages, sequences of messages, array.array sequences, fixed-size numpy arrays."""
    from rclpy.serialization import deserialize_message, serialize_message
    from roadheader_twin_msgs.msg import AccelerationBlock
    from sensor_msgs.msg import Imu

    from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
    from roadheader_twin.io.wire.messages import acceleration_block_fields, imu_fields, sensor_block_from_msg
    from roadheader_twin.ros.convert import to_msg

    channels = tuple(SensorChannelInfo(f"head.a{c}", "head", f"+{c.upper()}", "m/s^2", 0.01, 1e-3, 900.0) for c in "xy")
    block = SensorBlock(256, 2048.0, channels, np.random.default_rng(0).standard_normal((2, 128)))
    msg = to_msg(AccelerationBlock, acceleration_block_fields(block))
    assert isinstance(msg.data, array.array) and msg.data.typecode == "d"
    assert msg.channels[1].direction == "+Y" and msg.header.stamp.sec == 0 and msg.header.stamp.nanosec == 125_000_000
    back = sensor_block_from_msg(deserialize_message(serialize_message(msg), AccelerationBlock))
    assert back.data.tobytes() == block.data.tobytes() and back.channels == channels
    _, _, fields = imu_fields(block, 16.0)[0]
    imu = to_msg(Imu, fields)
    assert imu.header.frame_id == "cutting_head" and imu.orientation.w == 1.0
    assert isinstance(imu.linear_acceleration_covariance, np.ndarray)
    assert imu.linear_acceleration_covariance[0] == pytest.approx(1e-6 * 900.0)


def test_unknown_field_is_an_error() -> None:
    """A misspelt field raises KeyError instead of being dropped."""
    from rosgraph_msgs.msg import Clock

    from roadheader_twin.ros.convert import to_msg

    with pytest.raises(KeyError, match="clok"):
        to_msg(Clock, {"clok": {"sec": 1}})


def test_empty_and_typed_arrays() -> None:
    """Empty arrays, uint8/uint16/float32 arrays from ndarrays of other dtypes, and array.array as is."""
    from roadheader_twin_msgs.msg import CuttingLoad

    from roadheader_twin.ros.convert import to_msg

    ra = array.array("d", [1.0, 2.0])
    msg = to_msg(CuttingLoad, {"ra": ra, "engaged_count": np.array([3, 4]), "pick_z_factor": np.zeros(0)})
    assert msg.ra == ra
    assert msg.engaged_count.typecode == "H" and list(msg.engaged_count) == [3, 4]
    assert msg.pick_z_factor.typecode == "f" and len(msg.pick_z_factor) == 0
