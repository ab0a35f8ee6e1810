"""The twin's channels from wherever a run was written: a simulate folder, a bag, or a folder with bag/.

`load_twin_channels(path) -> TwinRun(channels, states, condition)`, ready for `analysis.compare.run_compare`
and `io.lms.uff.write_uff`:

* a `roadheader-twin simulate` folder (timeseries.npz): the 7 acceleration channels at the rotor's output
  rate (10 kHz) and the head's displacement / velocity, warm-up removed (records.acceleration_channels,
  records.motion_channels);
* a bag directory (metadata.yaml): from RotorState if it was recorded (the same channels as above), else
  from AccelerationBlock (the virtual accelerometer's channels at its 2048 Hz); state channels only with
  RotorState; samples before the configured warm-up are dropped;
* a folder holding bag/ (`roadheader-twin up --record DIR`, or a simulate folder whose npz is gone).

The condition comes from the run's resolved configuration: a simulate folder's config.yaml (and
summary.json), a bag's custom_data["roadheader_twin.config"] (written by simulate and by the recorder's
config_file), or a config.yaml next to the bag (DIR/config.yaml, DIR/logs/config.yaml); it becomes an
analysis.condition.RunCondition (speed, mesh teeth, bearings, modes, warm-up, where it came from), so the
report labels peaks at the run's own lines. A bag without any configuration is analysed as the default fp6.
A damaged folder (truncated npz, missing array, bad summary.json or config.yaml) is one DataFormatError; so is
a run that is no record to analyse (`check_record`): a simulate folder whose summary.json says the run diverged,
channels holding NaN or inf, or fewer than MIN_ANALYSED_SAMPLES (64) samples after the warm-up.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from roadheader_twin import output
from roadheader_twin import topics as twin_topics
from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.checks import MIN_ANALYSED_SAMPLES, probe
from roadheader_twin.core.blocks import SensorBlock, StateBlock
from roadheader_twin.core.channels import Channel
from roadheader_twin.core.channels import sensor_channels as configured_channels
from roadheader_twin.core.config import TwinConfig, config_from_file, config_from_text, load_config
from roadheader_twin.core.dofs import dofs_of
from roadheader_twin.core.records import acceleration_channels, motion_channels
from roadheader_twin.errors import BagError, ConfigError, DataFormatError
from roadheader_twin.io.bag.metadata import CONFIG_KEY, METADATA_FILE, read_metadata
from roadheader_twin.io.bag.reader import bag_info, count_gaps, read_sensor_blocks, read_state_blocks
from roadheader_twin.io.wire.messages import sensor_block_from_msg

DEFAULT_CONDITION = "fp6"
TIMESERIES_KEYS = ("t", "q", "qd", "qdd", "bearing_force", "head_load", "newton_iterations", "warmup_s")


class TwinRun(NamedTuple):
    """What a comparison reads from a run: acceleration channels, state channels ({"head.x": ...}), condition."""

    channels: list[Channel]
    states: dict[str, Channel]
    condition: RunCondition


def _condition(config: TwinConfig, source: Path, config_source: str) -> RunCondition:
    return RunCondition.from_config(config, twin_source=str(source), config_source=config_source)


def _summary(run_dir: Path) -> dict[str, Any]:
    path = run_dir / output.SUMMARY
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise DataFormatError(path, f"not readable JSON ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise DataFormatError(path, f"expected a JSON object, got {type(data).__name__}")
    return data


def _timeseries(run_dir: Path, n_dof: int) -> tuple[StateBlock, float]:
    """The rotor states (n_dof DOFs: 9, or 11 with the shell) and the warm-up of timeseries.npz; any defect is
    one DataFormatError."""
    path = run_dir / output.TIMESERIES
    try:
        arrays = output.load_timeseries(run_dir)
        missing = [key for key in TIMESERIES_KEYS if key not in arrays]
        if missing:
            raise DataFormatError(path, f"missing array(s) {', '.join(missing)}")
        state = output.state_from_timeseries(arrays)
        warmup = float(arrays["warmup_s"])
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, TypeError, IndexError) as exc:
        raise DataFormatError(path, f"damaged ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
                              ) from None
    if state.q.ndim != 2 or state.q.shape[1] != n_dof:
        raise DataFormatError(path, f"q has shape {state.q.shape}, expected (n, {n_dof}) for its configuration")
    return state, warmup


def check_record(channels: list[Channel], where: Path) -> None:
    """What a comparison or an export reads is a record: at least MIN_ANALYSED_SAMPLES finite samples per
    channel after the warm-up (an emptied, cut or NaN-filled file is not)."""
    n = min((len(c.data) for c in channels), default=0)
    if n < MIN_ANALYSED_SAMPLES:
        raise DataFormatError(where, f"{n} sample(s) after the warm-up, at least {MIN_ANALYSED_SAMPLES} needed for "
                                     f"statistics and spectra")
    for channel in channels:
        bad = int(np.count_nonzero(~np.isfinite(channel.data)))
        if bad:
            raise DataFormatError(where, f"channel {channel.name}: {bad} of {len(channel.data)} samples are NaN or "
                                         "infinite")


def _simulate_folder(run_dir: Path) -> TwinRun:
    config_path = run_dir / output.CONFIG
    if config_path.is_file():
        config, config_source = config_from_file(config_path), str(config_path)
    else:
        config, config_source = load_config(DEFAULT_CONDITION), f"default {DEFAULT_CONDITION} (no {output.CONFIG})"
    summary = _summary(run_dir)
    diverged = summary.get("diverged")
    if diverged:  # its record ends in the blow-up: statistics and spectra of it would describe the failure
        raise DataFormatError(run_dir / output.SUMMARY, f"the run diverged ({diverged}): not a record to compare "
                                                        "or export; run it again with a configuration that holds")
    state, warmup = _timeseries(run_dir, dofs_of(config).n)
    seed, random_loads = summary.get("seed"), summary.get("random_loads")
    condition = _condition(config, run_dir, config_source).replace(
        warmup_s=warmup,
        seed=seed if isinstance(seed, int) and not isinstance(seed, bool) else None,
        random_loads=random_loads if isinstance(random_loads, bool) else None,
    )
    try:
        channels = acceleration_channels(state, warmup, configured_channels(config))
        motion = motion_channels(state, warmup)
    except (ValueError, IndexError) as exc:
        raise DataFormatError(run_dir / output.TIMESERIES, f"inconsistent arrays ({exc})") from None
    check_record(channels, run_dir / output.TIMESERIES)
    return TwinRun(channels, motion, condition)


def _bag_config(bag_dir: Path) -> tuple[TwinConfig, str]:
    custom = read_metadata(bag_dir).custom_data
    if CONFIG_KEY in custom:
        where = f"{bag_dir}/{METADATA_FILE} custom_data {CONFIG_KEY}"
        try:
            return config_from_text(custom[CONFIG_KEY], where), f"{bag_dir}/{METADATA_FILE} custom_data"
        except ConfigError as err:
            raise BagError(bag_dir, f"stored configuration: {err}") from None
    for sidecar in (bag_dir.parent / output.CONFIG, bag_dir.parent / "logs" / output.CONFIG):
        if sidecar.is_file():
            return config_from_file(sidecar), str(sidecar)
    return load_config(DEFAULT_CONDITION), f"default {DEFAULT_CONDITION} (the bag carries no configuration)"


def sensor_channels(block: SensorBlock, warmup: float) -> list[Channel]:
    """A SensorBlock's channels (name, point, direction, unit from its ChannelInfo), samples from `warmup` s."""
    skip = max(0, int(np.ceil(warmup * block.sample_rate - 1e-9)) - block.first_index)
    start = (block.first_index + skip) / block.sample_rate
    return [
        Channel(c.name, c.point, c.direction, c.unit, block.sample_rate, start, block.data[i, skip:].copy())
        for i, c in enumerate(block.channels)
    ]


