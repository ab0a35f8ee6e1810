"""`roadheader-twin baseline` and `up --baseline` as a user runs them: bad input is one line and exit 2, before
anything runs. (The statistics and the monitor's use of a baseline: test/monitor/test_baseline.py.)"""

from __future__ import annotations

from pathlib import Path


def test_baseline_refuses_too_few_seeds_for_the_trip_quantile(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "b.yaml"
    result = run_cli("baseline", "--seeds", "1-10", "--duration", "20", "--out", str(out))
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "200 independent 1-s windows" in result.stderr and "needs at least 2995" in result.stderr
    assert "use at least 150 seeds" in result.stderr and not out.exists()


def test_baseline_refuses_bad_options(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    for args, words in (
        (["--out", str(tmp_path)], "is a folder"),
        (["--out", str(tmp_path / "no" / "b.yaml")], "no such folder"),
        (["--trip-quantile", "1.5", "--out", str(tmp_path / "b.yaml")], "--trip-quantile"),
        (["--alert-quantile", "0.999", "--trip-quantile", "0.99", "--out", str(tmp_path / "b.yaml")],
         "expected 0 < alert <= trip < 1"),
        (["--grid", "drive.speed_rpm=abc", "--out", str(tmp_path / "b.yaml")], "drive.speed_rpm"),
    ):
        result = run_cli("baseline", "--seeds", "1-200", *args)
        assert result.returncode == 2, (args, result.stderr)
        assert words in result.stderr and result.stderr.count("\n") == 1, (args, result.stderr)


def test_up_baseline_is_checked_before_anything_starts(run_cli, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: something\n")
    result = run_cli("up", "--baseline", str(bad), "--duration", "1")
    assert result.returncode == 2 and "only with --dashboard" in result.stderr
    result = run_cli("up", "--dashboard", "--baseline", str(bad), "--duration", "1", "--dashboard-port", "0",
                     "--http-port", "0")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "bad.yaml: kind: expected 'roadheader_twin baseline'" in result.stderr
