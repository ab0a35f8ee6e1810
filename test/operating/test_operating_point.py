"""The operating point (S-O1..S-O4), its schedule (S-O5) and scenario files (S-O6): exact at the conditions'
points, the head angle the integral of w, bad scenarios refused in one line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from twin_cli import run_twin

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.loads import load_model, operating_schedule
from roadheader_twin.core.model.operating import OperatingPoint, point_config, shape_coefficients
from roadheader_twin.core.model.rotor import build_rotor
from roadheader_twin.core.model.scenario import (
    ScenarioStep,
    apply_scenario,
    parse_scenario,
    read_scenario,
    scenario_of_changes,
    scenario_yaml,
)
from roadheader_twin.core.model.schedule import ScheduleError
from roadheader_twin.errors import ConfigError


@pytest.mark.parametrize("condition", ["fp6", "fp10"])
def test_condition_point_gives_the_condition_exactly(condition: str) -> None:
    """At its own point the schedule's load quantities are the fixed-point model's, bit for bit (S-O4)."""
    config = load_config(condition)
    model, rotor = load_model(config), build_rotor(config)
    loads = operating_schedule(config).loads(0, 3)
    assert (loads.omega == model.kin.omega).all() and (loads.h_max == model.kin.h_max).all()
    assert (loads.mean_torque == model.mean_torque).all() and (loads.z_ref == model.z_ref).all()
    assert (loads.alpha == model.alpha).all() and (loads.k_y == model.k_y).all()
    assert (loads.v_z == config.load.V_Z).all() and (loads.v_y == config.load.V_Y).all()
    assert (loads.motor_damping == rotor.motor_damping).all()


def test_rock_law_joins_fp6_to_fp10() -> None:
    """k_Y, V_Z, V_Y move from fp6's to fp10's values along f (S-O3), held beyond, --set values respected."""
    fp6 = load_config("fp6")
    assert np.allclose([float(v) for v in shape_coefficients(fp6, 10.0)], [1.0, 0.6, 0.6], rtol=0, atol=1e-15)
    assert np.allclose([float(v) for v in shape_coefficients(fp6, 8.0)], [0.9, 0.55, 0.55], rtol=0, atol=1e-15)
    assert [float(v) for v in shape_coefficients(fp6, 20.0)] == [float(v) for v in shape_coefficients(fp6, 10.0)]
    custom = load_config("fp6", ["load.k_Y=0.7"])
    assert float(shape_coefficients(custom, 6.0)[0]) == 0.7
    moved = point_config(fp6, OperatingPoint(27.0, 1.0, 10.0))
    fp10 = load_config("fp10")
    assert (moved.drive, moved.load.rock_f) == (fp10.drive, fp10.load.rock_f)
    assert abs(moved.load.k_Y - fp10.load.k_Y) < 1e-15 and abs(moved.load.V_Z - fp10.load.V_Z) < 1e-15
    assert OperatingPoint(55, 1.5, 6).sigma_c_mpa == 60.0 and OperatingPoint.rock_f_of_sigma_c(100.0) == 10.0


def test_power_rock_law_continues_the_anchors() -> None:
    """S-O7 (load.rock_law = power): S-O3's line inside [6, 10]; outside, each coefficient is the power law
    through both anchors (v(f)/v(6) = (f/6)^a, a = ln(v10/v6)/ln(10/6)), continuous at the anchors, rising,
    held beyond [3, 15], within MODEL.md's quoted ranges; the default (held) unchanged."""
    held, power = load_config("fp6"), load_config("fp6", ["load.rock_law=power"])
    assert held.load.rock_law == "held"
    for f in (6.0, 7.5, 8.0, 10.0):
        assert [float(v) for v in shape_coefficients(power, f)] == [float(v) for v in shape_coefficients(held, f)]
    a_k, a_v = math.log(1.0 / 0.8) / math.log(10 / 6), math.log(0.6 / 0.5) / math.log(10 / 6)
    k_y, v_z, v_y = (float(v) for v in shape_coefficients(power, 4.0))
    assert k_y == pytest.approx(0.8 * (4 / 6) ** a_k, rel=1e-12)
    assert v_z == pytest.approx(0.5 * (4 / 6) ** a_v, rel=1e-12)
    assert v_y == v_z
    assert float(shape_coefficients(power, 12.0)[0]) == pytest.approx(1.0 * 1.2**a_k, rel=1e-12)
    for f in (6.0, 10.0):  # continuous at the anchors
        left, right = (float(shape_coefficients(power, f + d)[0]) for d in (-1e-9, 1e-9))
        assert left == pytest.approx(right, abs=1e-8)
    grid = np.linspace(3.0, 15.0, 121)
    k_grid = shape_coefficients(power, grid)[0]
    assert np.all(np.diff(k_grid) > 0)
    assert float(shape_coefficients(power, 1.0)[0]) == float(k_grid[0])
    assert float(shape_coefficients(power, 25.0)[1]) == float(shape_coefficients(power, 15.0)[1])
    assert float(k_grid[0]) >= 0.59 and float(k_grid[-1]) <= 2.0
    assert float(shape_coefficients(power, 3.0)[1]) >= 0.3 and float(shape_coefficients(power, 15.0)[1]) <= 0.7
    with pytest.raises(ConfigError, match="rock_law"):
        load_config("fp6", ["load.rock_law=cubic"])