def _bag(bag_dir: Path) -> TwinRun:
    names = {t.name for t in bag_info(bag_dir).topics if t.count}
    config, config_source = _bag_config(bag_dir)
    condition = _condition(config, bag_dir, config_source)
    warmup = float(config.integrator.warmup)
    if twin_topics.ROTOR_STATE in names:
        state: StateBlock = read_state_blocks(bag_dir)
        warmup = max(warmup, state.t0)
        channels = acceleration_channels(state, warmup, configured_channels(config))
        states = motion_channels(state, warmup)
    elif twin_topics.ACCELERATION in names:
        block = read_sensor_blocks(bag_dir, longest=True)  # best effort in paced mode: a block may be lost
        gaps = count_gaps(bag_dir, twin_topics.ACCELERATION, sensor_block_from_msg)
        if gaps:
            end = block.t0 + len(block) / block.sample_rate
            condition = condition.replace(notes=(
                f"{gaps} gap(s) in {twin_topics.ACCELERATION}: analysed the longest stretch without one, "
                f"{block.t0:.3f}-{end:.3f} s",
            ))
        warmup = max(warmup, block.t0)
        channels, states = sensor_channels(block, warmup), {}
    else:
        raise BagError(bag_dir, f"neither {twin_topics.ROTOR_STATE} nor {twin_topics.ACCELERATION} was recorded")
    if not channels or len(channels[0].data) < 2:
        raise BagError(bag_dir, f"no samples after the warm-up of {warmup:g} s")
    check_record(channels, bag_dir)
    return TwinRun(channels, states, condition.replace(warmup_s=warmup))


def load_twin_channels(path: Path | str) -> TwinRun:
    """(acceleration channels, state channels {"head.x": ..., "head.vx": ...}, condition) of a run.

    Raises DataFormatError / BagError (one line, exit 2) for anything that is not a readable run."""
    p = Path(path)
    if probe(p, "SRC") is None:
        raise DataFormatError(p, "not found")
    if (p / output.TIMESERIES).is_file():
        return _simulate_folder(p)
    if (p / METADATA_FILE).is_file():
        return _bag(p)
    if (p / output.BAG / METADATA_FILE).is_file():
        return _bag(p / output.BAG)
    if p.is_dir() and any(p.glob("*.mcap")):
        read_metadata(p)  # the reader's own message (missing metadata.yaml: run bag repair)
    raise DataFormatError(p, "not a simulate output folder (timeseries.npz), a bag directory or a folder with bag/")
