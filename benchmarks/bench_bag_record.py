"""Recording throughput of the twin's bags: AccelerationBlock blocks vs one Imu message per sample.

usage: .venv/bin/python benchmarks/bench_bag_record.py [--seconds 60] [--dir /tmp] [--repeat 3]

Cases (random normal samples, the worst case for zstd): AccelerationBlock of 7 channels x 128 samples at
2048 Hz, written from block fields (conversion + CDR + MCAP), or as pre-serialized CDR (storage alone), with
zstd (level 1) or no compression; and sensor_msgs/Imu, one message per sample instant and point (3 points,
2 axes each), from fields. samples/s counts channel samples (block: 7 x 128 per message; Imu: 2 per message);
MB/s is CDR payload per s of wall time; file MB is the bag's size. Best of --repeat runs.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "io"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import synthetic_blocks as sb

from roadheader_twin import topics
from roadheader_twin.core.blocks import SensorBlock
from roadheader_twin.io.bag.writer import BagWriter, Compression
from roadheader_twin.io.wire.messages import acceleration_block_fields, block_time_ns, imu_fields, to_rosbags
from roadheader_twin.io.wire.typestore import twin_typestore

BLOCK = 128
ACC = topics.ACCELERATION_TYPE


def _timed(
    out: Path, compression: Compression, body: Callable[[BagWriter], tuple[int, int, int]]
) -> tuple[float, int, int, int, int]:
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    with BagWriter(out, compression=compression) as writer:
        messages, samples, payload = body(writer)
    elapsed = time.perf_counter() - start
    size = sum(p.stat().st_size for p in out.glob("*.mcap"))
    return elapsed, messages, samples, payload, size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="sim time of sensor data per case (s)")
    parser.add_argument("--imu-seconds", type=float, default=5.0, help="sim time for the per-sample Imu case")
    parser.add_argument("--dir", type=Path, default=Path(tempfile.gettempdir()))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    rng = np.random.default_rng(0)
    n_blocks = round(args.seconds * sb.SENSOR_RATE / BLOCK)
    blocks = [sb.sensor_block(i * BLOCK, BLOCK, rng) for i in range(n_blocks)]
    store = twin_typestore()

    def cdr(b: SensorBlock) -> memoryview:
        return store.serialize_cdr(
            to_rosbags(store, topics.ACCELERATION_TYPE, acceleration_block_fields(b)), ACC
        )

    raw = [(block_time_ns(b), cdr(b)) for b in blocks]
    imu_block = sb.sensor_block(0, round(args.imu_seconds * sb.SENSOR_RATE), rng)
    imu_items = [(topics.imu_topic(p), t, f) for p, t, f in imu_fields(imu_block, sb.SENSOR_RATE)]
    imu_payload = sum(
        len(store.serialize_cdr(to_rosbags(store, topics.IMU_TYPE, f), topics.IMU_TYPE))
        for *_, f in imu_items
    )

    def from_fields(w: BagWriter) -> tuple[int, int, int]:
        for b in blocks:
            w.write(topics.ACCELERATION, block_time_ns(b), acceleration_block_fields(b))
        return len(blocks), len(blocks) * 7 * BLOCK, sum(len(d) for _, d in raw)

    def pre_serialized(w: BagWriter) -> tuple[int, int, int]:
        for t_ns, data in raw:
            w.write_raw(topics.ACCELERATION, t_ns, data)
        return len(raw), len(raw) * 7 * BLOCK, sum(len(d) for _, d in raw)

    def imu_per_sample(w: BagWriter) -> tuple[int, int, int]:
        for topic, t_ns, fields in imu_items:
            w.write(topic, t_ns, fields)
        return len(imu_items), 2 * len(imu_items), imu_payload

    cases: list[tuple[str, Compression, Callable[[BagWriter], tuple[int, int, int]]]] = [
        ("AccelerationBlock 7x128, from fields", "zstd", from_fields),
        ("AccelerationBlock 7x128, from fields", "none", from_fields),
        ("AccelerationBlock 7x128, pre-serialized", "zstd", pre_serialized),
        ("AccelerationBlock 7x128, pre-serialized", "none", pre_serialized),
        ("Imu per sample (3 points), from fields", "zstd", imu_per_sample),
    ]
    head = ("case", "compr", "msgs", "msg/s", "Msamples/s", "MB/s", "file MB")
    print("{:44s} {:5s} {:>7s} {:>10s} {:>11s} {:>8s} {:>8s}".format(*head))
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        for name, compression, body in cases:
            best = min(
                (_timed(Path(tmp) / "bench", compression, body) for _ in range(args.repeat)),
                key=lambda r: r[0],
            )
            elapsed, messages, samples, payload, size = best
            rates = (messages / elapsed, samples / elapsed / 1e6, payload / elapsed / 1e6, size / 1e6)
            print(f"{name:44s} {compression:5s} {messages:7d} {rates[0]:10.0f} {rates[1]:11.2f}", end="")
            print(f" {rates[2]:8.1f} {rates[3]:8.2f}")


if __name__ == "__main__":
    main()
