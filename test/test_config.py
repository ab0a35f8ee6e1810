"""Configuration loading: every value of Table 1 and MODEL.md, overlays, overrides and clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from roadheader_twin.config import SCHEMA, config_dir, load_config, yaml_load
from roadheader_twin.errors import ConfigError

TABLES = Path(__file__).resolve().parents[1] / "roadheader_twin" / "data" / "paper_tables.yaml"


def test_every_table_1_value_is_in_the_base_configuration() -> None:
    table = yaml_load(TABLES.read_text())["table1_xtr06_260"]
    c = load_config("fp6")
    pairs = {
        "spline_teeth_z": c.rotor.spline_teeth, "spline_mesh_stiffness_kgc_Nm_per_rad": c.rotor.kgc,
        "spline_mesh_damping_ratio": c.rotor.xi_gc, "spindle_mass_m1_kg": c.rotor.m1,
        "spindle_mass_m2_kg": c.rotor.m2, "spindle_inertia_I1_kgm2": c.rotor.I1,
        "spindle_inertia_I2_kgm2": c.rotor.I2, "spindle_bending_stiffness_kb_N_per_m": c.rotor.kb,
        "spindle_torsional_stiffness_kt_Nm_per_rad": c.rotor.kt, "spindle_damping_ratio": c.rotor.xi_spindle,
        "picks": c.head.lines * c.head.helices, "helices": c.head.helices, "head_mass_mh_kg": c.rotor.mh,
        "head_inertia_Ih_kgm2": c.rotor.Ih, "head_stiffness_printed_as_torsional": c.rotor.kh,
        "bearing_contact_stiffness_kc1": c.bearings.b1.kc, "bearing_contact_stiffness_kc2": c.bearings.b2.kc,
        "bearing_clearance_gamma01_m": c.bearings.b1.clearance,
        "bearing_clearance_gamma02_m": c.bearings.b2.clearance, "bearing_damping_ratio": c.rotor.xi_bearing,
        "bearing_rollers_Nb1": c.bearings.b1.n_rollers, "bearing_rollers_Nb2": c.bearings.b2.n_rollers,
    }
    assert set(pairs) == set(table)
    for key, value in pairs.items():
        assert value == pytest.approx(table[key]), key


def test_conditions_and_overrides() -> None:
    fp6, fp10 = load_config("fp6"), load_config("fp10")
    assert (fp6.condition, fp6.drive.speed_rpm, fp6.load.V_Z, fp6.load.k_Y) == ("fp6", 55.0, 0.5, 0.8)
    assert (fp10.condition, fp10.drive.speed_rpm, fp10.load.V_Z, fp10.load.k_Y) == ("fp10", 27.0, 0.6, 1.0)
    changed = load_config("fp6", ["load.V_Z=0.4", "head.layout=uniform", "load.alpha=50"])
    assert changed.load.V_Z == 0.4 and changed.head.layout == "uniform" and changed.load.alpha == 50.0
    assert fp6.load.alpha is None  # auto: A-L6
    assert fp6.to_dict()["load"]["alpha"] == "auto"


def test_every_documented_key_has_unit_and_range() -> None:
    text = (config_dir() / "xtr260.yaml").read_text()
    for key, (_, field) in SCHEMA.items():
        if key == "condition":
            continue
        assert key.rsplit(".", 1)[1] + ":" in text, key
        meta = field.metadata
        assert meta["choices"] or meta["lo"] is not None, key


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (["load.V_Z=1.5"], "--set load.V_Z=1.5: load.V_Z = 1.5: out of range, allowed [0, 1]"),
        (["load.V_Z=-0.1"], "out of range, allowed [0, 1]"),
        (["load.foo=1"], "unknown key 'load.foo'"),
        (["lod.V_Z=1"], "unknown key 'lod.V_Z'"),
        (["rotor.m1=heavy"], "rotor.m1 = 'heavy': expected a number in (0, inf] kg"),
        (["rotor.m1=0"], "out of range, allowed (0, inf] kg"),
        (["rotor.spline_teeth=4.5"], "expected a whole number"),
        (["rotor.m1=true"], "expected a number"),
        (["head.layout=spiral"], "expected one of helical, uniform"),
        (["load.rho_mode=3"], "expected text"),
        (["integrator.dt=3e-5"], "must divide load.dt"),
        (["head.engaged_to_deg=-60"], "must exceed head.engaged_from_deg"),
        (["load=3"], "load is a section, not a value"),
        (["V_Z"], "expected KEY=VALUE"),
        (["load.alpha=.nan"], "out of range"),
    ],
)
def test_bad_overrides_give_one_clear_line(overrides: list[str], expected: str) -> None:
    with pytest.raises(ConfigError) as caught:
        load_config("fp6", overrides)
    message = str(caught.value)
    assert expected in message and "\n" not in message


def test_bad_files_name_the_file(tmp_path: Path) -> None:
    base = config_dir() / "xtr260.yaml"
    cases = {
        "broken.yaml": ("rotor: [1, 2\n", "is not valid YAML"),
        "list.yaml": ("- 1\n- 2\n", "top level must be a mapping"),
        "typo.yaml": ("rotor:\n  mass1: 3\n", "unknown key 'rotor.mass1'"),
        "range.yaml": ("bearings:\n  b1:\n    clearance: -1.0e-5\n", "bearings.b1.clearance = -1e-05"),
    }
    for name, (text, expected) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(ConfigError) as caught:
            load_config(files=[base, path])
        assert str(path) in str(caught.value) and expected in str(caught.value), name
    with pytest.raises(ConfigError, match=r"required key rotor\.m1 is missing"):
        load_config(files=[_without(base, tmp_path)])
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(files=[tmp_path / "absent.yaml"])
    with pytest.raises(ConfigError, match="expected one of fp6, fp10 or a YAML file"):
        load_config("fp7")


def _without(base: Path, tmp_path: Path) -> Path:
    data = yaml_load(base.read_text())
    del data["rotor"]["m1"]
    path = tmp_path / "no_m1.yaml"
    path.write_text(yaml.safe_dump(data))
    return path
