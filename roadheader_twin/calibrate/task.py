"""The worker side of a calibration: one run -> one small row of features (FeatureSpec), on the sweep engine.

The engine's `map_rows(..., function=...)` takes this task in place of the sweep's own (`sweep.task.evaluate_run`),
so the sweep's rows are untouched. A row: run_id, point, seed, run_key, status (ok / diverged / failed), reason,
task_s and per measured channel `CH.rms`, `CH.max`, `CH.variance` and `CH.bands` (a list of band-mean PSDs in
unit^2/Hz); with `keep_psd` also `CH.psd` and `CH.psd_hz` (the report's before/after spectra); with boom modes
`boom.<mode>.mode_hz`, the mode's frequency with the rotor at the spline end (S-B1, the Table 3 entries).
A diverged run is a failed candidate: its partial record is not measured.
"""

from __future__ import annotations

import functools
import time
from typing import Any

from roadheader_twin.calibrate.features import FeatureSpec, measure_channel
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.config.boom_modes import loaded_mode_frequencies
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import run
from roadheader_twin.sweep.design import RunSpec, SweepSettings
from roadheader_twin.sweep.task import Row, one_line


@functools.lru_cache(maxsize=256)
def _config(condition: str, overrides: tuple[str, ...]) -> TwinConfig:
    return load_config(condition, overrides)


def feature_column(channel: str, feature: str) -> str:
    """Column of one channel feature, e.g. head.ax.rms or head.ax.bands."""
    return f"{channel}.{feature}"


def mode_channel(name: str) -> str:
    """The entry 'channel' of a boom mode's frequency, e.g. boom.bend_y."""
    return f"boom.{name}"


def evaluate_features(features: FeatureSpec, settings: SweepSettings, spec: RunSpec) -> Row:
    """Simulate one run and measure `features`; any error becomes a `failed` row, never an exception."""
    start = time.perf_counter()
    row: Row = {"run_id": spec.run_id, "point": spec.point, "seed": spec.seed, "run_key": spec.run_key,
                "status": "ok", "reason": ""}
    try:
        config = _config(settings.condition, tuple(settings.run_overrides(spec.param_dict())))
        if features.boom_modes:
            frequencies = loaded_mode_frequencies(config)
            row.update({feature_column(mode_channel(n), "mode_hz"): frequencies[n] for n in features.boom_modes})
        result = run(config, spec.seed, settings.duration, random=settings.random, scenario=settings.scenario)
        if result.diverged is not None:
            row.update(status="diverged", reason=one_line(result.diverged))
        else:
            wanted = {c.channel: c for c in features.channels}
            for channel in acceleration_channels(result.state(), result.warmup, sensor_channels(result.config)):
                if channel.name in wanted:
                    measured: dict[str, Any] = measure_channel(
                        channel, wanted[channel.name], features.resolution_hz, features.keep_psd,
                        features.psd_resolution_hz)
                    row.update({feature_column(channel.name, k): v for k, v in measured.items()})
            missing = [name for name in wanted if feature_column(name, "rms") not in row]
            if missing:
                row.update(status="failed", reason=f"the run has no channel {', '.join(missing)}")
        del result
    except Exception as error:  # one bad candidate must not stop the calibration: it is recorded
        row.update(status="failed", reason=one_line(error))
    row["task_s"] = time.perf_counter() - start
    return row
