"""Bags of the twin: round trip (rosbags and, independently, mcap + mcap_ros2), schemas, metadata, split."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import synthetic_blocks as sb
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from roadheader_twin import topics
from roadheader_twin.core.blocks import LoadBlock, SensorBlock, StateBlock
from roadheader_twin.errors import BagError
from roadheader_twin.io.bag.blocks import write_blocks_bag
from roadheader_twin.io.bag.reader import (
    bag_info,
    concat_blocks,
    read_bag,
    read_bag_raw,
    read_load_blocks,
    read_sensor_blocks,
    read_state_blocks,
)
from roadheader_twin.io.bag.topics import RELIABLE_QOS, SENSOR_DATA_QOS
from roadheader_twin.io.bag.writer import BagWriter
from roadheader_twin.io.wire.messages import cutting_load_fields, to_rosbags
from roadheader_twin.io.wire.typestore import twin_typestore

Run = tuple[list[LoadBlock], list[StateBlock], list[SensorBlock]]


@pytest.fixture(scope="module")
def run() -> Run:
    return sb.run_blocks(0.5, seed=7)


@pytest.fixture(scope="module")
def bag(run: Run, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bags") / "run"
    write_blocks_bag(out, *run, imu_rate_hz=50.0)
    return out


def _assert_blocks_equal(a: Any, b: Any) -> None:
    assert type(a) is type(b)
    for name, value in vars(a).items():
        other = getattr(b, name)
        if isinstance(value, np.ndarray):
            assert value.dtype == other.dtype and value.shape == other.shape, name
            assert value.tobytes() == other.tobytes(), name  # bit-equal
        else:
            assert value == other, name


def test_round_trip_rosbags_bit_equal(run: Run, bag: Path) -> None:
    loads, states, sensors = run
    _assert_blocks_equal(read_load_blocks(bag), concat_blocks(loads))
    _assert_blocks_equal(read_state_blocks(bag), concat_blocks(states))
    _assert_blocks_equal(read_sensor_blocks(bag), concat_blocks(sensors))


def test_round_trip_mcap_ros2_independent(run: Run, bag: Path) -> None:
    """Decoding with mcap + mcap_ros2 (not rosbags) gives the same float64 bits."""
    files = sorted(bag.glob("*.mcap"))
    data: dict[str, list[Any]] = {}
    for f in files:
        with f.open("rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            for _schema, channel, _message, decoded in reader.iter_decoded_messages():
                data.setdefault(channel.topic, []).append(decoded)
    sensors = data[topics.ACCELERATION]
    got = np.concatenate([np.asarray(m.data, dtype=np.float64).reshape(7, -1) for m in sensors], axis=1)
    assert got.tobytes() == concat_blocks(run[2]).data.tobytes()
    assert sensors[0].channels[0].name == "head.ax"
    q = np.concatenate([np.asarray(m.q, dtype=np.float64) for m in data[topics.ROTOR_STATE]])
    assert q.tobytes() == concat_blocks(run[1]).q.reshape(-1).tobytes()
    ra = np.concatenate([np.asarray(m.ra, dtype=np.float64) for m in data[topics.CUTTING_LOAD]])
    assert ra.tobytes() == concat_blocks(run[0]).ra.tobytes()


def test_schemas_embed_nested_definitions(bag: Path) -> None:
    with next(bag.glob("*.mcap")).open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    schemas = {s.name: s for s in summary.schemas.values()}
    accel = schemas[topics.ACCELERATION_TYPE]
    assert accel.encoding == "ros2msg"
    text = accel.data.decode()
    assert "MSG: roadheader_twin_msgs/ChannelInfo" in text and "float64 noise_density" in text
    assert "MSG: std_msgs/Header" in text and "MSG: builtin_interfaces/Time" in text
    assert "MSG: geometry_msgs/Vector3" in schemas[topics.IMU_TYPE].data.decode()
    chunk_compression = {c.compression for c in summary.chunk_indexes}
    assert chunk_compression == {"zstd"}
    channels = {c.topic: c for c in summary.channels.values()}
    assert "best_effort" in channels[topics.ACCELERATION].metadata["offered_qos_profiles"]


def test_metadata_yaml_topics_qos_counts_hashes(run: Run, bag: Path) -> None:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    by_name = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert by_name[topics.ACCELERATION]["message_count"] == len(run[2])
    assert by_name[topics.CUTTING_LOAD]["message_count"] == len(run[0])
    assert by_name[topics.ROTOR_STATE]["message_count"] == len(run[1])
    for name in (topics.ACCELERATION, topics.CUTTING_LOAD_WRENCH, topics.imu_topic("head")):
        assert by_name[name]["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "best_effort"
    for name in (topics.CUTTING_LOAD, topics.ROTOR_STATE):
        assert by_name[name]["topic_metadata"]["offered_qos_profiles"][0]["reliability"] == "reliable"
    store = twin_typestore()
    for name, t in by_name.items():
        assert t["topic_metadata"]["type_description_hash"] == store.hash_rihs01(
            t["topic_metadata"]["type"]
        ), name
    assert info["message_count"] == sum(t["message_count"] for t in by_name.values())
    assert sorted(by_name) == sorted(
        [
            topics.CLOCK,
            topics.CUTTING_LOAD,
            topics.CUTTING_LOAD_WRENCH,
            topics.ROTOR_STATE,
            topics.ACCELERATION,
        ]
        + [topics.imu_topic(p) for p in ("head", "spindle2", "spindle1")]
    )


def test_bag_info_and_time_order(run: Run, bag: Path) -> None:
    info = bag_info(bag)
    assert info.topic(topics.ROTOR_STATE).qos == (RELIABLE_QOS,)
    assert info.topic(topics.ACCELERATION).qos == (SENSOR_DATA_QOS,)
    assert info.topic(topics.CLOCK).count == 50  # 0.5 s at 100 Hz
    assert info.topic(topics.imu_topic("head")).count == 25  # 50 Hz (every 41st sample of 2048 Hz)
    assert info.duration_s == pytest.approx(0.49, abs=0.02) and info.size_bytes > 0
    stamps = [m.t_ns for m in read_bag_raw(bag)]
    assert stamps == sorted(stamps) and len(stamps) == info.message_count
    first = next(read_bag(bag, [topics.CLOCK]))
    assert first[0] == topics.CLOCK and first[1] == 0


def test_split_by_size_reads_as_one(run: Run, tmp_path: Path) -> None:
    out = tmp_path / "split"
    write_blocks_bag(out, *run, split_size=256 * 1024, chunk_size=64 * 1024)
    files = sorted(out.glob("*.mcap"))
    assert len(files) >= 3
    info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == [f"split_{i}.mcap" for i in range(len(files))]
    assert [f["path"] for f in info["files"]] == info["relative_file_paths"]
    assert sum(f["message_count"] for f in info["files"]) == info["message_count"]
    _assert_blocks_equal(read_sensor_blocks(out), concat_blocks(run[2]))
    _assert_blocks_equal(read_state_blocks(out), concat_blocks(run[1]))
    stamps = [m.t_ns for m in read_bag_raw(out)]
    assert stamps == sorted(stamps) and len(stamps) == bag_info(out).message_count


def test_split_by_duration(run: Run, tmp_path: Path) -> None:
    out = tmp_path / "dur"
    write_blocks_bag(out, *run, split_duration_s=0.2)
    assert len(list(out.glob("*.mcap"))) == 3  # 0-0.2, 0.2-0.4, 0.4-0.5 s
    _assert_blocks_equal(read_load_blocks(out), concat_blocks(run[0]))


def test_incremental_writer_fields_objects_raw(tmp_path: Path) -> None:
    store = twin_typestore()
    block = sb.load_block(0, 10, np.random.default_rng(0))
    with BagWriter(tmp_path / "inc", compression="none") as w:
        w.write(topics.CUTTING_LOAD, 0, cutting_load_fields(block))  # fields
        msg = to_rosbags(store, topics.CUTTING_LOAD_TYPE, cutting_load_fields(block))
        w.write(topics.CUTTING_LOAD, 1, msg)  # rosbags object
        w.write_raw(topics.CUTTING_LOAD, 2, store.serialize_cdr(msg, topics.CUTTING_LOAD_TYPE))  # CDR bytes
        w.add_topic("/other/string", "std_msgs/msg/String", [RELIABLE_QOS])
        w.write("/other/string", 3, {"data": "hello"})
        with pytest.raises(BagError, match="not one of the twin's"):
            w.write("/unknown", 4, {})
    got = list(read_bag(tmp_path / "inc"))
    assert [t for _, t, _ in got] == [0, 1, 2, 3]
    assert got[3][2].data == "hello"
    assert all(np.array_equal(g[2].ra, block.ra) for g in got[:3])


def test_writer_refuses_existing_dir(tmp_path: Path) -> None:
    with pytest.raises(BagError, match="exists already"):
        BagWriter(tmp_path).open()
