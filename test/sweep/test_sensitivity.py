"""Sobol indices: SALib's analysis on the sweep's own design and rows (a known function), and a real CLI run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from sweep_helpers import twin

from roadheader_twin.sweep.design import SweepSettings, build_design, build_table
from roadheader_twin.sweep.sensitivity import sobol_indices
from roadheader_twin.sweep.store import read_runs
from roadheader_twin.sweep.task import empty_row


def test_indices_of_an_additive_function_follow_its_variances() -> None:
    # y = 4 * xi_h + 1 * V_Z on xi_h in [0, 1], V_Z in [0, 1]: Var = 16/12 + 1/12, so S1 = ST = 16/17 and 1/17
    design = build_design("fp6", (), sample=["rotor.xi_h=0:1", "load.V_Z=0:1"], samples=1024, sensitivity=True)
    table = build_table(SweepSettings(), design, [1])
    rows = []
    for spec in table.runs:
        row = empty_row(spec, "ok", "")
        x = spec.param_dict()
        for channel in design.channel_names:
            row[f"{channel}.rms"] = 4.0 * x["rotor.xi_h"] + x["load.V_Z"]
        rows.append(row)
    result = sobol_indices(table, rows)
    indices = result["channels"]["head.ax"]
    assert indices["rotor.xi_h"]["S1"] == pytest.approx(16 / 17, abs=0.03)
    assert indices["rotor.xi_h"]["ST"] == pytest.approx(16 / 17, abs=0.03)
    assert indices["load.V_Z"]["S1"] == pytest.approx(1 / 17, abs=0.02)
    assert 0 < indices["load.V_Z"]["S1_conf"] < 0.05 and result["confidence"] == 0.95


def test_a_point_without_an_ok_run_is_reported_not_guessed() -> None:
    design = build_design("fp6", (), sample=["rotor.xi_h=0:1"], samples=2, sensitivity=True)
    table = build_table(SweepSettings(), design, [1])
    rows = [empty_row(spec, "ok" if spec.run_id else "diverged", "") for spec in table.runs]
    assert sobol_indices(table, rows) == {"error": "design point 0 has no ok run: Sobol indices need every point"}


def test_cli_sensitivity_and_kept_timeseries(tmp_path: Path) -> None:
    out = tmp_path / "sens"
    done = twin("sweep", "--sample", "rotor.xi_h=0.02:0.1", "--sample", "load.V_Z=0.1:0.4", "--samples", "2",
                "--sensitivity", "--seeds", "1", "--duration", "1", "--workers", "2", "--keep-timeseries",
                "--out", str(out))
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["design"]["method"] == "saltelli" and summary["runs"]["ok"] == 2 * (2 + 2)
    indices = summary["sensitivity"]["channels"]["head.ay"]
    assert set(indices) == {"rotor.xi_h", "load.V_Z"}
    assert all(np.isfinite(v[name]) for v in indices.values() for name in ("S1", "S1_conf", "ST", "ST_conf"))
    assert "Sobol indices" in (out / "report.html").read_text()
    for row in read_runs(out):
        with np.load(out / row["timeseries"]) as data:
            assert data["qdd"].shape[1] == 9 and float(data["warmup_s"]) == 0.5
