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


def test_rock_table_gives_rock_f(twin_run: Path, tmp_path: Path) -> None:
    """A table whose f = 6 row is the fp6 twin's feature level (a 6 s fp6 run: between the rows of f = 4 and
    f = 10 with twice the level) puts f near 6, narrow, 'medium' most likely; a broken table is one line."""
    import json

    table = {"f": [4.0, 6.0, 10.0], "names": ["Fx_band_rms", "Fy_band_rms"],
             "mean": [[7.0e3, 8.3e3], [1.39e4, 1.66e4], [3.76e4, 4.36e4]],
             "std": [[1.0e3, 2.3e3], [1.05e3, 2.3e3], [5.3e3, 6.5e3]]}
    (tmp_path / "t.json").write_text(json.dumps(table))
    done = run_twin("estimate", str(twin_run), "--rock-table", str(tmp_path / "t.json"), "--out",
                    str(tmp_path / "e"), timeout=900)
    assert done.returncode == 0, done.stderr
    rock = json.loads((tmp_path / "e" / "summary.json").read_text())["rock"]
    assert abs(rock["rock_f"] - 6.0) < 1.0 and rock["rock_f_std"] < 1.0
    assert rock["class_probability"][1] == max(rock["class_probability"])
    with np.load(tmp_path / "e" / "estimate.npz") as data:
        assert np.isnan(data["rock_f"][0]) and np.isfinite(data["rock_f"][-1])
    (tmp_path / "bad.json").write_text("{\"f\": [6, 4]}")
    bad = run_twin("estimate", str(twin_run), "--rock-table", str(tmp_path / "bad.json"), "--out",
                   str(tmp_path / "e2"), timeout=900)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "rock table" in bad.stderr
