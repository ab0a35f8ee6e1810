"""summary.json of a sweep: per design point and channel, the distribution of each statistic over the seeds.

Only `ok` runs enter the statistics (a diverged run's figures cover a truncated record; it is counted, and
listed in runs.csv). For each of max / variance / RMS of each channel: n, mean, std (ddof = 1), the 5 / 50 / 95 %
percentiles (linear interpolation), the standard error of the mean SEM = std / sqrt(n), and the runs that a
target SEM of `target_sem` x |mean| would need, ceil((std / (target_sem |mean|))^2) (None when n < 2).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from roadheader_twin.sweep.design import RunTable
from roadheader_twin.sweep.task import STATISTICS, STATUSES, TIMING_COLUMNS, Row, stat_column

DEFAULT_TARGET_SEM = 0.01  # relative: 1 % of the mean


def _finite(values: Sequence[float | None]) -> np.ndarray[Any, Any]:
    array = np.asarray([v for v in values if v is not None], dtype=np.float64)
    return array[np.isfinite(array)]


def distribution(values: Sequence[float | None], target_sem: float = DEFAULT_TARGET_SEM) -> dict[str, Any]:
    """n, mean, std, p5, p50, p95, sem and runs_for_target_sem of one statistic over runs."""
    x = _finite(values)
    n = int(x.size)
    if n == 0:
        return {"n": 0, "mean": None, "std": None, "p5": None, "p50": None, "p95": None, "sem": None,
                "runs_for_target_sem": None}
    mean = float(np.mean(x))
    std = float(np.std(x, ddof=1)) if n > 1 else math.nan
    p5, p50, p95 = (float(v) for v in np.percentile(x, [5.0, 50.0, 95.0]))
    sem = std / math.sqrt(n) if n > 1 else math.nan
    target = target_sem * abs(mean)
    needed = math.ceil((std / target) ** 2) if n > 1 and target > 0 else None
    return {"n": n, "mean": mean, "std": std, "p5": p5, "p50": p50, "p95": p95, "sem": sem,
            "runs_for_target_sem": needed}


def rows_by_point(rows: Sequence[Row], n_points: int) -> list[list[Row]]:
    """The rows of each design point, in run_id order."""
    grouped: list[list[Row]] = [[] for _ in range(n_points)]
    for row in sorted(rows, key=lambda r: int(r["run_id"])):
        grouped[int(row["point"])].append(row)
    return grouped


def point_summary(
    index: int, params: dict[str, Any], rows: Sequence[Row], target_sem: float, channels: Sequence[str]
) -> dict[str, Any]:
    """The counts and distributions of each of `channels` of one design point."""
    ok = [r for r in rows if r["status"] == "ok"]
    return {
        "point": index,
        "params": params,
        "runs": len(rows),
        **{status: sum(r["status"] == status for r in rows) for status in STATUSES},
        "channels": {
            channel: {s: distribution([r.get(stat_column(channel, s)) for r in ok], target_sem) for s in STATISTICS}
            for channel in channels
        },
    }


def summarize(table: RunTable, rows: Sequence[Row], target_sem: float = DEFAULT_TARGET_SEM) -> dict[str, Any]:
    """The content of summary.json (sensitivity is added by the caller when asked for)."""
    settings = table.settings
    grouped = rows_by_point(rows, len(table.design.points))
    timing = {
        f"{name}_{kind}": (float(f(vals)) if (vals := _finite([r[name] for r in rows])).size else None)
        for name in TIMING_COLUMNS
        for kind, f in (("mean", np.mean), ("total", np.sum))
    }
    return {
        "condition": settings.condition,
        "overrides": list(settings.overrides),
        "duration_s": settings.duration,
        "random_loads": settings.random,
        "seeds": list(table.seeds),
        "design": table.design.describe(),
        "runs": {
            "total": len(table),
            "stored": len(rows),
            "missing": len(table) - len(rows),
            **{status: sum(r["status"] == status for r in rows) for status in STATUSES},
        },
        "target_sem_relative": target_sem,
        "timing": timing,
        "points": [
            point_summary(i, dict(point), grouped[i], target_sem, table.design.channel_names)
            for i, point in enumerate(table.design.points)
        ],
    }
