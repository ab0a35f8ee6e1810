"""CSV channels with a time column: units parsed from the header, uniform sampling enforced."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadheader_twin.core.channels import Channel
from roadheader_twin.errors import DataFormatError
from roadheader_twin.io.lms.common import normalise_unit
from roadheader_twin.io.lms.csv_file import read_csv_channels, write_csv_channels
from roadheader_twin.io.lms.reader import read_channels


def test_round_trip_and_units(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    fs = 10_000.0
    chans = [
        Channel("head.ax", "head", "+X", "m/s^2", fs, 0.5, rng.normal(size=5000)),
        Channel("head.alpha", "head", "+RZ", "rad/s^2", fs, 0.5, rng.normal(size=5000)),
    ]
    path = write_csv_channels(chans, tmp_path / "twin.csv")
    got = read_channels(path)
    for a, b in zip(chans, got, strict=True):
        np.testing.assert_array_equal(a.data, b.data)  # %.17g round-trips float64 exactly
        assert (b.name, b.point, b.direction, b.unit) == (a.name, a.point, a.direction, a.unit)
        assert b.sample_rate == pytest.approx(fs, rel=1e-12) and b.start_time == 0.5


def test_header_units_are_converted(tmp_path: Path) -> None:
    path = tmp_path / "m.csv"
    path.write_text(
        "# LMS export\ntime (ms);cutting_head:+Y [mm/s²];arm.ay [g]\n0;1000;1\n1;2000;2\n2;3000;3\n"
    )
    ch = read_csv_channels(path).channels
    assert ch[0].sample_rate == pytest.approx(1000.0) and (ch[0].point, ch[0].direction) == (
        "cutting_head",
        "+Y",
    )
    np.testing.assert_allclose(ch[0].data, [1.0, 2.0, 3.0], rtol=1e-15)
    assert ch[1].unit == "m/s^2" and ch[1].data[1] == pytest.approx(2 * 9.80665, rel=1e-15)


@pytest.mark.parametrize(
    ("body", "what"),
    [
        ("time [s],head.ax [m/s^2]\n0,1\n0.001,2\n0.003,3\n0.004,4\n", "not uniformly sampled"),
        ("time [s],head.ax [m/s^2]\n0,1\n0.001,2\n0.001,3\n0.002,4\n", "not uniformly sampled"),
        ("time [s],head.ax [parsec]\n0,1\n0.001,2\n0.002,3\n", "unknown unit 'parsec'"),
        ("time [s],head.ax\n0,1\n0.001,2\n0.002,3\n", "has no unit"),
        ("head.ax [m/s^2],time [s]\n0,1\n0.001,2\n0.002,3\n", "first column must be time"),
        ("time [s],head.ax [m/s^2]\n0,1\n0.001,x\n0.002,3\n", "non-numeric"),
        ("time [s],head.ax [m/s^2]\n0,1\n0.001\n0.002,3\n", "column"),
        ("time [s],head.ax [m/s^2]\n0,1\n0.001,nan\n0.002,3\n", "data line 2, column 'head.ax': 'nan' is not a finite"),
        ("time [s],head.ax [m/s^2]\n0,1\n0.001,2\n0.002,-inf\n", "data line 3, column 'head.ax': '-inf' is not"),
        ("time [s],head.ax [m/s^2]\n0,1\ninf,2\n0.002,3\n", "data line 2, column 'time': 'inf' is not"),
        ("time [s],head.ax [m/s^2]\n0,1\n0,2\n0,3\n", "not increasing"),
        ("time [s],head.ax [m/s^2]\n0,1\n2,2\n4,3\n", "sample rate of 0.5 Hz, outside"),
    ],
)
def test_bad_csv(tmp_path: Path, body: str, what: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(body)
    with pytest.raises(DataFormatError, match=what) as exc:
        read_csv_channels(path)
    assert "\n" not in str(exc.value) and "bad.csv" in str(exc.value)


def test_unit_spellings() -> None:
    for text in ("m/s^2", "m/s²", "m/s2", "M/S^2", "m s^-2"):
        assert normalise_unit(text, "x") == ("m/s^2", 1.0)
    assert normalise_unit("(m/s2)2/Hz", "x") == ("(m/s^2)^2/Hz", 1.0)
