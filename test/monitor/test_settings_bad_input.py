"""Monitor settings out of range, NaN or empty are one MonitorSettingsError line (issue 15 §2): the ROS node
refuses them at start and on `ros2 param set` through the same checks (ros/monitor.settings_from)."""

from __future__ import annotations

import math

import pytest

from roadheader_twin.monitor.alarms import AlarmLimits
from roadheader_twin.monitor.core import MonitorSettings, MonitorSettingsError, check_node_timing

NAN, INF = math.nan, math.inf


@pytest.mark.parametrize(
    ("changes", "text"),
    [
        ({"band_edges_hz": ()}, "band edges []: expected at least two ascending finite values"),
        ({"band_edges_hz": (10.0,)}, "band edges [10.0]"),
        ({"band_edges_hz": (2.0, NAN, 100.0)}, "band edges [2.0, nan, 100.0]"),
        ({"band_edges_hz": (2.0, INF)}, "band edges [2.0, inf]"),
        ({"band_edges_hz": (-1.0, 10.0)}, "band edges [-1.0, 10.0]"),
        ({"band_edges_hz": (10.0, 10.0)}, "band edges [10.0, 10.0]"),
        ({"window_s": NAN}, "window nan s: expected a finite number > 0"),
        ({"window_s": 0.0}, "window 0 s"),
        ({"window_s": INF}, "window inf s"),
        ({"velocity_band_hz": (2.0, INF)}, "velocity band 2-inf Hz"),
        ({"velocity_band_hz": (NAN, 1000.0)}, "velocity band nan-1000 Hz"),
        ({"order_window_s": -1.0}, "order window -1 s"),
        ({"spectrum_period_s": NAN}, "spectrum period nan s"),
        ({"spectrum_record_s": INF}, "spectrum record inf s"),
        ({"limits": AlarmLimits(NAN, 10.0)}, "expected 0 < alert <= trip"),
        ({"limits": AlarmLimits(1.0, INF)}, "expected 0 < alert <= trip"),
        ({"limits": AlarmLimits(1.0, 2.0, deadband=NAN)}, "deadband nan"),
        ({"limits": AlarmLimits(1.0, 2.0, min_duration_s=NAN)}, "min_duration nan s"),
    ],
)
def test_bad_settings_are_one_line(changes: dict[str, object], text: str) -> None:
    with pytest.raises(MonitorSettingsError) as caught:
        MonitorSettings(**changes).check()  # type: ignore[arg-type]
    assert text in str(caught.value) and "\n" not in str(caught.value)


def test_the_defaults_and_two_edges_are_accepted() -> None:
    MonitorSettings().check()
    MonitorSettings(band_edges_hz=(0.0, 1000.0)).check()
    check_node_timing(2.0, 1.0)


@pytest.mark.parametrize(
    ("stale", "period", "text"),
    [(-1.0, 1.0, "stale_after_s -1"), (0.0, 1.0, "stale_after_s 0"), (NAN, 1.0, "stale_after_s nan"),
     (2.0, 0.0, "diagnostic_period_s 0"), (2.0, -5.0, "diagnostic_period_s -5"), (2.0, INF, "diagnostic_period_s inf")],
)
def test_bad_node_timing(stale: float, period: float, text: str) -> None:
    with pytest.raises(MonitorSettingsError, match=text):
        check_node_timing(stale, period)
