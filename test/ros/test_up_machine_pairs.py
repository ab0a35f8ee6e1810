"""`up --dashboard --baseline FILE --machine-pairs ...`: the machine's monitor (the monitor node in /machine) and
residual_monitor start with the run and stop cleanly after it; bad combinations are refused before any start."""

from __future__ import annotations

from pathlib import Path

import pytest
from residual_helpers import synthetic_baseline

from roadheader_twin.monitor.baseline import write_baseline

pytestmark = pytest.mark.dds


def test_machine_pairs_need_a_baseline_holding_the_pairs(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    result = run_cli("up", "--dashboard", "--machine-pairs", "head.ax=CH03", "--duration", "1")
    assert result.returncode == 2 and "--machine-pairs: needs --baseline" in result.stderr
    path = tmp_path / "baseline.yaml"
    write_baseline(synthetic_baseline(), path)
    result = run_cli("up", "--dashboard", "--baseline", str(path), "--machine-pairs", "shell.ax=CH03",
                     "--duration", "1")
    assert result.returncode == 2 and "holds no channel shell.ax" in result.stderr
    assert result.stderr.count("\n") == 1


def test_the_machine_side_starts_and_stops_with_the_run(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "baseline.yaml"
    write_baseline(synthetic_baseline(), path)
    logs = tmp_path / "logs"
    result = run_cli("up", "--mode", "fast", "--duration", "2", "--dashboard", "--dashboard-port", "0",
                     "--http-port", "0", "--baseline", str(path), "--machine-pairs", "head.ax=CH03",
                     "--log-dir", str(logs), timeout=600)
    assert result.returncode == 0, result.stderr[-2000:]
    machine = (logs / "machine_monitor.log").read_text()
    assert "monitoring /machine/acceleration -> /machine/condition" in machine
    residual = (logs / "residual_monitor.log").read_text()
    assert "residuals /machine/condition - /roadheader/condition for head.ax=CH03" in residual
    assert "Traceback" not in machine + residual
