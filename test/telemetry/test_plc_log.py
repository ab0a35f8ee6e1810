"""PLC log exports (CSV, Parquet) through the column map: values, units, scales, times; every defect one line."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from roadheader_twin.errors import ArgumentError, DataFormatError
from roadheader_twin.telemetry.column_map import parse_item, parse_map
from roadheader_twin.telemetry.plc_log import LogFormat, read_plc_log

GERMAN = (
    "Zeit;Drehzahl [0.1/min];Leistung [W];Schwenkwinkel;Gestein\n"
    "2026-03-02T08:00:00.000;550;200000,5;3,0;mittelhart\n"
    "2026-03-02T08:00:00.100;548;201000;3,1;\n"
    "2026-03-02T08:00:00.200;;202000;3,2;hard\n"
)


def test_map_items_take_unit_and_factor_off_the_end_only_when_they_parse() -> None:
    assert parse_item("head_speed_rpm=Drehzahl*0.1").scale() == pytest.approx(0.1)
    spec = parse_item("motor_power_kw=Leistung [W]:W")
    assert (spec.column, spec.unit, spec.scale()) == ("Leistung [W]", "W", pytest.approx(1e-3))
    assert parse_item("boom_swing_rad=Winkel:deg").scale() == pytest.approx(math.pi / 180)
    assert parse_item("head_speed_rpm=ns=2;s=Machine.Speed").column == "ns=2;s=Machine.Speed"
    assert parse_item("head_speed_rpm=PLC:DB1.W4").column == "PLC:DB1.W4"  # not a unit: part of the name
    assert parse_item("rock_f=UCS:MPa").scale() == pytest.approx(0.1)  # sigma_c 100 MPa -> f 10
    assert parse_item("head_speed_rpm=omega:rad/s*2").scale() == pytest.approx(2 * 60 / (2 * math.pi))


@pytest.mark.parametrize(
    ("items", "text"),
    [(["speed=Drehzahl"], "no machine quantity 'speed'"), (["head_speed_rpm"], "expected FIELD=COLUMN"),
     (["head_speed_rpm=a", "head_speed_rpm=b"], "mapped twice"), ([], "at least one"),
     (["motor_power_kw=P:rad/s"], "not one of motor_power_kw's"), (["head_speed_rpm=n*0"], "factor")],
)
def test_bad_maps_are_one_line_errors(items: list[str], text: str) -> None:
    with pytest.raises(ArgumentError, match=text) as caught:
        parse_map(items)
    assert "\n" not in str(caught.value)


def test_a_german_csv_export_with_iso_times(tmp_path: Path) -> None:
    path = tmp_path / "plc.csv"
    path.write_text(GERMAN, encoding="utf-8")
    specs = parse_map(["head_speed_rpm=Drehzahl [0.1/min]*0.1", "motor_power_kw=Leistung [W]:W",
                       "boom_swing_rad=Schwenkwinkel:deg", "rock_class=Gestein"])
    samples = read_plc_log(path, "csv", specs, LogFormat("Zeit", decimal=","))
    t0 = pd.Timestamp("2026-03-02T08:00:00", tz="UTC").timestamp()
    assert [s.t_s - t0 for s in samples] == pytest.approx([0.0, 0.1, 0.2], abs=1e-6)
    assert samples[0].head_speed_rpm == pytest.approx(55.0) and samples[1].head_speed_rpm == pytest.approx(54.8)
    assert math.isnan(samples[2].head_speed_rpm)  # an empty cell: not provided in that row
    assert samples[0].motor_power_kw == pytest.approx(200.0005)
    assert samples[2].boom_swing_rad == pytest.approx(math.radians(3.2))
    assert [s.rock_class for s in samples] == ["mittelhart", "", "hard"]
    assert samples[2].effective_rock_f == 8.0 and math.isnan(samples[0].effective_rock_f)
    assert [s.sequence for s in samples] == [1, 2, 3] and {s.source for s in samples} == {"csv"}


def test_parquet_with_numeric_ms_times(tmp_path: Path) -> None:
    path = tmp_path / "plc.parquet"
    pd.DataFrame({"t_ms": [0, 100, 250], "n": [55.0, 41.0, 27.0], "v": [25.0, 25.0, 16.7]}).to_parquet(path)
    samples = read_plc_log(path, "parquet", parse_map(["head_speed_rpm=n", "swing_m_per_min=v:mm/s"]),
                           LogFormat("t_ms", "ms"))
    assert [s.t_s for s in samples] == pytest.approx([0.0, 0.1, 0.25])
    assert [s.swing_m_per_min for s in samples] == pytest.approx([1.5, 1.5, 1.002])


@pytest.mark.parametrize(
    ("text", "fmt", "message"),
    [("time,n\n0,55\n0.1,abc\n", LogFormat(), "row 3 holds 'abc', not a number"),
     ("time,n\n0,55\n0.2,54\n0.1,53\n", LogFormat(), "row 4 (0.100000 s) is not after row 3"),
     ("time,x\n0,55\n", LogFormat(), "no column 'n' (for head_speed_rpm); the columns are 'time', 'x'"),
     ("zeit,n\n0,55\n", LogFormat(), "no column 'time' (for time)"),
     ("time,n\n", LogFormat(), "holds no rows"),
     ("time,n\nyesterday,55\n", LogFormat(), "neither numbers nor ISO 8601"),
     ("time,n\n0,55\n,54\n", LogFormat(), "row 3 has no time")],
)
def test_bad_logs_are_one_line_errors_naming_the_file(tmp_path: Path, text: str, fmt: LogFormat, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(DataFormatError) as caught:
        read_plc_log(path, "csv", parse_map(["head_speed_rpm=n"]), fmt)
    assert message in str(caught.value) and str(path) in str(caught.value) and "\n" not in str(caught.value)


def test_a_file_that_is_not_parquet(tmp_path: Path) -> None:
    path = tmp_path / "log.parquet"
    path.write_text("time,n\n0,55\n", encoding="utf-8")
    with pytest.raises(DataFormatError, match="cannot be read as PARQUET"):
        read_plc_log(path, "parquet", parse_map(["head_speed_rpm=n"]), LogFormat())
