"""Sobol sensitivity indices (SALib) of each channel's RMS over the sampled parameters.

The design is SALib's Saltelli sequence without second-order terms (N * (D + 2) points, `design.py`); the model
output of a point is its mean RMS over the seeds (ok runs only). First-order S1 and total ST indices come with
their bootstrap confidence half-widths at 95 % (`S1_conf`, `ST_conf`, 1000 resamples, fixed seed).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from roadheader_twin.sweep.design import SAMPLE_SEED, RunTable
from roadheader_twin.sweep.summary import rows_by_point
from roadheader_twin.sweep.task import Row, stat_column

CONFIDENCE = 0.95
RESAMPLES = 1000


def sobol_indices(table: RunTable, rows: Sequence[Row], statistic: str = "rms") -> dict[str, Any]:
    """{"statistic", "confidence", "channels": {CH: {KEY: {S1, S1_conf, ST, ST_conf}}}} or {"error": why}."""
    from SALib.analyze import sobol  # type: ignore[import-untyped]

    design = table.design
    names = [r.key for r in design.sampled]
    problem = {
        "num_vars": len(design.sampled),
        "names": names,
        "bounds": [[r.low, r.high] for r in design.sampled],
    }
    grouped = rows_by_point(rows, len(design.points))
    out: dict[str, Any] = {"statistic": statistic, "confidence": CONFIDENCE, "output": "mean over seeds",
                           "channels": {}}
    for channel in design.channel_names:
        means = []
        for index, point_rows in enumerate(grouped):
            values = [r[stat_column(channel, statistic)] for r in point_rows if r["status"] == "ok"]
            if not values:
                return {"error": f"design point {index} has no ok run: Sobol indices need every point"}
            means.append(float(np.mean(values)))
        result = sobol.analyze(
            problem,
            np.asarray(means),
            calc_second_order=False,
            num_resamples=RESAMPLES,
            conf_level=CONFIDENCE,
            seed=SAMPLE_SEED,
        )
        out["channels"][channel] = {
            key: {name: float(result[name][i]) for name in ("S1", "S1_conf", "ST", "ST_conf")}
            for i, key in enumerate(names)
        }
    return out