def test_head_angle_is_the_integral_of_the_speed() -> None:
    """A 55 -> 27 r/min ramp over 1 s: Theta(t) equals the closed-form integral of w(t) (S-O5)."""
    config = load_config("fp6")
    schedule = operating_schedule(config)
    apply_scenario(schedule, (ScenarioStep(t=0.5, ramp_s=1.0, speed_rpm=27.0),))
    dt, n0, n_ramp = config.load.dt, schedule.changes[0].first_index, schedule.changes[0].ramp_samples
    w0, w1 = 2 * math.pi * 55 / 60, 2 * math.pi * 27 / 60
    t = np.arange(0, n0 + n_ramp + 2000) * dt
    t0, t1 = n0 * dt, (n0 + n_ramp) * dt
    slope = (w1 - w0) / (t1 - t0)
    exact = np.where(t <= t0, w0 * t, w0 * t0 + w0 * (t - t0) + 0.5 * slope * (t - t0) ** 2)
    exact = np.where(t >= t1, w0 * t0 + 0.5 * (w0 + w1) * (t1 - t0) + w1 * (t - t1), exact)
    theta = np.concatenate([schedule.theta(a, min(a + 400, t.size)) for a in range(0, t.size, 400)])
    assert np.max(np.abs(theta - exact)) < 1e-9 * exact[-1]
    assert schedule.point_at(n0 + n_ramp // 2).speed_rpm == pytest.approx(41.0, abs=1e-9)
    assert schedule.point_at(n0 + n_ramp + 5).speed_rpm == 27.0


def test_a_left_out_key_keeps_its_value_and_round_trips(tmp_path: Path) -> None:
    """fp6 -> fp10 in one line; a later step changes only what it names; the YAML reads back the same."""
    config = load_config("fp6")
    scenario = parse_scenario([{"t": 1.0, "ramp_s": 1.0, "speed_rpm": 27, "rock_f": 10, "swing_m_per_min": 1.0},
                               {"t": 3.0, "sigma_c_mpa": 80}], "test")
    schedule = operating_schedule(config)
    changes = apply_scenario(schedule, scenario)
    assert changes[1].target == OperatingPoint(27.0, 1.0, 8.0)
    path = tmp_path / "s.yaml"
    path.write_text(scenario_yaml(scenario_of_changes(config, changes)))
    again = operating_schedule(config)
    assert apply_scenario(again, read_scenario(path)) == changes


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("- {t: 1, speed_rpm: fast}", "scenario[0].speed_rpm = 'fast': expected a number"),
        ("- {t: 1, rpm: 27}", "unknown key 'rpm'"),
        ("- {speed_rpm: 27}", "scenario[0]: t (analysed sim time in s) is missing"),
        ("- {t: 2, speed_rpm: 27}\n- {t: 1, speed_rpm: 30}", "before the step above"),
        ("- {t: 1, speed_rpm: 0}", "speed_rpm = 0: the model runs"),
        ("- {t: 1, ramp_s: -1}", "ramp_s = -1"),
        ("- {t: .nan}", "scenario[0].t = nan"),
        ("[1, 2", "not valid YAML"),
        ("speed: 27", "expected a list of steps or a `scenario:` list"),
    ],
)
def test_bad_scenarios_are_one_line(tmp_path: Path, text: str, expected: str) -> None:
    """Each bad scenario is refused with one line naming the file and the step (ConfigError, exit 2)."""
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        from roadheader_twin.core.model.scenario import check_scenario

        check_scenario(load_config("fp6"), read_scenario(path), str(path))
    message = str(info.value)
    assert expected in message and "\n" not in message and str(path) in message


def test_bad_scenario_on_the_command_line_exits_2(tmp_path: Path) -> None:
    """`simulate --scenario BAD` ends before any work with one line and exit code 2."""
    path = tmp_path / "bad.yaml"
    path.write_text("- {t: 1, speed_rpm: -5}\n")
    done = run_twin("simulate", "--scenario", str(path), "--duration", "0.1", "--out", str(tmp_path / "out"))
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "speed_rpm = -5" in done.stderr
    assert not (tmp_path / "out").exists()


def test_late_changes_are_refused() -> None:
    """A change before the last one, or into samples already computed, is refused with its reason."""
    config = load_config("fp6")
    schedule = operating_schedule(config)
    schedule.add(4000, OperatingPoint(50.0, 1.5, 6.0), 0.0)
    with pytest.raises(ScheduleError, match="before the last change"):
        schedule.add(3000, OperatingPoint(50.0, 1.5, 6.0), 0.0)
    schedule.theta(0, 8000)
    with pytest.raises(ScheduleError, match="already computed"):
        schedule.add(5000, OperatingPoint(45.0, 1.5, 6.0), 0.0)


def test_a_scenario_run_is_the_fixed_run_until_its_first_change() -> None:
    """Bit for bit up to the block before the first change (the condition's factors, the fixed-point loop)."""
    from roadheader_twin.core.simulate import run

    config = load_config("fp6")
    scenario = (ScenarioStep(t=0.23, ramp_s=0.1, speed_rpm=45.0, rock_f=7.0),)
    changed = run(config, 2, 0.5, scenario=scenario)
    fixed = run(config, 2, 0.5)
    first = apply_scenario(operating_schedule(config), scenario)[0].first_index
    block_start = first // 400 * 400  # the rotor's window reaches the change from the block that holds it
    n_out = (block_start - 1) * 10 // 4 + 1  # states up to the last step of the block before
    a, b = changed.state(), fixed.state()
    assert a.q[:n_out].tobytes() == b.q[:n_out].tobytes()
    assert a.q[n_out + 400:].tobytes() != b.q[n_out + 400:].tobytes()
    loads_a = np.concatenate([blk.z_factor for blk in changed.loads])
    loads_b = np.concatenate([blk.z_factor for blk in fixed.loads])
    assert loads_a[:first].tobytes() == loads_b[:first].tobytes()
    assert loads_a[first:].tobytes() != loads_b[first:].tobytes()  # a new draw from the change on (S-O5b)
