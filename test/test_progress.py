"""The progress reporters off a terminal (pytest's stderr is not a tty): which lines they write, and when."""

from __future__ import annotations

import contextlib
import io
import sys
from pathlib import Path

import numpy as np
import pytest

from roadheader_twin.calibrate.objective import Candidate
from roadheader_twin.calibrate.progress import CalibrationProgress
from roadheader_twin.progress import Progress
from roadheader_twin.sweep.progress import SweepProgress


def _lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    captured = capsys.readouterr()
    assert captured.out == ""
    return captured.err.splitlines()


def test_simulate_progress_writes_a_line_per_tenth_passed(capsys: pytest.CaptureFixture[str]) -> None:
    with Progress("simulate", 2.0) as progress:
        for done in (0.1, 0.25, 0.3, 1.0, 1.05, 2.0):
            progress.update(done, 2.0)
    assert _lines(capsys) == [
        "simulate:  12 % (0.2 of 2.0 s sim)",  # 0.1 s is 5 %: no line
        "simulate:  50 % (1.0 of 2.0 s sim)",  # 0.3 s is 15 %, still in the tenth already reported
        "simulate: 100 % (2.0 of 2.0 s sim)",  # 1.05 s (52 %) too
    ]


def test_disabled_progress_and_zero_totals_write_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    with Progress("simulate", 2.0, enabled=False) as progress:
        progress.update(2.0, 2.0)
    with Progress("simulate", 0.0) as progress:
        progress.update(0.0, 0.0)
    with contextlib.closing(SweepProgress(4, already=4)) as sweep:  # nothing left to run: disabled
        sweep.update("ok")
    with CalibrationProgress(10, 2, enabled=False) as calibration:
        calibration([_candidate(True, 1.0)])
    assert _lines(capsys) == []
    assert (sweep.done, calibration.evaluations, calibration.best) == (5, 1, 1.0)


def test_sweep_progress_counts_failures_and_reports_tenths_and_the_end(capsys: pytest.CaptureFixture[str]) -> None:
    statuses = ["ok", "failed", "ok", "diverged", "ok", "ok", "ok", "ok", "ok", "ok", "ok", "ok"]
    with contextlib.closing(SweepProgress(15, already=3)) as progress:
        for status in statuses:
            progress.update(status)
    lines = _lines(capsys)
    # 3 done before; runs 4.. are 27 %, 33 %, 40 %, ...: one line each time a new tenth is reached, and at 15/15
    assert [line.split(" runs")[0] for line in lines] == [
        "sweep: 4/15", "sweep: 5/15", "sweep: 6/15", "sweep: 8/15", "sweep: 9/15", "sweep: 11/15", "sweep: 12/15",
        "sweep: 14/15", "sweep: 15/15",
    ]
    assert lines[0].startswith("sweep: 4/15 runs ( 27 %), 0 failed, 0 diverged, ETA ")
    assert lines[-1].startswith("sweep: 15/15 runs (100 %), 1 failed, 1 diverged, ETA 0 s")
    assert (progress.done, progress.failed, progress.diverged) == (15, 1, 1)


def _candidate(ok: bool, residual: float) -> Candidate:
    empty = np.zeros(0)
    return Candidate(0, empty, {}, ok, "", empty, empty, empty, {}, residuals=np.array([residual]))


def test_calibration_progress_tracks_the_best_and_writes_at_most_a_line_per_interval(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with CalibrationProgress(budget=10, seeds=3) as progress:
        progress([_candidate(True, 2.0), _candidate(False, 0.0)])  # a failed candidate's chi2 does not count
        progress([_candidate(True, 1.5), _candidate(True, 3.0)])  # within LINE_EVERY_S of the first line
    lines = _lines(capsys)
    assert len(lines) == 1
    assert lines[0].startswith("calibrate: 2 evaluations (6 runs), best objective 4, 1 failed, ")
    assert (progress.evaluations, progress.failed, progress.best) == (4, 1, 2.25)


class _Terminal(io.StringIO):
    """stderr as a terminal: tqdm draws its bar with carriage returns."""

    def isatty(self) -> bool:
        return True


def _screen(text: str) -> list[str]:
    """The lines a terminal shows: each line's text after its last carriage return, blank ones dropped."""
    return [shown for line in text.split("\n") if (shown := line.rsplit("\r", 1)[-1].strip())]


def test_a_run_that_diverges_at_its_first_step_leaves_one_line_on_a_terminal(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The progress bar of a failing run is erased: the error is the only line on the screen (issue 15 §2)."""
    from roadheader_twin.cli import main

    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    code = main(["simulate", "--duration", "2", "--no-bag", "--set", "integrator.max_displacement=1e-12",
                 "--out", str(tmp_path / "run")])
    assert code == 3
    assert "\r" in terminal.getvalue()  # the bar was drawn
    (line,) = _screen(terminal.getvalue())
    assert line.startswith("roadheader-twin: error: simulation diverged at t = 0.000025 s")


def test_a_finished_bar_stays_and_a_failed_one_is_erased(monkeypatch: pytest.MonkeyPatch) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with Progress("simulate", 2.0) as progress:
        progress.update(2.0, 2.0)
    assert _screen(terminal.getvalue())[-1].startswith("simulate: 100%")
    terminal.truncate(0)
    terminal.seek(0)
    with pytest.raises(RuntimeError), Progress("simulate", 2.0) as progress:
        progress.update(1.0, 2.0)
        raise RuntimeError("stop")
    assert _screen(terminal.getvalue()) == []
