"""`roadheader-twin compare` and `export-uff` on a simulate folder and on the sample bag."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import pyuff

from roadheader_twin.cli import main
from roadheader_twin.commands.sources import load_twin_channels
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.io.lms.reader import read_uff


@pytest.fixture(scope="module")
def sim_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "run"
    assert main(["simulate", "--duration", "2", "--seed", "2", "--out", str(out), "--no-bag"]) == 0
    return out


def _check_report(out: Path, printed: str, rate: float) -> dict[str, Any]:
    report = out / "report.html"
    assert f"report: {report.resolve()}" in printed  # compare says where the report is
    assert report.is_file() and (out / "stats.json").is_file()
    stats: dict[str, Any] = json.loads((out / "stats.json").read_text())
    assert [row["channel"] for row in stats["stats"]] == [c.name for c in sensor_channels(load_config("fp6"))]
    assert stats["condition"]["speed_rpm"] == 55.0 and stats["condition"]["name"] == "fp6"
    assert stats["condition"]["mesh_teeth"] == 49 and not stats["condition"]["mesh_reaches_lateral"]
    assert stats["conventions"]["natural_frequencies"]  # modes passed for the peak labels
    assert f"{rate:g} Hz" in printed
    html = report.read_text()
    assert "data:image/png;base64," in html and "psd_head_ax" in str(stats["figures"])
    return stats


def test_compare_simulate_folder(sim_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "report"
    assert main(["compare", str(sim_dir), "--reference", "paper", "--out", str(out)]) == 0
    stats = _check_report(out, capsys.readouterr().out, 10000.0)
    assert len(stats["poincare"]) == 2  # head x and y phase portraits


def test_compare_sample_bag(tmp_path: Path, sample_bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "report"
    assert main(["compare", str(sample_bag), "--out", str(out)]) == 0
    stats = _check_report(out, capsys.readouterr().out, 2048.0)
    assert stats["poincare"] == []  # no RotorState in the sample: no phase portraits


def test_export_uff_ascii_with_psd_reads_back(
    tmp_path: Path, sample_bag: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "twin.uff"
    assert main(["export-uff", str(sample_bag), "--out", str(path)]) == 0
    assert str(path) in capsys.readouterr().out
    sets = pyuff.UFF(str(path)).read_sets()
    assert [s["func_type"] for s in sets] == [1] * 7 + [9] * 7  # time records, then PSDs
    channels, _, _ = load_twin_channels(sample_bag)
    back = read_uff(path)
    assert [c.name for c in back.channels] == [c.name for c in channels]
    for a, b in zip(back.channels, channels, strict=True):
        assert a.sample_rate == b.sample_rate and a.unit == b.unit and a.direction == b.direction
        np.testing.assert_allclose(a.data, b.data, rtol=1e-10, atol=1e-12 * np.abs(b.data).max())
    assert len(back.spectra) == 7 and back.spectra[0].unit == "(m/s^2)^2/Hz"


def test_export_uff_binary_time_only_is_exact(sim_dir: Path, tmp_path: Path) -> None:
    path = tmp_path / "twin.uff"
    assert main(["export-uff", str(sim_dir), "--out", str(path), "--binary", "--no-psd"]) == 0
    back = read_uff(path)
    channels, _, _ = load_twin_channels(sim_dir)
    assert back.spectra == [] and len(back.channels) == 7
    assert all(a.data.tobytes() == b.data.tobytes() for a, b in zip(back.channels, channels, strict=True))


def test_bad_source_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", str(tmp_path), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "not a simulate output folder" in err[0]


def test_compare_with_a_channel_map(sim_dir: Path, tmp_path: Path) -> None:
    """--map pairs a twin channel with a measured one whose point and direction say nothing."""
    from roadheader_twin.core.channels import Channel
    from roadheader_twin.io.lms.uff import write_uff

    rate = 2048.0
    t = np.arange(int(8 * rate)) / rate
    shell = Channel("CH03", "7", "+Z", "m/s^2", rate, 0.0, 2.0 * np.sin(2 * np.pi * 9.0 * t))
    measured = write_uff(tmp_path / "scadas.uff", [shell])
    out = tmp_path / "report"
    assert main(["compare", str(sim_dir), "--reference", str(measured), "--map", "head.ax=CH03",
                 "--out", str(out)]) == 0
    rows = {row["channel"]: row for row in json.loads((out / "stats.json").read_text())["stats"]}
    assert rows["head.ax"]["reference"]["rms"] == pytest.approx(2.0 / np.sqrt(2), rel=1e-3)
    assert rows["head.ay"]["reference"] is None  # nothing measured at the head's y
    with pytest.raises(SystemExit):
        main(["compare", str(sim_dir), "--map", "head.ax", "--out", str(out)])


@pytest.mark.parametrize(
    ("extra", "text"),
    [
        (["--map", "head.az=CH03"], "--map head.az=CH03: the run has no channel 'head.az'"),
        (["--map", "head.ax=CH99"], "mapping head.ax -> 'CH99': no such channel or spectrum"),
        (["--map", "head.ax=CH03", "--map", "head.ax=CH04"], "head.ax is already mapped to CH03"),
    ],
)
def test_a_map_that_names_nothing_is_refused(
    sim_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], text: str
) -> None:
    from roadheader_twin.core.channels import Channel
    from roadheader_twin.io.lms.uff import write_uff

    shell = Channel("CH03", "7", "+Z", "m/s^2", 2048.0, 0.0, np.sin(np.arange(8192) / 10.0))
    measured = write_uff(tmp_path / "scadas.uff", [shell])
    assert main(["compare", str(sim_dir), "--reference", str(measured), *extra, "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and text in err[0]


def test_a_map_against_the_paper_is_refused(sim_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", str(sim_dir), "--map", "head.ax=CH03", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "only with a measurement file" in err[0]
    assert not (tmp_path / "r").exists()  # refused before anything was made


def test_compare_envelope_by_default_and_no_envelope_skips_it(sim_dir: Path, tmp_path: Path) -> None:
    """Every channel of the run gets its envelope row (band inside 0..fs/2, one level per bearing line) and
    figure; --no-envelope leaves both out."""
    assert main(["compare", str(sim_dir), "--out", str(tmp_path / "on")]) == 0
    on = json.loads((tmp_path / "on" / "stats.json").read_text())
    names = [row["channel"] for row in on["stats"]]
    assert [row["channel"] for row in on["envelope"]] == names
    for row in on["envelope"]:
        assert 0.0 <= row["band_hz"][0] < row["band_hz"][1] <= 5000.0 + 1e-9  # the channels are at 10 kHz
        assert {ln["label"] for ln in row["lines"]} >= {"BPFO b1", "BPFI b2+f_r", "BSF b2", "FTF b1"}
    assert {f"envelope:{n}" for n in names} <= set(on["figures"])
    assert main(["compare", str(sim_dir), "--out", str(tmp_path / "off"), "--no-envelope"]) == 0
    off = json.loads((tmp_path / "off" / "stats.json").read_text())
    assert off["envelope"] == [] and not any(k.startswith("envelope:") for k in off["figures"])
