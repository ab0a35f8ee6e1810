"""An LMS recording (UFF 58/58b, Test.Lab .mat, CSV) as the machine's accelerometer blocks (S-T6).

`recording_blocks(path, mapping, block_samples)` reads the file (io.lms.reader), keeps the mapped channels
(`--map TWIN=MEASURED` as in `compare`: the measured channel MEASURED is played under the twin's channel
name TWIN, with its point and direction, so that the monitor and the side-by-side views pair them; without a
map every time channel is played under its own name), and cuts them into SensorBlocks of `block_samples`
samples. The blocks keep the file's start time: block k starts at sample index round(start_time x fs) + k x
block_samples, so its stamp is start_time + k x block_samples / fs (s). The channels of one block must share
sample rate, start and length: a file whose channels do not is refused (DataFormatError), as is a --map
naming a channel the file does not hold (ArgumentError). The last block may be shorter.
SensorChannelInfo of a measured channel: sensitivity 0 and noise_density 0 (not known from the file),
cutoff_hz = fs / 2.56 (the SCADAS anti-alias ratio).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.core.channels import Channel
from roadheader_twin.errors import ArgumentError
from roadheader_twin.io.lms.common import fail, point_direction_from_name
from roadheader_twin.io.lms.reader import read_channels

SCADAS_ALIAS_RATIO = 2.56  # fs / anti-alias corner of an LMS SCADAS front end
BLOCK_SAMPLES = 128  # as the virtual accelerometer's AccelerationBlock


@dataclass(frozen=True)
class Recording:
    """The blocks to play and what they hold."""

    path: Path
    blocks: list[SensorBlock]
    sample_rate: float
    start_time: float  # s
    duration: float  # s
    names: tuple[str, ...]


def select_channels(path: Path, channels: list[Channel], mapping: Mapping[str, str]) -> list[Channel]:
    """The mapped channels renamed to their twin names (all channels without a map)."""
    if not mapping:
        return channels
    by_name = {c.name: c for c in channels}
    chosen = []
    for twin, measured in mapping.items():
        if measured not in by_name:
            raise ArgumentError(f"--map {twin}={measured}: {path} has no channel {measured!r} "
                                f"({', '.join(by_name)})")
        point, direction = point_direction_from_name(twin)
        source = by_name[measured]
        chosen.append(Channel(twin, point or source.point, direction or source.direction, source.unit,
                              source.sample_rate, source.start_time, source.data))
    return chosen


def recording_blocks(path: Path, mapping: Mapping[str, str] | None = None,
                     block_samples: int = BLOCK_SAMPLES) -> Recording:
    """Read, select and cut a recording (module text)."""
    channels = select_channels(path, read_channels(path), mapping or {})
    first = channels[0]
    for c in channels[1:]:
        same = (c.sample_rate == first.sample_rate and c.start_time == first.start_time
                and len(c.data) == len(first.data))
        if not same:
            raise fail(path, f"channels {first.name} ({first.sample_rate:g} Hz, {len(first.data)} samples from "
                             f"{first.start_time:g} s) and {c.name} ({c.sample_rate:g} Hz, {len(c.data)} samples "
                             f"from {c.start_time:g} s) differ: one block needs one time base (--map a subset)")
    fs = first.sample_rate
    infos = tuple(SensorChannelInfo(c.name, c.point, c.direction, c.unit, 0.0, 0.0, fs / SCADAS_ALIAS_RATIO)
                  for c in channels)
    data = np.vstack([np.asarray(c.data, dtype=np.float64) for c in channels])
    start_index = round(first.start_time * fs)
    if start_index < 0:
        raise fail(path, f"start time {first.start_time:g} s is negative: a block index cannot be")
    blocks = [
        SensorBlock(start_index + k, fs, infos, np.ascontiguousarray(data[:, k : k + block_samples]))
        for k in range(0, data.shape[1], block_samples)
    ]
    return Recording(path, blocks, fs, start_index / fs, data.shape[1] / fs, tuple(c.name for c in channels))
