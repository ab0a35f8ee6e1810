"""Writing and reading a `simulate` output folder: timeseries.npz, summary.json, config.yaml (and bag/).

timeseries.npz holds the whole run, warm-up included (sim time t from 0):
  t (s), q, qd, qdd (n, 9; 11 with the shell, S-H1) in m, rad and rates (eq 22 order, then x_s, y_s),
  bearing_force (n, 4) in N, head_load (n, 4)
  [Ra, Rb, Rc in N, M in N*m], newton_iterations (n,); load_t, load_ra, load_rb, load_rc, load_m,
  load_engaged, load_z_factor, load_y_factor (float32, A-N4); sensor_t, sensor_data (channels, n),
  sensor_channels (names), and warmup_s.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from roadheader_twin.analysis.stats import array_stats
from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import SimulationResult
from roadheader_twin.errors import DataFormatError

TIMESERIES = "timeseries.npz"
SUMMARY = "summary.json"
CONFIG = "config.yaml"
BAG = "bag"
OUTPUT_FILES = (TIMESERIES, SUMMARY, CONFIG, TIMESERIES + ".tmp.npz", SUMMARY + ".tmp")  # files of the folder

FloatArray = npt.NDArray[np.float64]


def channel_statistics(values: FloatArray) -> dict[str, float]:
    """max |a|, variance and RMS of a record (Table 2; E-T7: the 'valid value' is the RMS); NaN if empty."""
    if values.size == 0:
        return {"max": float("nan"), "variance": float("nan"), "rms": float("nan")}
    stats = array_stats(values)
    return {"max": stats.max_abs, "variance": stats.variance, "rms": stats.rms}


def summary(result: SimulationResult) -> dict[str, Any]:
    """The content of summary.json."""
    channels = acceleration_channels(result.state(), result.warmup, sensor_channels(result.config))
    simulated = result.simulated_time()
    analysed = max(simulated - result.warmup, 0.0)
    state = result.state()
    iterations = state.newton_iterations[1:] if len(state) > 1 else state.newton_iterations
    out: dict[str, Any] = {
        "condition": result.config.condition,
        "seed": result.seed,
        "random_loads": result.random,
        "duration_s": result.duration,
        "warmup_s": result.warmup,
        "simulated_s": simulated,
        "dt": result.config.integrator.dt,
        "output_period_s": state.period,
        "channels": {channel.name: channel_statistics(channel.data) for channel in channels},
        "newton_iterations": {
            "max": int(iterations.max()) if iterations.size else 0,
            "histogram": np.bincount(iterations).tolist() if iterations.size else [],
        },
        "wall_s": result.wall_s,
        "jit_s": result.jit_s,
        "real_time_factor": (simulated / result.wall_s) if result.wall_s > 0 else float("nan"),
        "analysed_s": analysed,
        "config": result.config.to_dict(),
    }
    if result.scenario:  # the operating-point changes of the run (S-O6): `simulate --scenario` reads this back
        out["scenario"] = [step.as_dict() for step in result.scenario]
    if result.diverged is not None:
        out["diverged"] = str(result.diverged)
    return out


def _finite_json(value: Any) -> Any:
    """JSON has no NaN: write None instead."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_json(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_json(v) for v in value]
    return value


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write JSON atomically (a crash never leaves half a file)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_finite_json(data), indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


def write_timeseries(result: SimulationResult, out_dir: Path) -> Path:
    """timeseries.npz of the whole run."""
    state = result.state()
    arrays: dict[str, Any] = {
        "t": (state.first_index + np.arange(len(state))) * state.period,
        "q": state.q,
        "qd": state.qd,
        "qdd": state.qdd,
        "bearing_force": state.bearing_force,
        "head_load": state.head_load,
        "newton_iterations": state.newton_iterations,
        "warmup_s": np.array(result.warmup),
    }
    if result.loads:
        loads = result.loads
        first = loads[0].first_index
        count = sum(len(b) for b in loads)
        arrays["load_t"] = (first + np.arange(count)) * loads[0].period
        for name in ("ra", "rb", "rc", "m", "engaged"):
            arrays[f"load_{name}"] = np.concatenate([getattr(b, name) for b in loads])
        arrays["load_z_factor"] = np.concatenate([b.z_factor for b in loads])
        arrays["load_y_factor"] = np.concatenate([b.y_factor for b in loads])
    sensor = result.sensor_block()
    if sensor is not None:
        arrays["sensor_t"] = (sensor.first_index + np.arange(len(sensor))) / sensor.sample_rate
        arrays["sensor_data"] = sensor.data
        arrays["sensor_channels"] = np.array([c.name for c in sensor.channels])
    path = out_dir / TIMESERIES
    tmp = out_dir / (TIMESERIES + ".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)
    return path


def write_simulation(result: SimulationResult, out_dir: Path, bag: bool = True) -> dict[str, Any]:
    """Write the whole output folder; returns the summary. The bag goes to out_dir/bag/."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_timeseries(result, out_dir)
    (out_dir / CONFIG).write_text(yaml.safe_dump(result.config.to_dict(), sort_keys=False), encoding="utf-8")
    data = summary(result)
    if bag:
        from roadheader_twin.io.bag.blocks import write_blocks_bag

        write_blocks_bag(
            out_dir / BAG,
            result.loads,
            result.states,
            result.sensor,
            imu_rate_hz=result.config.sensor.imu_rate,
            config=result.config.to_dict(),
        )
        data["bag"] = str(out_dir / BAG)
    write_json(out_dir / SUMMARY, data)
    return data


def load_timeseries(run_dir: Path) -> dict[str, Any]:
    """The arrays of a simulate folder's timeseries.npz."""
    path = run_dir / TIMESERIES
    if not path.is_file():
        raise DataFormatError(run_dir, f"no {TIMESERIES}: not a `roadheader-twin simulate` output folder")
    try:
        with np.load(path) as data:
            return {key: data[key] for key in data.files}
    except (OSError, ValueError) as exc:
        raise DataFormatError(path, f"unreadable ({exc})") from None


def state_from_timeseries(arrays: dict[str, Any]) -> StateBlock:
    """The run's rotor states as one block."""
    t = arrays["t"]
    period = float(t[1] - t[0]) if len(t) > 1 else 1e-4
    return StateBlock(
        0,
        period,
        arrays["q"],
        arrays["qd"],
        arrays["qdd"],
        arrays["bearing_force"],
        arrays["head_load"],
        arrays["newton_iterations"],
    )
