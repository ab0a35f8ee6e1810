"""Configuration loading: every value of Table 1 and MODEL.md, overlays, overrides and clear errors."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import pytest
import yaml

from roadheader_twin.core.config import SCHEMA, config_dir, config_from_text, load_config, updated, yaml_load
from roadheader_twin.errors import ConfigError

TABLES = Path(__file__).resolve().parents[2] / "roadheader_twin" / "data" / "paper_tables.yaml"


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
    with pytest.raises(ConfigError, match=r"absent\.yaml: not found"):
        load_config(files=[tmp_path / "absent.yaml"])
    with pytest.raises(ConfigError, match="expected one of fp6, fp10, fp6_paper, fp6_hf, fp6_paper_boom or a YAML"):
        load_config("fp7")


def _without(base: Path, tmp_path: Path) -> Path:
    data = yaml_load(base.read_text())
    del data["rotor"]["m1"]
    path = tmp_path / "no_m1.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _bomb(levels: int, opening: str, tail: str) -> str:
    """A billion-laughs document: anchor a, b, ...: nine references to the previous one, `levels` deep."""
    names = "abcdefghijklmnop"
    closing = "}" if opening == "{" else "]"
    first = ", ".join(f"k{i}: 1" if opening == "{" else "x" for i in range(9))
    text = f"{names[0]}: &{names[0]} {opening}{first}{closing}\n"
    for prev, name in itertools.pairwise(names[:levels]):
        items = ", ".join(f"k{i}: *{prev}" if opening == "{" else f"*{prev}" for i in range(9))
        text += f"{name}: &{name} {opening}{items}{closing}\n"
    return text + tail


@pytest.mark.parametrize(
    ("content", "text"),
    [
        (b"load:\n  V_Z: 0.4\n  V_Y: \xe9\n", "line 3 is not UTF-8 text (byte 24)"),
        (b"load: " + b"[" * 5000 + b"]" * 5000 + b"\n", "line 1 is not valid YAML (nested deeper than 16 levels)"),
        (_bomb(13, "[", "load: {V_Z: *m}\n").encode(), "is not valid YAML (more than 100 aliases)"),
        (_bomb(8, "{", "load: *h\n").encode(), "more than 10000 keys after expanding aliases"),
        (b"load:\n  V_Z: [" + _bomb(8, "[", "").replace("\n", ", ").encode()[:-2] + b"]\n", "load.V_Z = [{'a': ["),
        (b"x" * 1_000_001, "more than a configuration"),
    ],
)
def test_yaml_that_is_no_configuration_is_one_line(tmp_path: Path, content: bytes, text: str) -> None:
    """Non-UTF-8 text, deep nesting, alias bombs (expanded within a limit) and huge files: one ConfigError."""
    path = tmp_path / "overlay.yaml"
    path.write_bytes(content)
    with pytest.raises(ConfigError) as caught:
        load_config(str(path))
    message = str(caught.value)
    assert message.startswith(f"{path}:") and text in message and "\n" not in message and len(message) < 400


def test_a_fifo_or_a_folder_is_not_read(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ConfigError, match=r"pipe\.yaml: not a regular file"):
        load_config(str(fifo))  # would block for ever if it were opened
    (tmp_path / "dir.yaml").mkdir()
    with pytest.raises(ConfigError, match=r"dir\.yaml: not a regular file"):
        load_config(str(tmp_path / "dir.yaml"))


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (["sensor.sample_rate=1e5"], "sensor.sample_rate = 100000 Hz exceeds the rotor output rate"),
        (["integrator.output_every=50"], "exceeds the rotor output rate (integrator.dt * integrator.output_every"
                                         " = 0.00125 s, i.e. 800 Hz)"),
        (["sensor.sample_rate=10000", "sensor.cutoff_ratio=0.5"], "must lie below the Nyquist frequency 5000 Hz"),
        (["sensor.imu_rate=4096"], "sensor.imu_rate = 4096 Hz exceeds sensor.sample_rate = 2048 Hz"),
    ],
)
def test_relations_the_model_needs_are_checked_before_anything_runs(overrides: list[str], expected: str) -> None:
    with pytest.raises(ConfigError) as caught:
        load_config("fp6", overrides)
    assert expected in str(caught.value)


def test_a_stored_configuration_is_read_from_text_over_the_base() -> None:
    """config_from_text: a bag's custom_data, no temporary file; keys missing from it come from the base."""
    text = yaml.safe_dump(load_config("fp10", ["load.V_Z=0.3"]).to_dict())
    config = config_from_text(text, "bag custom_data")
    assert config == load_config("fp10", ["load.V_Z=0.3"])
    partial = "condition: old\nload:\n  V_Z: 0.2\n"
    assert config_from_text(partial, "old run").load.V_Z == 0.2
    with pytest.raises(ConfigError, match=r"^old run: unknown key 'load\.nope'"):
        config_from_text("load:\n  nope: 1\n", "old run")


def test_the_shipped_spec_tables_are_the_package_data() -> None:
    """docs/spec/paper_tables.yaml is a copy of the package's roadheader_twin/data/paper_tables.yaml (the source)."""
    shipped = Path(__file__).resolve().parents[2] / "docs" / "spec" / "paper_tables.yaml"
    assert shipped.read_bytes() == TABLES.read_bytes()
    assert (shipped.parent / "MODEL.md").is_file()


@pytest.mark.parametrize(
    "overrides",
    [
        ["rotor.xi_h=0.05"],
        ["load.V_Z=0.31", "faults.unbalance.mass_eccentricity=50", "faults.unbalance.onset=5"],
        ["shell.enabled=true", "shell.k_s=2e7"],
        ["integrator.step_control=period_error", "load.alpha=auto", "faults.lost_picks.picks=[3, 4]"],
        ["rotor.xi_h=0.05", "rotor.xi_h=0.07"],  # the last one wins, as in load_config
    ],
)
def test_a_direct_update_equals_a_reload(overrides: list[str]) -> None:
    """config.updated applies --set values to a loaded configuration without a round trip through a dict: the
    result equals the reloaded configuration field for field (floats bit for bit)."""
    base = load_config("fp10")
    assert updated(base, overrides) == load_config("fp10", overrides)
    assert updated(base, []) is base


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["rotor.xi_hh=1"], "--set rotor.xi_hh=1: unknown key 'rotor.xi_hh' (known here: m1,"),
        (["rotor.xi_h=7"], "--set rotor.xi_h=7: rotor.xi_h = 7: out of range, allowed [0, 1]"),
        (["integrator.dt=1e-3"], "integrator.dt = 0.001 s must divide load.dt"),
        (["sensor_points.p.ax.xh=1"], "--set sensor_points.p.ax.xh=1: sensor points cannot change here"),
    ],
)
def test_a_bad_direct_update_is_the_one_line_error_of_a_reload(overrides: list[str], message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        updated(load_config("fp6"), overrides)
    assert str(caught.value).startswith(message) and "\n" not in str(caught.value)
