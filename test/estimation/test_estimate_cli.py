"""`roadheader-twin estimate` on a twin run: its files, its validation against the truth, its bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from twin_cli import run_twin


@pytest.fixture(scope="module")
def twin_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("est") / "run"
    done = run_twin("simulate", "--condition", "fp6", "--set", "shell.enabled=true", "--duration", "6",
                    "--seed", "31", "--no-bag", "--out", str(out), timeout=900)
    assert done.returncode == 0, done.stderr
    return out


def test_estimate_of_a_twin_run(twin_run: Path, tmp_path: Path) -> None:
    import json

    done = run_twin("estimate", str(twin_run), "--out", str(tmp_path / "e"), timeout=900)
    assert done.returncode == 0, done.stderr
    with np.load(tmp_path / "e" / "estimate.npz") as data:
        n = data["t"].shape[0]
        assert data["force"].shape == (n, 3) and data["force_std"].shape == (n, 3)
        assert data["bearing_force"].shape == (n, 4) and data["bearing_force_std"].shape == (n, 4)
        assert data["rock_f"].shape == (n,)
        assert np.all(data["force_std"] > 0)
    summary = json.loads((tmp_path / "e" / "summary.json").read_text())
    assert set(summary["bearing_life"]) == {"b1", "b2"}
    v = summary["validation"]
    for axis in ("Fx", "Fy"):  # the study: 0.89-0.99 over 8 s records (docs/estimation.md)
        assert v["force"][axis]["correlation"] > 0.85
    for name in ("Fx1", "Fy1", "Fx2", "Fy2"):
        assert abs(v["bearing_force"][name]["rms_ratio_minus_1"]) < 0.15
    for bearing in ("b1", "b2"):
        assert abs(v["life"][bearing]["ratio_minus_1"]) < 0.10
    assert (tmp_path / "e" / "report.html").stat().st_size > 10_000


@pytest.mark.parametrize(("args", "what"), [
    (["--channels", "shell.az"], "--channels shell.az"),
    (["--channels", ","], "--channels"),
    (["--noise-fraction", "-1"], "--noise-fraction"),
])
def test_bad_input_is_one_line(twin_run: Path, tmp_path: Path, args: list[str], what: str) -> None:
    done = run_twin("estimate", str(twin_run), *args, "--out", str(tmp_path / "e"), timeout=600)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and what in lines[0], done.stderr
