"""UFF 58 / 58b round trip through pyuff, and every bad UFF file gives a one-line DataFormatError."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import pyuff

from roadheader_twin.analysis.spectra import welch_psd
from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.errors import DataFormatError
from roadheader_twin.io.lms.reader import read_lms
from roadheader_twin.io.lms.uff import read_uff, write_uff

ASCII_REL = 5e-12  # E20.11 keeps 12 significant digits: relative rounding <= 0.5e-11


def _channels() -> list[Channel]:
    fs, n = 2000.0, 8000
    t = np.arange(n) / fs
    rng = np.random.default_rng(3)
    return [
        Channel(
            "head.ax", "head", "+X", "m/s^2", fs, 0.5, 3 * np.sin(2 * np.pi * 1.8333 * t) + rng.normal(size=n)
        ),
        Channel("spindle2.ay", "spindle2", "+Y", "m/s^2", fs, 0.5, rng.normal(size=n)),
        Channel("head.alpha", "head", "+RZ", "rad/s^2", fs, 0.5, 10 * np.cos(2 * np.pi * 45.0 * t)),
    ]


@pytest.mark.parametrize("binary", [False, True], ids=["uff58", "uff58b"])
def test_round_trip_pyuff_and_importer_agree(tmp_path: Path, binary: bool) -> None:
    chans = _channels()
    spectra = [welch_psd(ch, resolution_hz=1.0) for ch in chans]  # the caller computes the spectra
    path = write_uff(tmp_path / "twin.uff", chans, spectra, binary=binary)
    raw = pyuff.UFF(str(path)).read_sets()
    assert [d["func_type"] for d in raw] == [1, 1, 1, 9, 9, 9]
    mine = read_uff(path)
    assert len(mine.channels) == 3 and len(mine.spectra) == 3
    for orig, d, got in zip(chans, raw[:3], mine.channels, strict=True):
        rel = 0.0 if binary else ASCII_REL
        np.testing.assert_allclose(d["data"], orig.data, rtol=rel, atol=rel * np.max(abs(orig.data)))
        assert np.array_equal(got.data, np.asarray(d["data"], dtype=np.float64))  # importer == pyuff
        assert (got.name, got.point, got.direction, got.unit) == (
            orig.name,
            orig.point,
            orig.direction,
            orig.unit,
        )
        assert got.sample_rate == orig.sample_rate and got.start_time == orig.start_time
        assert d["rsp_dir"] == {"+X": 1, "+Y": 2, "+RZ": 6}[orig.direction]
        assert d["abscissa_spec_data_type"] == 17 and d["ordinate_spec_data_type"] == 12
    for orig, d, spec in zip(chans, raw[3:], mine.spectra, strict=True):
        ref = welch_psd(orig, resolution_hz=1.0)
        rel = 0.0 if binary else ASCII_REL
        np.testing.assert_allclose(spec.values, ref.values, rtol=rel, atol=rel * ref.values.max())
        assert np.array_equal(spec.values, np.asarray(d["data"], dtype=np.float64))
        assert spec.unit == f"({orig.unit})^2/Hz" and spec.resolution == pytest.approx(1.0)
        assert (d["rsp_node"], d["rsp_dir"]) == (d["ref_node"], d["ref_dir"])  # auto spectrum: ref = rsp
        assert d["abscissa_spec_data_type"] == 18 and d["abscissa_inc"] == 1.0


def test_foreign_uff_without_metadata_uses_node_direction_and_si_default(tmp_path: Path) -> None:
    x = np.linspace(0, 1, 101)
    d = pyuff.prepare_58(
        func_type=1,
        rsp_node=7,
        rsp_dir=2,
        ref_node=0,
        ref_dir=0,
        data=np.sin(x) * 1.0,
        x=x,
        abscissa_spacing=1,
        abscissa_spec_data_type=17,
        ordinate_spec_data_type=12,
        orddenom_spec_data_type=0,
        id1="Point7 +Y",
    )
    pyuff.UFF(str(tmp_path / "lms.uff")).write_sets([d], mode="add")
    ch = read_lms(tmp_path / "lms.uff").channels[0]
    assert (ch.point, ch.direction, ch.unit, ch.sample_rate) == ("7", "+Y", "m/s^2", 100.0)


def _assert_one_line(exc: pytest.ExceptionInfo[DataFormatError], path: Path) -> None:
    msg = str(exc.value)
    assert "\n" not in msg and path.name in msg


def test_truncated_uff_is_rejected(tmp_path: Path) -> None:
    path = write_uff(tmp_path / "t.uff", _channels()[:1])
    data = path.read_bytes()
    cut = tmp_path / "cut.uff"
    cut.write_bytes(data[: len(data) // 2])  # lost its end: no closing delimiter
    with pytest.raises(DataFormatError) as exc:
        read_uff(cut)
    _assert_one_line(exc, cut)


def test_uff_with_missing_values_is_rejected(tmp_path: Path) -> None:
    path = write_uff(tmp_path / "t.uff", _channels()[:1])
    lines = path.read_text().splitlines(keepends=True)
    short = tmp_path / "short.uff"
    short.write_text("".join(lines[:20] + lines[-1:]))  # delimiters intact, most data lines gone
    with pytest.raises(DataFormatError, match="header says 8000 values") as exc:
        read_uff(short)
    _assert_one_line(exc, short)


@pytest.mark.parametrize("content", [bytes(range(256)) * 8, b"", b"    -1\n  garbage\n    -1\n"])
def test_garbage_is_rejected(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "garbage.uff"
    path.write_bytes(content)
    with pytest.raises(DataFormatError) as exc:
        read_lms(path)
    _assert_one_line(exc, path)


def test_missing_file_and_unknown_suffix(tmp_path: Path) -> None:
    with pytest.raises(DataFormatError, match="not found") as exc:
        read_lms(tmp_path / "nope.uff")
    _assert_one_line(exc, tmp_path / "nope.uff")
    odd = tmp_path / "x.xyz"
    odd.write_text("1")
    with pytest.raises(DataFormatError, match="unknown file type"):
        read_lms(odd)


def test_autopower_is_type_2_and_spectra_are_written_as_given(tmp_path: Path) -> None:
    f = np.arange(0.0, 101.0, 0.5)
    auto = Spectrum("shell.ay", "shell", "+Y", "(m/s^2)^2", f, np.exp(-f / 20.0), kind="autopower")
    psd = Spectrum("shell.ax", "shell", "+X", "(m/s^2)^2/Hz", f, 1.0 + f**2, kind="psd")
    path = write_uff(tmp_path / "s.uff", [], [auto, psd], binary=True)
    raw = pyuff.UFF(str(path)).read_sets()
    assert [d["func_type"] for d in raw] == [2, 9]
    got = read_uff(path).spectra
    assert [s.kind for s in got] == ["autopower", "psd"] and [s.unit for s in got] == [auto.unit, psd.unit]
    np.testing.assert_array_equal(got[1].values, psd.values)  # 58b: exact doubles
    assert got[0].resolution == 0.5


def _one_channel_uff(path: Path, x: np.ndarray, data: np.ndarray) -> Path:
    d = pyuff.prepare_58(
        func_type=1, rsp_node=1, rsp_dir=1, ref_node=0, ref_dir=0, data=data, x=x, abscissa_spacing=1,
        abscissa_spec_data_type=17, ordinate_spec_data_type=12, orddenom_spec_data_type=0, id1="CH07",
        ordinate_axis_units_lab="m/s^2",
    )
    pyuff.UFF(str(path)).write_sets([d], mode="add")
    return path


@pytest.mark.parametrize(
    ("step", "what"),
    [
        (0.0, "time increment 0.0 s is not a positive finite number"),
        (-1e-3, "time increment -0.001 s is not a positive finite number"),
        (float("nan"), "time increment nan s is not a positive finite number"),
        (2.0, "sample rate of 0.5 Hz, outside 1 Hz"),
        (1e-9, r"sample rate of 1e\+09 Hz, outside"),
    ],
)
def test_absurd_time_increment_is_refused(tmp_path: Path, step: float, what: str) -> None:
    x = np.arange(64) * step if np.isfinite(step) else np.full(64, np.nan)
    path = _one_channel_uff(tmp_path / "inc.uff", x, np.ones(64))
    with pytest.raises(DataFormatError, match=what) as exc:
        read_uff(path)
    _assert_one_line(exc, path)
    assert "dataset #0 (CH07)" in str(exc.value)


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf", "NaN"])
def test_non_finite_values_are_refused(tmp_path: Path, bad: str) -> None:
    """pyuff writes NaN as 0, so the file is edited the way another writer would have written it."""
    data = np.ones(64)
    data[17] = 12345.0
    path = _one_channel_uff(tmp_path / "nan.uff", np.arange(64) / 1000.0, data)
    text = path.read_text()
    assert text.count("1.23450000000e+04") == 1
    path.write_text(text.replace("1.23450000000e+04", bad.rjust(17)))
    with pytest.raises(DataFormatError, match="at index 17 is not finite") as exc:
        read_uff(path)
    _assert_one_line(exc, path)


def test_58b_byte_count_that_disagrees_is_refused(tmp_path: Path) -> None:
    path = write_uff(tmp_path / "b.uff", _channels()[:1], binary=True)
    data = path.read_bytes()
    line = data.split(b"\n")[1]
    assert line.startswith(b"    58b") and int(line[31:43]) == 8000 * 8  # field 6: bytes of binary data
    path.write_bytes(data.replace(line, line[:31] + b"%12d" % (8000 * 4) + line[43:], 1))
    with pytest.raises(DataFormatError, match="58b header says 32000 bytes of data, 8000 points of 8 bytes") as exc:
        read_uff(path)
    _assert_one_line(exc, path)
