"""`up --estimator`: the load_estimator starts before the run (the run's parameters: its condition and --set
items) and `up` waits until it has built its model and subscribed; it estimates the twin's accelerations,
publishes loads, bearing life and rock strength, and stops cleanly after the run with its summary. Fast mode:
lock-step, so a loaded machine slows the run instead of breaking it (a paced twin lost load samples here)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytestmark = pytest.mark.dds


def test_up_runs_the_estimator(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    logs = tmp_path / "logs"
    result = run_cli("up", "--mode", "fast", "--duration", "6", "--estimator", "--set", "shell.enabled=true",
                     "--log-dir", str(logs), timeout=900)
    assert result.returncode == 0, result.stderr[-2000:]
    log = (logs / "load_estimator.log").read_text()
    assert "estimating from shell.ax, shell.ay of /roadheader/acceleration" in log and "Traceback" not in log
    summary = json.loads((logs / "load_estimator.json").read_text())
    assert (logs / "load_estimator_ready.json").exists()
    # subscribed before the stages started: it saw the run from its start (best effort: a block it lost in a fast
    # run restarts its filter and is counted, so the count is what came, less the lag it still held)
    assert summary["estimated_samples"] + summary["lost_samples"] >= 2048 * 5, summary
    published = summary["published"]
    for topic in ("estimated_load", "bearing_life", "rock_estimate"):
        assert published[f"/roadheader/{topic}"] > 0, summary
    assert summary["rock"] is not None and 1.0 <= summary["rock"]["rock_f"] <= 20.0, summary
