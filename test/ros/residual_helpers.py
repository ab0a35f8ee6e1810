"""A synthetic baseline for the residual tests: one channel (head.ax) with known seed-to-seed bands and a 1 s
residual window (16 blocks)."""

from __future__ import annotations

from roadheader_twin.monitor.baseline import (
    Baseline,
    BaselinePoint,
    ChannelBaseline,
    IndicatorLevels,
    indicator_names,
)

EDGES = (2.0, 10.0, 100.0, 1000.0)
TWIN = {"rms": 20.0, "velocity_rms": 100.0, "band_rms_2_10": 1.0, "band_rms_10_100": 10.0, "band_rms_100_1000": 15.0}
BANDS = {"rms": (1.0, 2.0), "velocity_rms": (10.0, 20.0), "band_rms_2_10": (0.1, 0.2),
         "band_rms_10_100": (1.0, 2.0), "band_rms_100_1000": (1.5, 3.0)}


def synthetic_baseline() -> Baseline:
    levels = {name: IndicatorLevels(160, 10, TWIN[name], 0.1 * TWIN[name], ((0.5, TWIN[name]),), 1.5 * TWIN[name],
                                    2 * TWIN[name], (None, None), (None, None), *BANDS[name])
              for name in indicator_names(EDGES)}
    point = BaselinePoint("fp6", (), {}, 55.0, 1.5, (1,), 10.0, {"head.ax": ChannelBaseline("m/s^2", "mm/s", levels)})
    return Baseline(1.0, (2.0, 1000.0), EDGES, 0.95, 0.98, (point,), residual_window_s=1.0)
