"""`roadheader-twin estimate`: head loads, bearing forces and bearing life from measured accelerations.

SRC is a simulate output folder (its sensor channels), a bag (its AccelerationBlocks, or its RotorStates'
channels), a folder with bag/, or an LMS file (UFF, Test.Lab .mat, CSV; then --condition is required). Only the
channels named by --channels are used (default shell.ax,shell.ay). A twin run also gives the true loads: the
summary and the report then compare the estimate with them (docs/estimation.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from roadheader_twin.commands.common import (
    add_config_options,
    check_input_file,
    out_path,
    positive_float,
    prepare_out_dir,
)
from roadheader_twin.core.channels import Channel
from roadheader_twin.core.config import TwinConfig, config_from_file, load_config
from roadheader_twin.errors import ArgumentError, DataFormatError

if TYPE_CHECKING:
    from roadheader_twin.estimation.rock import FeatureTable

FloatArray = npt.NDArray[np.float64]
Truth = tuple[FloatArray, FloatArray, FloatArray]  # t (s), loads (n, 3), bearing forces (n, 4)


def _simulate_folder(run_dir: Path) -> tuple[list[Channel], TwinConfig, Truth]:
    """The sensor channels after the warm-up, the run's configuration and its true loads."""
    from roadheader_twin import output

    arrays = output.load_timeseries(run_dir)
    if "sensor_data" not in arrays:
        raise DataFormatError(run_dir / output.TIMESERIES, "holds no sensor channels (sensor_data)")
    config = config_from_file(run_dir / output.CONFIG)
    t_s = np.asarray(arrays["sensor_t"], dtype=np.float64)
    keep = t_s >= float(arrays["warmup_s"]) - 1e-12
    rate = 1.0 / float(t_s[1] - t_s[0])
    channels = [Channel(str(name), "", "", "m/s^2", rate, float(t_s[keep][0]), arrays["sensor_data"][i, keep])
                for i, name in enumerate(arrays["sensor_channels"])]
    t, load, bearing = arrays["t"], arrays["head_load"], arrays["bearing_force"]
    true_load = np.column_stack([np.interp(t_s[keep], t, load[:, k]) for k in (1, 0, 3)])
    true_bearing = np.column_stack([np.interp(t_s[keep], t, bearing[:, k]) for k in range(4)])
    return channels, config, (t_s[keep], true_load, true_bearing)


def read_source(src: Path, condition: TwinConfig | None) -> tuple[list[Channel], TwinConfig, Truth | None]:
    """(measured channels, the model's configuration, the truth if SRC is a twin run)."""
    from roadheader_twin import output
    from roadheader_twin.io.bag.metadata import METADATA_FILE

    if not src.exists():
        raise DataFormatError(src, "not found")
    if (src / output.TIMESERIES).is_file():
        channels, config, truth = _simulate_folder(src)
        return channels, condition or config, truth
    bag = src if (src / METADATA_FILE).is_file() else src / output.BAG
    if (bag / METADATA_FILE).is_file():
        from roadheader_twin.commands.sources import _bag_config, load_twin_channels

        run = load_twin_channels(bag)
        return run.channels, condition or _bag_config(bag)[0], None
    if src.is_file():
        from roadheader_twin.io.lms.reader import read_channels

        if condition is None:
            raise ArgumentError(f"{src}: a measurement file needs --condition (the model to invert)")
        return read_channels(src), condition, None
    raise DataFormatError(src, "not a simulate folder, a bag, a folder with bag/ or a measurement file")


def rock_track(table: FeatureTable, force: FloatArray, rate: float) -> tuple[tuple[FloatArray, FloatArray],
                                                                           dict[str, Any]]:
    """Per sample the rock posterior's mean and std (each window's, held over the window; NaN before the first
    window ends), and the summary's last posterior (X-R1..X-R5)."""
    from roadheader_twin.estimation.rock import CLASS_EDGES, CLASS_LABELS, RockEstimator, window_features

    n = force.shape[0]
    window = int(rate)
    rock_f, rock_std = np.full(n, np.nan), np.full(n, np.nan)
    estimator = RockEstimator(table)
    for k, features in enumerate(window_features(force, rate)):
        estimator.update(features)
        rock_f[(k + 1) * window - 1:(k + 2) * window - 1] = estimator.mean()
        rock_std[(k + 1) * window - 1:(k + 2) * window - 1] = estimator.std()
    summary = {"rock_f": estimator.mean(), "rock_f_std": estimator.std(), "class_labels": list(CLASS_LABELS),
               "class_f_edges": [e if np.isfinite(e) else None for e in CLASS_EDGES],
               "class_probability": estimator.class_probabilities().tolist()}
    return (rock_f, rock_std), summary


