"""commands.sources.load_twin_channels: a simulate folder, its bag, a folder with bag/, the sample bag, bad paths.

The simulate -> bag -> read back round trip on a real (short) run: the channels read from the bag with
rosbags equal the ones from timeseries.npz bit for bit, and mcap + mcap_ros2 decode the same RotorState.
(The block-level round trip on synthetic data is test_bag.py.)
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from roadheader_twin import topics
from roadheader_twin.commands.sources import load_twin_channels
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.errors import BagError, ConfigError, DataFormatError
from roadheader_twin.io.bag.blocks import write_blocks_bag
from roadheader_twin.io.bag.reader import read_sensor_blocks

FP6_CHANNELS = sensor_channels(load_config("fp6"))  # the configuration's channels, head.ax first


@pytest.fixture(scope="module")
def sim_dir(short_run: Path) -> Path:
    return short_run


def _same(a: Any, b: Any) -> None:
    assert [(c.name, c.point, c.direction, c.unit, c.sample_rate, c.start_time) for c in a] == [
        (c.name, c.point, c.direction, c.unit, c.sample_rate, c.start_time) for c in b
    ]
    for x, y in zip(a, b, strict=True):
        assert x.data.tobytes() == y.data.tobytes(), x.name


def test_simulate_folder_bag_and_parent_agree_bit_for_bit(sim_dir: Path, tmp_path: Path) -> None:
    channels, states, cond = load_twin_channels(sim_dir)
    assert [c.name for c in channels] == [c.name for c in FP6_CHANNELS]
    assert channels[0].sample_rate == pytest.approx(1e4) and channels[0].start_time == pytest.approx(0.5)
    assert sorted(states) == ["head.vx", "head.vy", "head.x", "head.y"]
    assert cond.speed_rpm == 55.0 and cond.name == "fp6" and cond.seed == 3 and cond.mesh_teeth == 49
    assert [b.n_rollers for b in cond.bearings] == [24, 31]  # A-B1, from the run's configuration
    assert [m.dof for m in cond.modes][:2] == ["xh", "yh"]

    from_bag, bag_states, bag_cond = load_twin_channels(sim_dir / "bag")  # RotorState via rosbags
    _same(channels, from_bag)
    _same(list(states.values()), list(bag_states.values()))
    assert bag_cond.config_source.endswith("custom_data")  # simulate stores its config in the bag
    assert bag_cond.modes == cond.modes and bag_cond.bearings == cond.bearings

    only_bag = tmp_path / "copied"
    shutil.copytree(sim_dir / "bag", only_bag / "bag")  # a folder with bag/ (like `up --record DIR`)
    _same(channels, load_twin_channels(only_bag)[0])


def test_mcap_ros2_decodes_the_same_rotor_states(sim_dir: Path) -> None:
    channels, _, _ = load_twin_channels(sim_dir)
    qdd = []
    with next((sim_dir / "bag").glob("*.mcap")).open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _s, _c, _m, msg in reader.iter_decoded_messages(topics=[topics.ROTOR_STATE]):
            qdd.append(np.asarray(msg.qdd, dtype=np.float64).reshape(-1, 9))
    head_ax = np.concatenate(qdd)[:, FP6_CHANNELS[0].dofs[0]]
    assert head_ax[-len(channels[0].data):].tobytes() == channels[0].data.tobytes()


def test_sample_bag_gives_the_accelerometer_channels(sample_bag: Path) -> None:
    channels, states, cond = load_twin_channels(sample_bag)
    assert [c.name for c in channels] == [c.name for c in FP6_CHANNELS]
    assert channels[0].sample_rate == 2048.0 and channels[0].start_time == 0.5  # warm-up dropped
    assert channels[0].duration == pytest.approx(4.0, abs=1e-3)
    assert states == {}  # no RotorState in the sample
    assert cond.speed_rpm == 55.0 and cond.config_source.endswith("custom_data")
    block = read_sensor_blocks(sample_bag)
    assert channels[3].data.tobytes() == block.data[3, 1024:].tobytes()


def test_bag_without_config_is_default_fp6(tmp_path: Path, sample_bag: Path) -> None:
    block = read_sensor_blocks(sample_bag)
    write_blocks_bag(tmp_path / "bare", [], [], [block], clock_rate_hz=0.0)
    _, _, cond = load_twin_channels(tmp_path / "bare")
    assert cond.name == "fp6" and cond.config_source.startswith("default")


def test_bad_sources(tmp_path: Path) -> None:
    with pytest.raises(DataFormatError, match="not found"):
        load_twin_channels(tmp_path / "nothing")
    with pytest.raises(DataFormatError, match="not a simulate output folder"):
        load_twin_channels(tmp_path)
    (tmp_path / "x_0.mcap").write_bytes(b"junk")
    with pytest.raises(BagError, match=r"metadata\.yaml: missing"):
        load_twin_channels(tmp_path)


def test_a_lost_acceleration_block_keeps_the_longest_stretch(tmp_path: Path, sample_bag: Path) -> None:
    """A paced recording can lose a best-effort AccelerationBlock: the longest gap-free stretch is analysed."""
    from dataclasses import replace

    whole = read_sensor_blocks(sample_bag)
    size = 128
    blocks = [
        replace(whole, first_index=whole.first_index + k, data=whole.data[:, k:k + size].copy())
        for k in range(0, len(whole) - size + 1, size)
    ]
    del blocks[10]  # lost at 10 x 128 / 2048 = 0.625 s: the stretch after it is the longer one
    write_blocks_bag(tmp_path / "lossy", [], [], blocks, clock_rate_hz=0.0)
    with pytest.raises(BagError, match="not contiguous"):
        read_sensor_blocks(tmp_path / "lossy")
    channels, _, cond = load_twin_channels(tmp_path / "lossy")
    first = blocks[10].first_index
    assert channels[0].start_time == pytest.approx(first / 2048.0)
    assert len(channels[0].data) == sum(len(b) for b in blocks[10:])
    assert channels[0].data.tobytes() == whole.data[0, first:first + len(channels[0].data)].tobytes()
    assert len(cond.notes) == 1 and "1 gap(s)" in cond.notes[0]


def _copy_run(sim_dir: Path, tmp_path: Path) -> Path:
    run_dir = tmp_path / "run"
    shutil.copytree(sim_dir, run_dir, ignore=shutil.ignore_patterns("bag"))
    return run_dir


def _damage_truncated(run_dir: Path) -> None:
    npz = run_dir / "timeseries.npz"
    npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])


def _damage_flipped(run_dir: Path) -> None:
    npz = run_dir / "timeseries.npz"
    data = bytearray(npz.read_bytes())
    data[len(data) // 3 : len(data) // 3 + 64] = bytes(64)  # inside the q array: its CRC no longer holds
    npz.write_bytes(bytes(data))


def _damage_missing_key(run_dir: Path) -> None:
    with np.load(run_dir / "timeseries.npz") as data:
        arrays = {k: data[k] for k in data.files if k != "qdd"}
    np.savez(run_dir / "timeseries.npz", **arrays)


def _damage_wrong_shape(run_dir: Path) -> None:
    with np.load(run_dir / "timeseries.npz") as data:
        arrays = {k: data[k] for k in data.files}
    arrays["q"] = arrays["q"][:, :4]
    np.savez(run_dir / "timeseries.npz", **arrays)


@pytest.mark.parametrize(
    ("damage", "file", "text"),
    [
        (_damage_truncated, "timeseries.npz", "damaged"),
        (_damage_flipped, "timeseries.npz", "damaged"),
        (_damage_missing_key, "timeseries.npz", "missing array(s) qdd"),
        (_damage_wrong_shape, "timeseries.npz", "q has shape"),
        (lambda d: (d / "summary.json").write_text('{"seed": 3, '), "summary.json", "not readable JSON"),
        (lambda d: (d / "summary.json").write_text("[1, 2]"), "summary.json", "expected a JSON object"),
        (lambda d: (d / "config.yaml").write_bytes(b"rotor:\n  m1: \xff\xfe\n"), "config.yaml", "not UTF-8"),
        (lambda d: (d / "config.yaml").write_text("rotor: [1, 2\n"), "config.yaml", "is not valid YAML"),
    ],
)
def test_a_damaged_simulate_folder_is_one_data_error(
    sim_dir: Path, tmp_path: Path, damage: Any, file: str, text: str
) -> None:
    run_dir = _copy_run(sim_dir, tmp_path)
    damage(run_dir)
    with pytest.raises((DataFormatError, ConfigError)) as caught:
        load_twin_channels(run_dir)
    message = str(caught.value)
    assert str(run_dir / file) in message and text in message and "\n" not in message


def test_a_bag_with_a_damaged_stored_configuration_names_the_bag(sim_dir: Path, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    shutil.copytree(sim_dir / "bag", bag)
    meta = bag / "metadata.yaml"
    text = meta.read_text()
    start = text.index("roadheader_twin.config:")
    meta.write_text(text[:start] + "roadheader_twin.config: 'a: &a [*a'\n" + _after_custom_data(text, start))
    with pytest.raises(BagError, match=r"stored configuration: .*custom_data roadheader_twin\.config"):
        load_twin_channels(bag)


def _after_custom_data(text: str, start: int) -> str:
    """The metadata.yaml text after the custom_data config entry (the next line less indented than its value)."""
    lines = text[start:].splitlines(keepends=True)
    indent = len(lines[0]) - len(lines[0].lstrip())
    rest = [i for i, line in enumerate(lines[1:], 1) if line.strip() and len(line) - len(line.lstrip()) <= indent]
    return "".join(lines[rest[0]:]) if rest else ""
