"""compare / run_compare: report.html is self-contained and complete; stats.json equals its tables."""

from __future__ import annotations

import base64
import json
import math
from fractions import Fraction
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import signal
from synthetic import FR_55RPM, ringing, sines

from roadheader_twin.analysis.compare import run_compare
from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.analysis.envelope import envelope_lines
from roadheader_twin.analysis.reference import load_paper_reference
from roadheader_twin.analysis.report import write_report
from roadheader_twin.core.channels import Channel
from roadheader_twin.core.config import load_config
from roadheader_twin.io.lms.uff import write_uff

# fp6's lines of f_r, f_m and A-B1 without the modes; the synthetic lateral channels carry mesh lines, which a
# twin run with eps_h = 0 could not (that case is the last test)
FP6 = RunCondition.from_config(load_config("fp6"), with_modes=False).replace(mesh_reaches_lateral=True)

STAT_REL = 5e-4  # cells print 4 significant digits: relative rounding <= 5e-4
HZ_ABS, DB_ABS = 5e-4, 0.05  # 3 decimals in Hz, 1 decimal in dB


class _Report(HTMLParser):
    """Collects tables (id -> rows of (data-key, text)) and <img> sources; flags external resources."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[tuple[str | None, str]]]] = {}
        self.images: list[str] = []
        self.external: list[str] = []
        self._table: str | None = None
        self._key: str | None = None
        self._in_td = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id") or f"anon{len(self.tables)}"
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self.tables[self._table].append([])
        elif tag == "td" and self._table:
            self._key, self._in_td = a.get("data-key"), True
            self.tables[self._table][-1].append((self._key, ""))
        elif tag == "img":
            self.images.append(a.get("src") or "")
        if tag in ("link", "script") or (a.get("src") or "").startswith(("http", "//")):
            self.external.append(tag)

    def handle_endtag(self, tag: str) -> None:
        if tag == "td":
            self._in_td = False
        elif tag == "table":
            self._table = None

    def handle_data(self, data: str) -> None:
        if self._in_td and self._table:
            key, text = self.tables[self._table][-1][-1]
            self.tables[self._table][-1][-1] = (key, text + data)


def _twin() -> tuple[list[Channel], dict[str, Channel]]:
    fm = 49 * FR_55RPM
    ax = sines("head.ax", [(5.0, 2 * FR_55RPM), (3.0, fm + 5 * FR_55RPM)], noise_std=2.0, seed=1)
    ay = sines("head.ay", [(4.0, 9.744)], noise_std=2.0, seed=2, direction="+Y")
    sp = sines("spindle2.ax", [(1.0, 3.0)], noise_std=0.5, seed=3, point="spindle2")
    t = ax.times() - ax.start_time
    w = 2 * np.pi * FR_55RPM
    states = {
        "head.x": Channel("head.x", "head", "+X", "m", ax.sample_rate, ax.start_time, 1e-4 * np.sin(w * t)),
        "head.vx": Channel(
            "head.vx", "head", "+X", "m/s", ax.sample_rate, ax.start_time, 1e-4 * w * np.cos(w * t)
        ),
    }
    return [ax, ay, sp], states


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any], _Report]:
    out = tmp_path_factory.mktemp("paper")
    twin, states = _twin()
    result = write_report(run_compare(twin, states, "paper", FP6), out)
    parser = _Report()
    parser.feed((out / "report.html").read_text(encoding="utf-8"))
    return out, result, parser


def test_report_is_self_contained_with_every_plot_embedded(
    paper_run: tuple[Path, dict[str, Any], _Report],
) -> None:
    out, result, rep = paper_run
    assert rep.external == []
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert sorted(result["figures"].values()) == pngs
    assert len(pngs) == 3 * 3 + 1  # time + PSD + envelope per twin channel, one phase portrait
    assert len(rep.images) == len(pngs)
    for src in rep.images:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    html_text = (out / "report.html").read_text(encoding="utf-8")
    for needle in (
        "non-rotating cantilever shell",
        "0.6514",
        "10*log10(PSD / 1 (m/s^2)^2/Hz)",
        "no twin counterpart",
    ):
        assert needle in html_text


def test_every_table_is_present(paper_run: tuple[Path, dict[str, Any], _Report]) -> None:
    _, _, rep = paper_run
    expected = {"condition-table", "stats-table", "poincare-table", "peaks-head_ax", "peaks-head_ay"}
    expected |= {f"{t}-{c}" for c in ("head_ax", "head_ay", "spindle2_ax") for t in ("twin-peaks", "envelope")}
    assert expected <= set(rep.tables)


def test_stats_json_equals_the_tables(paper_run: tuple[Path, dict[str, Any], _Report]) -> None:
    out, result, rep = paper_run
    on_disk = json.loads((out / "stats.json").read_text(encoding="utf-8"))
    assert on_disk["stats"] == result["stats"]
    rows = [r for r in rep.tables["stats-table"] if r]
    assert len(rows) == len(on_disk["stats"]) == 3
    n_checked = 0
    for row, js in zip(rows, on_disk["stats"], strict=True):
        assert row[0][1] == js["channel"]
        for key, text in row:
            if key is None:
                continue
            section, field = key.split(".")
            value = (js[section] or {}).get(field)
            if value is None:
                assert text == "—"
            else:
                assert float(text) == pytest.approx(value, rel=STAT_REL)
                n_checked += 1
    assert n_checked == 2 * 10 + 4  # head.ax/ay: twin, ref, ratio, lowpass; spindle: twin + lowpass
    for key in ("peaks-head_ax", "peaks-head_ay"):
        channel = {"peaks-head_ax": "head.ax", "peaks-head_ay": "head.ay"}[key]
        matches = next(p for p in on_disk["peaks"] if p["channel"] == channel)["matches"]
        rows = [r for r in rep.tables[key] if r]
        assert len(rows) == len(matches) == 7  # Table 3 has 7 points per channel
        for row, m in zip(rows, matches, strict=True):
            cells = dict(c for c in row if c[0])
            assert float(cells["reference.frequency_hz"]) == pytest.approx(
                m["reference"]["frequency_hz"], abs=HZ_ABS
            )
            assert float(cells["reference.level_db"]) == pytest.approx(m["reference"]["level_db"], abs=DB_ABS)
            if m["twin"] is not None:
                assert float(cells["twin.frequency_hz"]) == pytest.approx(
                    m["twin"]["frequency_hz"], abs=HZ_ABS
                )
                assert abs(m["df_hz"]) <= m["tolerance_hz"] == 0.6514


def test_paper_numbers_and_ratios(paper_run: tuple[Path, dict[str, Any], _Report]) -> None:
    _, result, _ = paper_run
    ax = result["stats"][0]
    assert ax["reference"] == {"max_abs": 32.9, "variance": 44.5, "rms": 6.67}  # Table 2, horizontal cutting
    assert ax["ratio"]["rms"] == pytest.approx(ax["twin"]["rms"] / 6.67, rel=1e-12)
    # twin RMS: sqrt(5^2/2 + 3^2/2 + 2^2) for the synthetic head.ax; 5 sigma of the mean-square estimate
    ms = 25 / 2 + 9 / 2 + 4
    assert ax["twin"]["rms"] == pytest.approx(
        math.sqrt(ms), abs=5 * math.sqrt((2 * 16 + 4 * 17 * 4) / 2e5) / (2 * math.sqrt(ms))
    )
    assert result["stats"][2]["reference"] is None  # spindle2 has no paper counterpart
    labels = {p["label"] for p in result["peaks"][0]["twin"][:2]}
    assert labels == {"2·f_r", "f_m+5·f_r"}
    assert result["poincare"][0]["spread"] < 1e-6


def test_measured_file_reference_maps_point_and_direction(tmp_path: Path) -> None:
    twin, _ = _twin()
    measured = [
        Channel(
            c.name + "_meas", "cutting_head", c.direction, c.unit, c.sample_rate, c.start_time, 0.5 * c.data
        )
        for c in twin[:2]
    ]
    path = write_uff(tmp_path / "meas.uff", measured, binary=True)
    result = write_report(run_compare(twin, None, str(path), FP6), tmp_path / "out")
    ratios = {r["channel"]: r["ratio"] for r in result["stats"]}
    for name in ("head.ax", "head.ay"):
        assert ratios[name]["rms"] == pytest.approx(2.0, rel=1e-12)  # 58b stores doubles exactly
        assert ratios[name]["variance"] == pytest.approx(4.0, rel=1e-12)
    assert ratios["spindle2.ax"] is None
    peaks = result["peaks"][0]
    assert peaks["tolerance_hz"] == pytest.approx(0.25)  # a measured reference: one bin of its PSD
    # same signal scaled by 0.5: every measured peak has a twin peak at the same bin, 6.02 dB higher
    assert all(m["twin"] is not None and m["df_hz"] == 0.0 for m in peaks["matches"])
    assert all(m["ddb"] == pytest.approx(20 * math.log10(2.0), abs=1e-9) for m in peaks["matches"])
    assert (tmp_path / "out" / "report.html").is_file()


def test_paper_reference_cases() -> None:
    ref = load_paper_reference()
    assert ref.bin_hz == 0.6514 and set(ref.channels) == {"head.ax", "head.ay"}
    for rc in ref.channels.values():
        assert rc.stats is not None and len(rc.peaks) == 7
        # E-T7: variance = RMS^2 within the rounding of 3 printed digits
        assert abs(rc.stats.variance - rc.stats.rms**2) <= 2 * rc.stats.rms * 0.005 + 0.05
    sim = load_paper_reference("sim_fp10")
    assert sim.bin_hz == 0.3223 and sim.channels["head.ax"].peaks[0].frequency == 0.97
    assert load_paper_reference("no_load").channels["head.ay"].stats.rms == 5.00  # type: ignore[union-attr]
    with pytest.raises(ValueError, match="unknown paper case"):
        load_paper_reference("fp12")


@pytest.mark.parametrize(
    ("fs", "duration", "psd_options"),
    [
        (10_000.0, 2.0001, {}),  # `up --duration 2`: 20001 states, shorter than the 4 s segment
        (10_000.0, 20.0001, {}),  # A-N8: 9 averages
        (2048.0, 4.0, {"resolution_hz": 1.0}),  # the virtual accelerometer's rate, decimated by 125/256
        (10_000.0, 3.0, {"decimate_to_hz": None, "resolution_hz": 1.0}),
    ],
)
def test_n_averages_is_the_number_of_welch_segments(
    tmp_path: Path, fs: float, duration: float, psd_options: dict[str, Any]
) -> None:
    ch = sines("head.ax", [(1.0, 45.0)], fs=fs, duration=duration, noise_std=0.1)
    result = run_compare([ch], None, "paper", FP6, psd_options=psd_options).summary
    target = psd_options.get("decimate_to_hz", 1000.0)
    rate = fs if target is None else target
    data = ch.data if target is None else signal.resample_poly(ch.data, *_ratio(fs, target))
    nperseg = round(rate / result["peaks"][0]["twin_resolution_hz"])
    _, times, _ = signal.spectrogram(data, rate, window="hann", nperseg=nperseg, noverlap=nperseg // 2)
    assert result["peaks"][0]["n_averages"] == len(times) >= 1  # the segments scipy's Welch averages


def _ratio(fs: float, target: float) -> tuple[int, int]:
    r = Fraction(target / fs).limit_denominator(10000)
    return r.numerator, r.denominator


def test_mesh_lines_stay_out_of_lateral_labels_when_the_model_cannot_excite_them(tmp_path: Path) -> None:
    """eps_h = 0: a lateral twin peak at f_m + 2 f_r is unlabelled, the torsional one keeps its mesh label."""
    f_line = 49 * FR_55RPM + 2 * FR_55RPM
    lateral = sines("head.ax", [(1.0, f_line)], duration=8.0)
    torsion = sines("head.alpha", [(1.0, f_line)], duration=8.0, direction="+RZ", unit="rad/s^2")
    labels = {}
    for reaches in (True, False):
        result = run_compare([lateral, torsion], {}, "paper", FP6.replace(mesh_reaches_lateral=reaches))
        labels[reaches] = {row["channel"]: row["twin"][0]["label"] for row in result.summary["peaks"]}
    assert labels[True]["head.ax"] == "f_m+2·f_r" and labels[True]["head.alpha"] == "f_m+2·f_r"
    assert labels[False]["head.ax"] == "unlabelled" and labels[False]["head.alpha"] == "f_m+2·f_r"


def test_envelope_tables_equal_stats_json(paper_run: tuple[Path, dict[str, Any], _Report]) -> None:
    out, _, rep = paper_run
    on_disk = json.loads((out / "stats.json").read_text(encoding="utf-8"))
    assert [r["channel"] for r in on_disk["envelope"]] == ["head.ax", "head.ay", "spindle2.ax"]
    for js in on_disk["envelope"]:
        rows = [r for r in rep.tables[f"envelope-{js['channel'].replace('.', '_')}"] if r]
        assert len(rows) == len(js["lines"]) == 2 * 6  # BPFO, BPFI, BPFI ± f_r, BSF, FTF of b1 and b2
        for row, line in zip(rows, js["lines"], strict=True):
            cells = dict(row[1:])
            assert float(cells["frequency_hz"]) == pytest.approx(line["frequency_hz"], abs=HZ_ABS)
            if line["level_db"] is not None:
                assert float(cells["level_db"]) == pytest.approx(line["level_db"], abs=DB_ABS)


def test_envelope_of_a_struck_resonance_names_the_bpfo_of_b2(tmp_path: Path) -> None:
    """spindle2.ax = a 3 kHz mode struck at BPFO b2 under noise, 25.6 kHz: the report's kurtogram band holds
    3 kHz and the BPFO b2 line stands highest, > 20 dB over the floor; --no-envelope leaves it all out."""
    bpfo_b2 = next(ln.frequency_hz for ln in envelope_lines(FP6.bearings, FP6.rotation_hz) if ln.label == "BPFO b2")
    data = ringing(bpfo_b2, fn=3000.0, noise_std=0.5, seed=4)
    channel = Channel("spindle2.ax", "spindle2", "+X", "m/s^2", 25_600.0, 0.0, data)
    result = write_report(run_compare([channel], None, "paper", FP6), tmp_path / "on")
    (row,) = result["envelope"]
    lo, hi = row["band_hz"]
    assert lo <= 3000.0 <= hi
    best = max(row["lines"], key=lambda ln: ln["level_db"])
    assert best["label"] == "BPFO b2" and best["level_db"] > 20.0
    assert "envelope:spindle2.ax" in result["figures"]
    off = write_report(run_compare([channel], None, "paper", FP6, envelope=False), tmp_path / "off")
    assert off["envelope"] == [] and not any(k.startswith("envelope:") for k in off["figures"])
