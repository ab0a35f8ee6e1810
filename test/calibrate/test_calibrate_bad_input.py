"""Bad input stops `roadheader-twin calibrate` with one line and exit 2 before any simulation (issue 9 §3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from roadheader_twin.cli import main
from roadheader_twin.core.channels import Channel
from roadheader_twin.io.lms.uff import write_uff


def _uff(path: Path, seconds: float, name: str = "CH01", point: str = "pt_a") -> Path:
    rng = np.random.default_rng(3)
    rate = 2048.0
    data = rng.normal(size=int(seconds * rate))
    return write_uff(path, [Channel(name, point, "+X", "m/s^2", rate, 0.0, data)])


def _run(capsys: pytest.CaptureFixture[str], out: Path, *args: str) -> tuple[int, str]:
    code = main(["calibrate", *args, "--out", str(out)])
    err = capsys.readouterr().err
    return code, err


CASES = [
    (["--reference", "paper", "--fit", "load.V_X"], "unknown configuration key 'load.V_X'"),
    (["--reference", "paper", "--fit", "rotor.xi_h=0.01:2"], "lies outside the schema's range [0, 1]"),
    (["--reference", "paper", "--fit", "head.layout"], "not a continuous number"),
    (["--reference", "paper", "--condition", "fp10"], "measured at fp = 6"),
    (["--reference", "paper", "--seeds", "1"], "--seeds 1: at least 2"),
    (["--reference", "paper", "--duration", "1"], "--duration 1: at least 2 s"),
    (["--reference", "paper", "--map", "head.ax=cutting_head.w"], "the paper's Table 2 has"),
    (["--reference", "paper", "--map", "head.bx=cutting_head.x"], "the twin has no channel 'head.bx'"),
    (["--reference", "paper", "--set", "load.V_Z=2"], "load.V_Z"),
]


@pytest.mark.parametrize(("args", "message"), CASES)
def test_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
    out = tmp_path / "out"
    code, err = _run(capsys, out, *args)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("roadheader-twin: error: ")
    assert not out.exists()  # nothing ran, nothing was written


def test_a_measurement_without_a_channel_that_maps(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _uff(tmp_path / "m.uff", 4.0)  # its own names and points: nothing pairs by point and direction
    code, err = _run(capsys, tmp_path / "out", "--reference", str(path))
    assert code == 2
    assert "no channel pairs with a twin channel (measured: CH01); pair them with --map" in err
    code, err = _run(capsys, tmp_path / "out", "--reference", str(path), "--map", "head.ax=CH09")
    assert code == 2 and "mapping head.ax -> 'CH09': no such channel or spectrum" in err
    assert not (tmp_path / "out").exists()


def test_a_reference_without_usable_data(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    short = _uff(tmp_path / "short.uff", 1.0)
    code, err = _run(capsys, tmp_path / "out", "--reference", str(short), "--map", "head.ax=CH01")
    assert code == 2
    assert "no usable data in the paired channels" in err and "shorter than one 2 s Welch segment" in err
    zeros = write_uff(tmp_path / "zeros.uff", [Channel("CH01", "pt", "+X", "m/s^2", 2048.0, 0.0, np.zeros(8192))])
    code, err = _run(capsys, tmp_path / "out", "--reference", str(zeros), "--map", "head.ax=CH01")
    assert code == 2 and "zero or empty" in err
    corrupt = tmp_path / "corrupt.uff"
    corrupt.write_text("    -1\n    58\nnot a record\n", encoding="utf-8")
    code, err = _run(capsys, tmp_path / "out", "--reference", str(corrupt))
    assert code == 2 and str(corrupt) in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
