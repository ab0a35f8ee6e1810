"""RunCondition: the lines of the peak labeller come from the run's configuration, and the modes' windows."""

from __future__ import annotations

import pytest

from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.analysis.peaks import candidate_lines, find_psd_peaks, label_frequency
from roadheader_twin.analysis.spectra import welch_psd
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import run


def test_fp6_lines_are_the_spec_numbers() -> None:
    cond = RunCondition.from_config(load_config("fp6"))
    assert cond.rotation_hz == pytest.approx(0.9167, abs=5e-5) and cond.mesh_hz == pytest.approx(44.92, abs=5e-3)
    # A-B1: cage ratios 0.4429 / 0.455 from the radii, 9.74 / 12.93 Hz at fp = 6
    assert [round(b.cage_ratio, 4) for b in cond.bearings] == [0.4429, 0.455]
    assert [round(b.frequency(cond.rotation_hz), 2) for b in cond.bearings] == [9.74, 12.93]
    assert not cond.mesh_reaches_lateral  # A-S3: eps_h = 0 by default
    yh = next(m for m in cond.modes if m.dof == "yh")
    assert yh.frequency_hz == pytest.approx(40.27, abs=0.01) and yh.damping_ratio == pytest.approx(0.0106, abs=1e-4)
    low, high = yh.window_hz
    # the band over mean power x (1 -+ 0.5), widened by zeta f: the bearings stiffen with load
    assert low < yh.low_hz < yh.frequency_hz < yh.high_hz < high
    assert yh.frequency_hz - low == pytest.approx(yh.frequency_hz - yh.low_hz + yh.damping_ratio * yh.frequency_hz)


def test_the_mesh_label_follows_the_configured_spline_teeth() -> None:
    """Issue 8: with --set rotor.spline_teeth=50 the report still labelled f_m as 49 f_r."""
    cond = RunCondition.from_config(load_config("fp6", ["rotor.spline_teeth=50"]), with_modes=False)
    assert cond.mesh_teeth == 50 and cond.describe()["fm_hz"] == pytest.approx(50 * 55 / 60)
    lines = candidate_lines(cond)
    assert label_frequency(50 * 55 / 60, lines, 0.01)[0] == "f_m"
    assert label_frequency(49 * 55 / 60, lines, 0.01)[0] == "f_m−f_r"


def test_bearing_lines_follow_the_configured_rollers() -> None:
    cond = RunCondition.from_config(load_config("fp6", ["bearings.b1.n_rollers=20"]), with_modes=False)
    f_b1 = 20 * 0.124 / 0.280 * 55 / 60
    assert label_frequency(f_b1, candidate_lines(cond), 0.01)[0] == "f_b1 (20·0.4429·f_r)"


@pytest.fixture(scope="module")
def fp6_head_ay(tmp_path_factory: pytest.TempPathFactory) -> tuple[float, RunCondition]:
    """The top head.ay PSD peak of the real 20 s fp6 run (seed 1, A-N8 PSD), and the run's condition."""
    config = load_config("fp6")
    result = run(config, 1, 20.0)
    channels = acceleration_channels(result.state(), result.warmup, sensor_channels(config))
    head_ay = next(c for c in channels if c.name == "head.ay")
    cond = RunCondition.from_config(config)
    peaks = find_psd_peaks(welch_psd(head_ay), lines=candidate_lines(cond, mesh=False))
    return peaks[0].frequency, cond


def test_the_real_fp6_head_ay_peak_is_the_yh_mode(fp6_head_ay: tuple[float, RunCondition]) -> None:
    """Issue 8: the 39.5 Hz head.ay peak was 'broadband' though it is the y_h mode (40.3 Hz linearised)."""
    frequency, cond = fp6_head_ay
    assert frequency == pytest.approx(39.5, abs=0.25)
    label, _ = label_frequency(frequency, candidate_lines(cond, mesh=False), 0.25)
    assert label == "mode yh"
    yh = next(m for m in cond.modes if m.dof == "yh")
    # the half-power half-width alone would not reach it: the load band is what explains the shift
    assert abs(frequency - yh.frequency_hz) > 0.25 + yh.damping_ratio * yh.frequency_hz


def test_no_modes_without_a_config_path() -> None:
    cond = RunCondition.from_config(load_config("fp10"), with_modes=False)
    assert cond.modes == () and cond.speed_rpm == 27.0 and cond.name == "fp10"
