"""Publisher process for test_interfaces_dds.py, plus the sample messages both ends compare.

Run: python test/ros/interfaces_publisher.py --prefix /some/namespace
It creates one reliable publisher per message type, waits until each has a subscriber, publishes one
sample message on each, prints "published" and spins until SIGINT. Exit 0 on a clean stop, 1 if no
subscriber shows up within --timeout seconds.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

import dds_helpers
import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from rclpy.executors import ExternalShutdownException
from roadheader_twin_msgs.msg import AccelerationBlock, ChannelInfo, CuttingLoad, RotorState
from std_msgs.msg import Header

NODE_NAME = "interfaces_publisher"
SAMPLES_PER_CHANNEL = 128  # x 2 channels = 256 float64 samples
LOAD_SAMPLES = 8
PICK_COUNT = 38
ROTOR_SAMPLES = 4
DOF_COUNT = 9
MESSAGE_TYPES: dict[str, type[Any]] = {
    "acceleration": AccelerationBlock,
    "cutting_load": CuttingLoad,
    "rotor_state": RotorState,
}


def _header(sec: int, nanosec: int) -> Header:
    return Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id="cutting_head")


def sample_acceleration_block() -> AccelerationBlock:
    """Two channels x 128 samples, with edge values (max/min normal, denormal, large) among the noise."""
    data = np.random.default_rng(2022).standard_normal(2 * SAMPLES_PER_CHANNEL) * 9.81
    data[:4] = [np.finfo(np.float64).max, -np.finfo(np.float64).tiny, 5e-324, 1e300]
    channels = [
        ChannelInfo(
            name="head.ax",
            point="head",
            direction="+X",
            unit="m/s^2",
            sensitivity=0.0102,
            noise_density=1.5e-3,
            cutoff_hz=800.0,
        ),
        ChannelInfo(
            name="head.alpha",
            point="head",
            direction="+RZ",
            unit="rad/s^2",
            sensitivity=0.001,
            noise_density=2.5e-2,
            cutoff_hz=819.2,
        ),
    ]
    return AccelerationBlock(
        header=_header(12, 345_678_901),
        sample_rate=2048.0,
        first_sample_index=2**33 + 5,  # does not fit 32 bits
        channels=channels,
        samples_per_channel=SAMPLES_PER_CHANNEL,
        data=data.tolist(),
    )


def sample_cutting_load() -> CuttingLoad:
    """Eight load samples of 38 picks each."""
    rng = np.random.default_rng(9)
    n = LOAD_SAMPLES
    return CuttingLoad(
        header=_header(3, 250_000),
        sample_period=0.25e-3,
        first_index=2**40 + 1,
        ra=(rng.standard_normal(n) * 3e4 + 8e4).tolist(),
        rb=(rng.standard_normal(n) * 2e4).tolist(),
        rc=(rng.standard_normal(n) * 1e4 + 5e4).tolist(),
        m=(rng.standard_normal(n) * 5e3 + 3e4).tolist(),
        engaged_count=[0, 1, 12, 13, 14, 37, 38, 65535],
        pick_count=PICK_COUNT,
        pick_z_factor=rng.chisquare(4.0, n * PICK_COUNT).astype(np.float32).tolist(),
        pick_y_factor=rng.chisquare(6.0, n * PICK_COUNT).astype(np.float32).tolist(),
    )


def sample_rotor_state() -> RotorState:
    """Four 9-DOF states with bearing forces and applied head loads."""
    rng = np.random.default_rng(22)
    n = ROTOR_SAMPLES
    return RotorState(
        header=_header(3, 100_000),
        sample_period=1e-4,
        first_index=4 * 10**6,
        dof_count=DOF_COUNT,
        q=(rng.standard_normal(n * DOF_COUNT) * 1e-5).tolist(),
        qd=(rng.standard_normal(n * DOF_COUNT) * 1e-2).tolist(),
        qdd=(rng.standard_normal(n * DOF_COUNT) * 10.0).tolist(),
        bearing_force=(rng.standard_normal(n * 4) * 1e5).tolist(),
        head_load=(rng.standard_normal(n * 4) * 5e4).tolist(),
        newton_iterations=[1, 2, 0, 255],
    )


def sample_messages() -> dict[str, Any]:
    """One sample message per topic suffix (keys of MESSAGE_TYPES); the same on every call."""
    return {
        "acceleration": sample_acceleration_block(),
        "cutting_load": sample_cutting_load(),
        "rotor_state": sample_rotor_state(),
    }


def topic_name(prefix: str, key: str) -> str:
    """The topic a sample message `key` travels on under namespace `prefix`."""
    return f"{prefix.rstrip('/')}/{key}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prefix", required=True, help="topic namespace, e.g. /test_interfaces_123")
    parser.add_argument("--timeout", type=float, default=20.0, help="s to wait for each subscriber")
    args = parser.parse_args(argv)

    rclpy.init()
    node = rclpy.create_node(NODE_NAME)
    try:
        messages = sample_messages()
        qos = dds_helpers.reliable_qos()
        publishers = {
            key: node.create_publisher(MESSAGE_TYPES[key], topic_name(args.prefix, key), qos)
            for key in messages
        }
        for publisher in publishers.values():
            dds_helpers.wait_for_subscribers(publisher, args.timeout)
        for key, publisher in publishers.items():
            publisher.publish(messages[key])
        print("published", flush=True)
        rclpy.spin(node)  # keep the writers alive (reliable resends) until SIGINT
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except TimeoutError as exc:
        print(f"{NODE_NAME}: {exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
