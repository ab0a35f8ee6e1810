"""compare / export-uff of a run folder that holds no record to analyse: one line, exit 2, nothing written
(issue 15 §2): a diverged run, arrays all NaN, one sample, fewer samples after the warm-up than a spectrum needs;
and a UFF 58b reference whose byte count is off."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from roadheader_twin.cli import main
from roadheader_twin.core.channels import Channel
from roadheader_twin.io.lms.uff import write_uff

STATE_KEYS = ("t", "q", "qd", "qdd", "bearing_force", "head_load", "newton_iterations")
Edit = Callable[[str, np.ndarray[Any, Any]], np.ndarray[Any, Any]]


def _copy_with(src: Path, dst: Path, edit: Edit, summary: dict[str, Any] | None = None) -> Path:
    """A copy of a simulate folder (no bag) whose timeseries.npz arrays went through `edit`."""
    dst.mkdir()
    shutil.copy(src / "config.yaml", dst)
    data = json.loads((src / "summary.json").read_text())
    data.update(summary or {})
    (dst / "summary.json").write_text(json.dumps(data))
    with np.load(src / "timeseries.npz") as arrays:
        np.savez(dst / "timeseries.npz", **{key: edit(key, arrays[key]) for key in arrays.files})
    return dst


def _nan(key: str, a: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    return np.full_like(a, np.nan) if key in ("q", "qd", "qdd") else a


def _first(n: int) -> Edit:
    return lambda key, a: a[:n] if key in STATE_KEYS else a


RUN_RATE = 1e4  # Hz, the rotor output rate of short_run
CASES: list[tuple[str, Edit, dict[str, Any] | None, str]] = [
    ("diverged", _first(1), {"diverged": "simulation diverged at t = 0.000025 s, DOF x1: Newton did not converge"},
     "summary.json: the run diverged (simulation diverged at t = 0.000025 s, DOF x1"),
    ("all NaN", _nan, None, "channel head.ax: 3001 of 3001 samples are NaN or infinite"),
    ("one sample", _first(1), None, "0 sample(s) after the warm-up, at least 64 needed"),
    ("cut after the warm-up", _first(int(0.5 * RUN_RATE) + 11), None, "11 sample(s) after the warm-up"),
]


@pytest.mark.parametrize(("edit", "summary", "text"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
@pytest.mark.parametrize("command", ["compare", "export-uff"])
def test_no_record_to_analyse(
    short_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str, edit: Edit,
    summary: dict[str, Any] | None, text: str,
) -> None:
    run_dir = _copy_with(short_run, tmp_path / "run", edit, summary)
    out = tmp_path / ("report" if command == "compare" else "twin.uff")
    assert main([command, str(run_dir), "--out", str(out)]) == 2
    lines = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert len(lines) == 1 and text in lines[0] and str(run_dir) in lines[0], lines
    assert not out.exists()


def test_the_record_rules_pass_a_whole_run(short_run: Path, tmp_path: Path) -> None:
    """The same copy, unedited, compares (the refusals above are the edits, not the copying)."""
    run_dir = _copy_with(short_run, tmp_path / "run", lambda _key, a: a)
    assert main(["export-uff", str(run_dir), "--out", str(tmp_path / "twin.uff"), "--no-psd"]) == 0


@pytest.mark.parametrize("factor", [1000.0, 0.001])
def test_a_58b_reference_whose_byte_count_is_off(
    short_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], factor: float
) -> None:
    data = np.random.default_rng(5).normal(size=8192)
    path = write_uff(tmp_path / "m.uff", [Channel("CH01", "pt", "+X", "m/s^2", 2048.0, 0.0, data)], binary=True)
    raw = path.read_bytes()
    line = raw.split(b"\n")[1]
    assert line.startswith(b"    58b") and int(line[31:43]) == 8192 * 8
    path.write_bytes(raw.replace(line, line[:31] + b"%12d" % int(8192 * 8 * factor) + line[43:], 1))
    out = tmp_path / "report"
    assert main(["compare", str(short_run), "--reference", str(path), "--map", "head.ax=CH01", "--out", str(out)]) == 2
    lines = [x for x in capsys.readouterr().err.splitlines() if x.strip()]
    assert len(lines) == 1 and f"58b header says {int(8192 * 8 * factor)} bytes of data" in lines[0], lines
    assert not out.exists()
