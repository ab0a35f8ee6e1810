"""write_blocks_bag: a whole simulation's blocks -> a bag with the live twin's topics and types.

Topics (topics.py, QoS in bag_topics.py): CuttingLoad blocks and their WrenchStamped mirror, RotorState
blocks, AccelerationBlock blocks and one Imu mirror per measurement point, /clock. Every message is logged
at its sim-time stamp (block messages at their first sample), so the recorded /clock (or `ros2 bag play
--clock`) replays the run on the sim-time axis; messages are written in time order across topics.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from roadheader_twin import topics
from roadheader_twin.core.blocks import LoadBlock, SensorBlock, StateBlock
from roadheader_twin.io.bag.metadata import CONFIG_KEY
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.io.wire.messages import (
    Fields,
    acceleration_block_fields,
    block_time_ns,
    clock_fields,
    cutting_load_fields,
    imu_fields,
    rotor_state_fields,
    time_ns,
    wrench_fields,
)

Item = tuple[int, str, Fields]  # (t_ns, topic, fields)


def _load_items(blocks: Sequence[LoadBlock], wrench_rate_hz: float) -> Iterator[Item]:
    for b in blocks:
        yield block_time_ns(b), topics.CUTTING_LOAD, cutting_load_fields(b)
        for t_ns, fields in wrench_fields(b, wrench_rate_hz):
            yield t_ns, topics.CUTTING_LOAD_WRENCH, fields


def _state_items(blocks: Sequence[StateBlock]) -> Iterator[Item]:
    for b in blocks:
        yield block_time_ns(b), topics.ROTOR_STATE, rotor_state_fields(b)


def _sensor_items(blocks: Sequence[SensorBlock], imu_rate_hz: float) -> Iterator[Item]:
    for b in blocks:
        yield block_time_ns(b), topics.ACCELERATION, acceleration_block_fields(b)
        for point, t_ns, fields in imu_fields(b, imu_rate_hz):
            yield t_ns, topics.imu_topic(point), fields


def _end_ns(load: Sequence[LoadBlock], state: Sequence[StateBlock], sensor: Sequence[SensorBlock]) -> int:
    """Time of the last sample of the run in ns."""
    ends = [time_ns((b.first_index + len(b) - 1) * b.period) for b in load]
    ends += [time_ns((b.first_index + len(b) - 1) * b.period) for b in state]
    ends += [time_ns((b.first_index + len(b) - 1) / b.sample_rate) for b in sensor]
    return max(ends, default=0)


def _clock_items(start_ns: int, end_ns: int, rate_hz: float) -> Iterator[Item]:
    if rate_hz <= 0.0:
        return
    step_ns = round(1e9 / rate_hz)
    first = -(-start_ns // step_ns) * step_ns  # first multiple of the period at or after the start
    for t_ns in range(first, end_ns + 1, step_ns):
        yield t_ns, topics.CLOCK, clock_fields(t_ns)


def twin_messages(
    load_blocks: Sequence[LoadBlock],
    state_blocks: Sequence[StateBlock],
    sensor_blocks: Sequence[SensorBlock],
    *,
    imu_rate_hz: float = 50.0,
    wrench_rate_hz: float = 50.0,
    clock_rate_hz: float = 100.0,
) -> Iterator[Item]:
    """Every message of a run, (t_ns, topic, fields), in time order (stable across topics at equal times)."""
    firsts = [blocks[0] for blocks in (load_blocks, state_blocks, sensor_blocks) if blocks]
    start_ns = min((block_time_ns(b) for b in firsts), default=0)
    end_ns = _end_ns(load_blocks, state_blocks, sensor_blocks)
    streams = (
        _clock_items(start_ns, end_ns, clock_rate_hz),
        _load_items(load_blocks, wrench_rate_hz),
        _state_items(state_blocks),
        _sensor_items(sensor_blocks, imu_rate_hz),
    )
    return heapq.merge(*streams, key=lambda item: item[0])


def write_blocks_bag(
    out_dir: Path | str,
    load_blocks: Sequence[LoadBlock],
    state_blocks: Sequence[StateBlock],
    sensor_blocks: Sequence[SensorBlock],
    *,
    imu_rate_hz: float = 50.0,
    wrench_rate_hz: float = 50.0,
    clock_rate_hz: float = 100.0,
    config: Mapping[str, Any] | None = None,
    **writer_options: Any,
) -> int:
    """Write a run's blocks to the new bag directory `out_dir`; returns the number of messages written.

    Mirror / clock rates in Hz (imu and wrench mirrors pick every round(rate_in / rate)-th sample; 0 for no
    /clock). config: the run's resolved configuration (TwinConfig.to_dict()), stored as YAML text in the
    bag's custom_data[CONFIG_KEY] so the bag alone says which condition it is (speed, modes, ...).
    `writer_options` go to BagWriter (compression, zstd_level, chunk_size, split_size, ...).
    """
    if config is not None:
        custom = dict(writer_options.pop("custom_data", None) or {})
        custom[CONFIG_KEY] = yaml.safe_dump(dict(config), sort_keys=False)
        writer_options["custom_data"] = custom
    items = twin_messages(
        load_blocks,
        state_blocks,
        sensor_blocks,
        imu_rate_hz=imu_rate_hz,
        wrench_rate_hz=wrench_rate_hz,
        clock_rate_hz=clock_rate_hz,
    )
    with BagWriter(out_dir, **writer_options) as writer:
        for t_ns, topic, fields in items:
            writer.write(topic, t_ns, fields)
        return writer.message_count
