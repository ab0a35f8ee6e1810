"""The monitor node's `baseline` parameter: a file of `roadheader-twin baseline` gives the monitor its per-channel
levels; a bad one is refused before the run (up --monitor-param / --baseline) with the file and key named."""

from __future__ import annotations

from pathlib import Path

import pytest
from residual_helpers import synthetic_baseline

from roadheader_twin.errors import ArgumentError
from roadheader_twin.monitor.baseline import write_baseline
from roadheader_twin.ros.bringup import check_monitor_params
from roadheader_twin.ros.monitor import MONITOR_PARAMS, settings_from


def defaults() -> dict[str, object]:
    return {name: default for name, (default, _text) in MONITOR_PARAMS.items()}


def test_a_baseline_file_sets_the_channel_limits(tmp_path: Path) -> None:
    path = tmp_path / "baseline.yaml"
    write_baseline(synthetic_baseline(), path)
    settings = settings_from({**defaults(), "baseline": str(path)}, mesh_teeth=49)
    assert settings.baseline is not None and settings.baseline.source == str(path)
    limits = settings.baseline.points[0].limits("head.ax", settings.limits)
    assert limits is not None and (limits.alert, limits.trip) == (150.0, 200.0)  # 1.5x and 2x 100 mm/s
    assert settings_from(defaults(), mesh_teeth=49).baseline is None
    check_monitor_params([f"baseline={path}"], mesh_teeth=49)


def test_a_bad_baseline_is_refused_before_the_run(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: roadheader_twin baseline\nversion: 1\nmonitor: 3\n")
    with pytest.raises(ArgumentError, match=r"bad\.yaml: monitor: expected a mapping"):
        check_monitor_params([f"baseline={bad}"], mesh_teeth=49)
    with pytest.raises(ArgumentError, match="no such file"):
        check_monitor_params([f"baseline={tmp_path / 'missing.yaml'}"], mesh_teeth=49)
    path = tmp_path / "baseline.yaml"
    write_baseline(synthetic_baseline(), path)
    with pytest.raises(ArgumentError, match="recompute it with these settings"):  # other windows than the file's
        check_monitor_params([f"baseline={path}", "window_s=2.0"], mesh_teeth=49)
