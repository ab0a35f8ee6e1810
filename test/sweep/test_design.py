"""Seeds, --grid and --sample parsing, validation and the run table: exact points, stable keys, one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from roadheader_twin.sweep.design import (
    DesignError,
    SweepSettings,
    build_design,
    build_table,
    design_from_points,
    parse_seeds,
    run_key,
)


def test_seed_lists_ranges_and_order() -> None:
    assert parse_seeds("1-5") == (1, 2, 3, 4, 5)
    assert parse_seeds("7,3,3-5") == (7, 3, 4, 5)
    assert len(parse_seeds("1-1000")) == 1000
    for bad in ("5-1", "a", "1-", "-3", "1,,2", str(2**31)):
        with pytest.raises(DesignError, match="--seeds"):
            parse_seeds(bad)


def test_grid_is_the_full_product_in_the_order_given() -> None:
    design = build_design("fp6", (), grid=["rotor.xi_h=0.03,0.05,0.07", "load.rho_mode=ou,uniform"])
    assert design.keys == ("rotor.xi_h", "load.rho_mode")
    assert [dict(p) for p in design.points] == [
        {"rotor.xi_h": x, "load.rho_mode": m} for x in (0.03, 0.05, 0.07) for m in ("ou", "uniform")
    ]
    ints = build_design("fp6", (), grid=["rotor.spline_teeth=48,49"])
    assert [dict(p)["rotor.spline_teeth"] for p in ints.points] == [48, 49]


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_samples_are_reproducible_and_inside_the_ranges(method: str) -> None:
    args = {"sample": ["rotor.xi_h=0.02:0.08", "load.V_Z=0.1:0.4"], "samples": 16, "method": method}
    first, second = build_design("fp6", (), **args), build_design("fp6", (), **args)  # type: ignore[arg-type]
    assert first.points == second.points and len(first.points) == 16
    values = np.array([[v for _, v in p] for p in first.points])
    assert np.all(values[:, 0] >= 0.02) and np.all(values[:, 0] <= 0.08)
    assert np.all(values[:, 1] >= 0.1) and np.all(values[:, 1] <= 0.4)
    # both designs put exactly one point in each of the 16 equal strata of every axis (LHS by construction,
    # a scrambled Sobol' sequence of 2^4 points as a (0, 4, 2)-net in base 2)
    for column, (lo, hi) in enumerate(((0.02, 0.08), (0.1, 0.4))):
        strata = np.floor((values[:, column] - lo) / (hi - lo) * 16).astype(int)
        assert sorted(strata.tolist()) == list(range(16))


def test_sensitivity_design_is_saltelli_n_times_d_plus_2() -> None:
    design = build_design("fp6", (), sample=["rotor.xi_h=0.02:0.08", "load.V_Z=0.1:0.4"], samples=8,
                          sensitivity=True)
    assert design.method == "saltelli" and len(design.points) == 8 * (2 + 2)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"grid": ["rotor.xi_hh=0.1"]},
         "--grid rotor.xi_hh=0.1: unknown configuration key 'rotor.xi_hh' (did you mean rotor.xi_h?)"),
        ({"grid": ["rotor.xi_h=0.1,2"]}, "--grid rotor.xi_h=0.1,2: rotor.xi_h = 2: out of range, allowed [0, 1]"),
        ({"grid": ["rotor.xi_h"]}, "--grid 'rotor.xi_h': expected KEY=v1,v2,..."),
        ({"grid": ["load.rho_mode=ou,brown"]},
         "--grid load.rho_mode=ou,brown: load.rho_mode = 'brown': expected one of ou, uniform"),
        ({"grid": ["rotor.xi_h=0.1,0.1"]}, "a value is listed twice"),
        ({"sample": ["rotor.xi_h=0.1:0.05"], "samples": 4}, "LO = 0.1 must be smaller than HI = 0.05"),
        ({"sample": ["rotor.xi_h=0.1:1.5"], "samples": 4}, "rotor.xi_h = 1.5: out of range, allowed [0, 1]"),
        ({"sample": ["rotor.xi_h=0.1:x"], "samples": 4}, "expected LO:HI with two numbers"),
        ({"sample": ["rotor.spline_teeth=10:20"], "samples": 4},
         "is not a continuous number; list its values with --grid"),
        ({"sample": ["rotor.xi_h=0.02:0.08"]}, "--sample needs --samples N"),
        ({"samples": 4}, "--samples needs at least one --sample"),
        ({"sample": ["head.engaged_to_deg=-100:100"], "samples": 4}, "head.engaged_to_deg = -100 must exceed"),
        ({"grid": ["rotor.xi_h=0.1"], "sample": ["rotor.xi_h=0.1:0.2"], "samples": 2},
         "rotor.xi_h is given more than once"),
        ({"sample": ["rotor.xi_h=0.02:0.08"], "samples": 6, "sensitivity": True}, "needs a power of 2"),
        ({"grid": ["rotor.xi_h=0.1"], "sensitivity": True}, "--sensitivity needs --sample ranges"),
    ],
)
def test_bad_design_is_one_precise_line(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(DesignError) as caught:
        build_design("fp6", (), **kwargs)  # type: ignore[arg-type]
    text = str(caught.value)
    assert message in text and "\n" not in text


def test_run_keys_are_stable_and_distinct() -> None:
    settings = SweepSettings("fp6", (), 1.0, True, None, "digest")
    params = (("rotor.xi_h", 0.05),)
    assert run_key(settings, params, 1) == run_key(SweepSettings("fp6", (), 1.0, True, None, "digest"), params, 1)
    others = {
        run_key(settings, params, 2),
        run_key(settings, (("rotor.xi_h", 0.0500001),), 1),
        run_key(SweepSettings("fp6", (), 2.0, True, None, "digest"), params, 1),
        run_key(SweepSettings("fp6", ("load.V_Z=0.3",), 1.0, True, None, "digest"), params, 1),
        run_key(SweepSettings("fp6", (), 1.0, True, None, "edited"), params, 1),
    }
    assert run_key(settings, params, 1) not in others and len(others) == 5


def test_table_is_point_major_and_extending_seeds_keeps_keys() -> None:
    design = build_design("fp6", (), grid=["rotor.xi_h=0.03,0.05"])
    settings = SweepSettings("fp6", (), 1.0, True, None, "d")
    short, long = build_table(settings, design, [1, 2]), build_table(settings, design, [1, 2, 3])
    assert [(r.run_id, r.point, r.seed) for r in short.runs] == [(0, 0, 1), (1, 0, 2), (2, 1, 1), (3, 1, 2)]
    assert {r.run_key for r in short.runs} <= {r.run_key for r in long.runs}


def test_explicit_parameter_sets_are_validated() -> None:
    sets = [{"rotor.xi_h": 0.03, "load.V_Z": 0.3}, {"rotor.xi_h": 0.05, "load.V_Z": 0.2}]
    design = design_from_points("fp6", (), sets)
    assert design.keys == ("rotor.xi_h", "load.V_Z") and len(design.points) == 2
    with pytest.raises(DesignError, match=r"parameter set 1: rotor.xi_h=3.0: rotor.xi_h = 3.0: out of range"):
        design_from_points("fp6", (), [{"rotor.xi_h": 0.03}, {"rotor.xi_h": 3.0}])
    with pytest.raises(DesignError, match=r"parameter set 0: has keys \[.rotor.xi_h.\], expected"):
        design_from_points("fp6", (), [{"rotor.xi_h": 0.03}, {"load.V_Z": 0.2}])


def test_the_channels_are_the_union_of_the_points_sensor_channels() -> None:
    """A sweep's channel set (its columns) comes from the configuration of every design point: an added
    sensor point and the shell's points join; a point without the shell simply lacks those."""
    plain = build_design("fp6", ())
    assert plain.channel_names == (
        "head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay", "head.alpha")
    grid = build_design("fp6", ("sensor_points.mid.ay.y2=1.0",), grid=["shell.enabled=false,true"])
    assert grid.channel_names == (*plain.channel_names, "mid.ay", "shell.ax", "shell.ay", "cutting_arm.ay")
    assert grid.describe()["channels"] == list(grid.channel_names)
    units = {c.name: c.unit for c in grid.channels}
    assert units["head.alpha"] == "rad/s^2" and units["cutting_arm.ay"] == "m/s^2"
    explicit = design_from_points("fp6", ("shell.enabled=true",), [{"rotor.xi_h": 0.03}])
    assert "shell.ax" in explicit.channel_names
