"""Sensor points from the configuration (docs/model.md S-P1 to S-P3)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import pyuff

from roadheader_twin.cli import main
from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.channels import cantilever_shape, sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.errors import ConfigError


def test_base_configuration_gives_the_seven_channels() -> None:
    channels = sensor_channels(load_config("fp6"))
    assert all(len(c.dofs) == 1 and c.weights == (1.0,) for c in channels)  # each a DOF's column (S-P2)
    assert [c.name for c in channels] == [
        "head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay", "head.alpha"]


def test_a_point_added_by_override_is_a_weighted_sum() -> None:
    config = load_config("fp6", ["sensor_points.mid.ax.x2=0.25", "sensor_points.mid.ax.xh=0.75"])
    mid = sensor_channels(config)[-1]
    assert (mid.name, mid.point, mid.direction, mid.unit) == ("mid.ax", "mid", "+X", "m/s^2")
    rng = np.random.default_rng(3)
    qdd = rng.normal(size=(50, 9))
    state = StateBlock(0, 1e-4, qdd, qdd, qdd, np.zeros((50, 4)), np.zeros((50, 4)), np.zeros(50, np.uint8))
    channels = {c.name: c for c in acceleration_channels(state, 0.0, sensor_channels(config))}
    np.testing.assert_allclose(channels["mid.ax"].data, 0.25 * qdd[:, 3] + 0.75 * qdd[:, 6], rtol=1e-15)
    assert np.array_equal(channels["head.ax"].data, qdd[:, 6])  # a unit weight is the column, bit for bit
    assert config.to_dict()["sensor_points"]["mid.ax"] == {"x2": 0.25, "xh": 0.75}


def test_shell_points_exist_only_with_the_shell() -> None:
    assert "shell.ax" not in [c.name for c in sensor_channels(load_config("fp6"))]
    shell = {c.name: c for c in sensor_channels(load_config("fp6", ["shell.enabled=true"]))}
    assert shell["shell.ay"].dofs == (10,)
    # cutting_arm.ay: 1.2 m back on a 3 m arm, s = 0.6: psi = 0.36 * 2.4 / 2
    assert shell["cutting_arm.ay"].weights == pytest.approx((0.432,), rel=1e-12)
    assert cantilever_shape(0.0, 3.0) == 1.0 and cantilever_shape(3.0, 3.0) == 0.0


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("sensor_points.p.ax.zz=1", "unknown term 'zz'"),
        ("sensor_points.p.ax.xh=true", "expected a number"),
        ("sensor_points.p.q.xh=1", "needs a direction"),
        ("sensor_points.p.ax.body=shell", "beyond the arm"),  # offset 0 is fine, so use a mixed point below
    ],
)
def test_bad_points_are_one_line_config_errors(override: str, message: str) -> None:
    extra = ["sensor_points.p.ax.offset=5"] if "body" in override else []
    with pytest.raises(ConfigError, match=message):
        load_config("fp6", [override, *extra])


def test_mixed_units_are_refused() -> None:
    with pytest.raises(ConfigError, match="mixes DOFs of units"):
        load_config("fp6", ["sensor_points.p.ax.xh=1", "sensor_points.p.ax.phih=1"])


def test_an_added_point_reaches_simulate_compare_and_export_uff(tmp_path: Path) -> None:
    """One line of configuration: the simulate folder, compare's statistics and the UFF file all carry it."""
    out = tmp_path / "run"
    point = ["--set", "sensor_points.mid.ax.x2=0.5", "--set", "sensor_points.mid.ax.xh=0.5"]
    assert main(["simulate", "--duration", "0.5", "--seed", "2", "--out", str(out), "--no-bag", *point]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert "mid.ax" in json.dumps(summary)
    assert main(["compare", str(out), "--reference", "paper", "--out", str(tmp_path / "cmp")]) == 0
    stats = json.loads((tmp_path / "cmp" / "stats.json").read_text())
    rows = {row["channel"]: row for row in stats["stats"]}
    assert list(rows)[-1] == "mid.ax"
    uff = tmp_path / "run.uff"
    assert main(["export-uff", str(out), "--out", str(uff), "--no-psd"]) == 0
    names = [d["id1"] for d in pyuff.UFF(str(uff)).read_sets()]
    assert names[-1] == "mid.ax" and len(names) == 8
    data = np.load(out / "timeseries.npz")
    mid = np.asarray(pyuff.UFF(str(uff)).read_sets()[-1]["data"])
    twin = 0.5 * data["qdd"][:, 3] + 0.5 * data["qdd"][:, 6]
    assert mid.shape[0] <= twin.shape[0]
    np.testing.assert_allclose(mid, twin[-mid.shape[0]:], rtol=1e-6, atol=1e-9 * np.abs(twin).max())
