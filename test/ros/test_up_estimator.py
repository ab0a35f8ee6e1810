"""`up --estimator`: the load_estimator starts with the run (the run's parameters: its condition and --set items),
estimates the live twin's accelerations and publishes loads, bearing life and rock strength, and stops cleanly
after the run with its summary. It builds its model (~10 s, more on a loaded machine) before it subscribes, so
it misses the run's first seconds: the run is paced and 30 s long."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytestmark = pytest.mark.dds


def test_up_runs_the_estimator(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    logs = tmp_path / "logs"
    result = run_cli("up", "--mode", "paced", "--duration", "30", "--estimator", "--set", "shell.enabled=true",
                     "--log-dir", str(logs), timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    log = (logs / "load_estimator.log").read_text()
    assert "estimating from shell.ax, shell.ay of /roadheader/acceleration" in log and "Traceback" not in log
    summary = json.loads((logs / "load_estimator.json").read_text())
    assert summary["estimated_samples"] > 2048 * 3, summary  # at least 3 s of the run's 31
    published = summary["published"]
    for topic in ("estimated_load", "bearing_life", "rock_estimate"):
        assert published[f"/roadheader/{topic}"] > 0, summary
    assert summary["rock"] is not None and 1.0 <= summary["rock"]["rock_f"] <= 20.0, summary
