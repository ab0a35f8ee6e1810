"""Build the rock estimator's likelihood table from the twin's own runs (X-R1) and read/write it as JSON.

    python -m roadheader_twin.estimation.rock_table --point 6=fp6 --point 10=fp10 --set shell.enabled=true \
        --seeds 1-3 --duration 8 --out rock_table.json

Each --point F=CONDITION runs the twin at that condition (a condition whose rock strength is F) for every seed,
estimates the loads from the channels (as `estimate` does, 2 % noise), and takes the window features
(rock.window_features) of every whole window after the settling second: the table's row at F.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.errors import DataFormatError
from roadheader_twin.estimation.offline import SETTLE_S
from roadheader_twin.estimation.rock import FeatureTable, table_from_windows, window_features
from roadheader_twin.estimation.study import estimate_measurement, twin_measurement

FEATURE_NAMES = ("Fx_band_rms", "Fy_band_rms")


def twin_windows(config: TwinConfig, seeds: list[int], duration: float, names: tuple[str, ...]) -> np.ndarray:
    """Feature windows (n, 2) of the estimated loads of twin runs at `config`."""
    rows = []
    for seed in seeds:
        m = twin_measurement(config, seed, duration, names)
        estimate = estimate_measurement(config, m, names)
        settle = int(SETTLE_S * m.sample_rate)
        rows.append(window_features(estimate.force[settle:], m.sample_rate))
    return np.concatenate(rows)


def table_data(table: FeatureTable) -> dict[str, object]:
    """The table as JSON data: f, mean, std, names (and correlation, when it has one)."""
    data: dict[str, object] = {"f": table.f.tolist(), "mean": table.mean.tolist(), "std": table.std.tolist(),
                               "names": list(table.names)}
    if table.correlation is not None:
        data["correlation"] = table.correlation.tolist()
    return data


def table_of_data(data: dict[str, object]) -> FeatureTable:
    """table_data's inverse (ValueError, KeyError or TypeError for anything else)."""
    correlation = data.get("correlation")
    return FeatureTable(np.asarray(data["f"], dtype=np.float64), np.asarray(data["mean"], dtype=np.float64),
                        np.asarray(data["std"], dtype=np.float64), tuple(data["names"]),  # type: ignore[arg-type]
                        None if correlation is None else np.asarray(correlation, dtype=np.float64))


def save_table(table: FeatureTable, path: Path) -> None:
    """JSON: f, mean, std, names (correlation)."""
    path.write_text(json.dumps(table_data(table), indent=1), encoding="utf-8")


def load_table(path: Path) -> FeatureTable:
    """A table written by save_table; DataFormatError (one line) for anything else."""
    try:
        return table_of_data(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as exc:
        raise DataFormatError(path, f"not a rock table ({type(exc).__name__}: {exc})") from None


def main(argv: list[str] | None = None) -> int:
    """Build a table (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m roadheader_twin.estimation.rock_table")
    parser.add_argument("--point", action="append", required=True, metavar="F=CONDITION")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--seeds", default="1-3")
    parser.add_argument("--duration", type=float, default=8.0)
    parser.add_argument("--channels", default="shell.ax,shell.ay")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    lo, _, hi = args.seeds.partition("-")
    seeds = list(range(int(lo), int(hi or lo) + 1))
    names = tuple(args.channels.split(","))
    windows = {}
    for point in args.point:
        f, _, condition = point.partition("=")
        windows[float(f)] = twin_windows(load_config(condition, args.overrides), seeds, args.duration, names)
        print(f"f = {f}: {len(windows[float(f)])} windows of {condition}", flush=True)
    save_table(table_from_windows(windows, FEATURE_NAMES), args.out)
    print(f"table: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
