"""Calibrating the boom's modes (shell.boom, docs/model.md S-B1): Table 3 frequency entries, the fitted keys,
and the Table 3 matching report of calibrate/check.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.analysis.peaks import PAPER_BIN_HZ
from roadheader_twin.calibrate.check import Table3Check, table3_check
from roadheader_twin.calibrate.errors import CalibrationError
from roadheader_twin.calibrate.objective import entries_of, reference_sigma
from roadheader_twin.calibrate.parameters import fit_parameters
from roadheader_twin.calibrate.targets import PAPER, load_targets, mode_targets
from roadheader_twin.calibrate.task import evaluate_features
from roadheader_twin.core.config import load_config
from roadheader_twin.core.config.boom_modes import loaded_mode_frequencies
from roadheader_twin.sweep.design import RunSpec, SweepSettings

BOOM = ("shell.enabled=true", "shell.boom.enabled=true")
BIN = PAPER_BIN_HZ["fp6"]


def test_modes_pair_with_the_nearest_table3_points_of_their_plane() -> None:
    config = load_config("fp6", list(BOOM))
    start = loaded_mode_frequencies(config)
    assert start["slew"] == pytest.approx(2.76, abs=0.01) and start["bend_y"] == pytest.approx(9.64, abs=0.01)
    targets = {m.name: m for m in mode_targets(config)}
    # 0.8 and 1.9 Hz lie within one bin of f_r = 0.917 and 2 f_r: the load's lines, no mode is fitted to them
    assert {n: m.target_hz for n, m in targets.items()} == {"slew": 3.4, "bend_x": 9.0, "lift": 3.4, "bend_y": 9.0}
    assert targets["bend_y"].sigma_ln == pytest.approx(0.5 * BIN / 9.0)
    lower = load_config("fp6", [*BOOM, "shell.boom.bend_x_hz=9.5"])  # loaded ~8 Hz: the 8 Hz point is nearer
    assert {m.name: m.target_hz for m in mode_targets(lower)}["bend_x"] == 8.0
    assert mode_targets(load_config("fp6", ["shell.enabled=true"])) == ()


def test_frequency_entries_carry_half_a_bin_as_sigma() -> None:
    config = load_config("fp6", list(BOOM))
    targets = load_targets(config, PAPER, {}, 20.0)
    modes = [e for e in entries_of(targets) if e.kind == "mode_hz"]
    assert [e.channel for e in modes] == ["boom.slew", "boom.bend_x", "boom.lift", "boom.bend_y"]
    assert modes[0].target_ln == pytest.approx(math.log(3.4))
    assert targets.feature_spec().boom_modes == ("slew", "bend_x", "lift", "bend_y")

    class _Problem:  # reference_sigma reads the entries, the targets' kind and, for files, record lengths
        entries = entries_of(targets)

    _Problem.targets = targets  # type: ignore[attr-defined]
    sigma = reference_sigma(_Problem, np.zeros(len(_Problem.entries)))  # type: ignore[arg-type]
    assert sigma[-1] == pytest.approx(0.5 * BIN / 9.0) and sigma[0] == pytest.approx(0.05)  # shell.ax rms


def test_the_worker_reports_the_modes_loaded_frequencies() -> None:
    targets = load_targets(load_config("fp6", list(BOOM)), PAPER, {}, 2.0)
    settings = SweepSettings("fp6", BOOM, 2.0, True, None, "")
    row = evaluate_features(targets.feature_spec(), settings, RunSpec(0, 0, 1, (("shell.boom.bend_y_hz", 10.0),), "k"))
    assert row["status"] == "ok", row["reason"]
    expected = loaded_mode_frequencies(load_config("fp6", [*BOOM, "shell.boom.bend_y_hz=10"]))
    assert expected["bend_y"] < expected["bend_x"]  # the run's own parameter set
    assert row["boom.bend_y.mode_hz"] == pytest.approx(expected["bend_y"], rel=1e-12)


def test_fitted_keys_follow_the_structure() -> None:
    lumped = {p.key for p in fit_parameters(load_config("fp6", ["shell.enabled=true"]), [])}
    assert {"shell.m_s", "shell.k_s", "shell.xi_s"} <= lumped and not any(k.startswith("shell.boom") for k in lumped)
    modal = {p.key for p in fit_parameters(load_config("fp6", [*BOOM, "shell.boom.slew_hz=0"]), [])}
    assert not {"shell.m_s", "shell.k_s", "shell.xi_s"} & modal
    assert {"shell.boom.bend_x_hz", "shell.boom.lift_xi", "shell.boom.bend_y_hz"} <= modal
    assert "shell.boom.slew_hz" not in modal and "shell.boom.slew_xi" not in modal  # a mode left out
    with pytest.raises(CalibrationError, match=r"no effect while shell\.boom\.enabled is true"):
        fit_parameters(load_config("fp6", list(BOOM)), ["shell.k_s"])
    with pytest.raises(CalibrationError, match=r"no effect while shell\.boom\.enabled is false"):
        fit_parameters(load_config("fp6", ["shell.enabled=true"]), ["shell.boom.bend_y_hz"])


def test_table3_check_explains_a_point_only_within_one_bin() -> None:
    """The matching report on a short run of the lumped shell: every point is matched within a bin or not at all,
    each twin peak explains one point, and every point is either explained or listed as not."""
    checks = table3_check("fp6", [1], 8.0, ["shell.enabled=true"])
    assert [c.channel for c in checks] == ["shell.ax", "shell.ay", "cutting_arm.ay"]
    for check in checks:
        assert isinstance(check, Table3Check) and len(check.matches) == 7
        twins = [m.twin.frequency for m in check.matches if m.twin is not None]
        assert len(twins) == len(set(twins)) == len(check.explained_hz)
        for m in check.matches:
            assert m.twin is None or abs(m.twin.frequency - m.reference.frequency) <= BIN
        assert sorted(check.explained_hz + check.unexplained_hz) == sorted(p[0] for p in _points(check.channel))


def _points(channel: str) -> list[tuple[float, float]]:
    from roadheader_twin.analysis.reference import paper_tables

    name = {"shell.ax": "cutting_head_x", "shell.ay": "cutting_head_y", "cutting_arm.ay": "cutting_arm_y"}[channel]
    return [(float(f), float(db)) for f, db in paper_tables()["experiment"]["table3_psd_points_Hz_dB"][name]]