def cmd_estimate(args: argparse.Namespace) -> int:
    """Estimate; write DIR/estimate.npz, DIR/summary.json, DIR/report.html."""
    from roadheader_twin.estimation import offline, report
    from roadheader_twin.estimation.rock_table import load_table

    names = tuple(n.strip() for n in args.channels.split(",") if n.strip())
    if not names:
        raise ArgumentError("--channels: name at least one channel, e.g. shell.ax,shell.ay")
    mapping = dict(args.map)
    table = None
    if args.rock_table is not None:
        table = load_table(check_input_file(args.rock_table, "--rock-table"))  # before the work
    out = prepare_out_dir(args.out)
    condition = None
    if args.condition is not None or args.overrides:
        condition = load_config(args.condition or "fp6", args.overrides)
    measured, config, truth = read_source(Path(args.src), condition)
    chosen, y, rate, start = offline.select_channels(config, measured, names, mapping)
    tuning = offline.default_tuning(config, y, rate, args.noise_fraction)
    prepared = offline.prepare(config, chosen, rate, tuning)
    t = start + np.arange(y.shape[0]) / rate
    estimate = offline.estimate_states(prepared, y, t, config, names)
    summary: dict[str, Any] = {
        "source": str(args.src), "condition": config.condition, "channels": list(names), "sample_rate_hz": rate,
        "samples": int(y.shape[0]), "mean_load": prepared.model.mean_load.tolist(),
        "force_std": estimate.force_std[0].tolist(), "bearing_force_std": estimate.bearing_force_std[0].tolist(),
        "noise_std": tuning.noise_std.tolist(), "speed_rpm": config.drive.speed_rpm,
        "bearing_life": {life.name: life.to_dict() for life in estimate.life},
    }
    truth_arrays = None
    if truth is not None:
        n = y.shape[0]
        truth_arrays = (truth[1][:n], truth[2][:n])
        summary["validation"] = offline.validation(estimate, truth_arrays[0], truth_arrays[1], rate)
    rock = None
    if table is not None:
        rock, summary["rock"] = rock_track(table, estimate.force, rate)
    report.write_npz(estimate, out, rock)
    report.write_summary(out, summary)
    path = report.write_report(estimate, summary, out, rate, truth_arrays)
    print(f"estimated the head loads from {', '.join(names)} of {args.src} ({y.shape[0]} samples at {rate:g} Hz)")
    for life in estimate.life:
        print(f"  {life.name}: P_eq {life.equivalent_load_n / 1e3:.1f} kN, L10h {life.l10_h:.0f} h")
    print(f"report: {path.resolve()}")
    return 0


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the estimate subcommand."""
    from roadheader_twin.commands.compare import channel_map
    from roadheader_twin.estimation.defaults import DEFAULT_CHANNELS, NOISE_FRACTION

    parser = sub.add_parser("estimate", help="head loads, bearing forces and life from measured accelerations")
    parser.add_argument("src", help="simulate folder, bag directory, folder with bag/, or a measurement file")
    add_config_options(parser)
    parser.set_defaults(condition=None)
    parser.add_argument("--channels", default=",".join(DEFAULT_CHANNELS),
                        help="comma-separated model channels to use (default shell.ax,shell.ay)")
    parser.add_argument("--map", type=channel_map, action="append", default=[], metavar="MODEL=MEASURED",
                        help="the measured channel of a model channel (repeatable)")
    parser.add_argument("--noise-fraction", type=positive_float, default=NOISE_FRACTION,
                        help="measurement noise std per channel as a fraction of its RMS (default 0.02)")
    parser.add_argument("--rock-table", type=Path, default=None, metavar="TABLE.json",
                        help="the rock estimator's likelihood table (python -m roadheader_twin.estimation.rock_table)")
    parser.add_argument("--out", type=out_path, required=True, help="output folder")
    parser.set_defaults(handler=cmd_estimate)
