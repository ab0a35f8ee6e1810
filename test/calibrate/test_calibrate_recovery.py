"""Parameter recovery (issue 9 §4): the twin's own synthetic measurement, calibrated back through the CLI.

The measurement: fp6 at parameters away from their defaults (calibrate_helpers.TRUE_VALUES), seed 777, 120 s,
an ideal 2048 Hz acquisition written as UFF 58 with channel names and points of its own. `calibrate --map` on a
real LocalCluster of 2 workers fits the default set from the defaults with seeds 1..8 of 20 s each. Every
parameter it calls identifiable must hold its true value inside its 95 % interval, every channel's RMS must be
within 3 % of the measurement's, and the overlay it writes must run as a condition.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from calibrate_helpers import MEASURED_NAMES, TRUE_VALUES, map_arguments, twin, write_measurement

from roadheader_twin.core.config import config_value, load_config

pytestmark = pytest.mark.slow

MEASUREMENT_S = 120.0
SEEDS = 8
DURATION_S = 20.0
RMS_TOLERANCE = 0.03


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    folder = tmp_path_factory.mktemp("recovery")
    uff = write_measurement(folder / "machine.uff", MEASUREMENT_S)
    out = folder / "calibrated"
    done = twin("calibrate", "--condition", "fp6", "--reference", str(uff), *map_arguments(), "--seeds", str(SEEDS),
                "--duration", str(DURATION_S), "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out, json.loads((out / "calibration.json").read_text(encoding="utf-8"))


def test_identifiable_parameters_hold_their_true_values(calibrated: tuple[Path, dict[str, object]]) -> None:
    _, data = calibrated
    parameters = data["parameters"]
    assert isinstance(parameters, dict)
    assert set(parameters) == set(TRUE_VALUES)
    identifiable = [k for k, p in parameters.items() if p["identifiable"]]
    assert len(identifiable) >= 3, parameters  # four channels with spectra must pin most of the default set
    for key in identifiable:
        low, high = parameters[key]["ci95"]
        assert low <= TRUE_VALUES[key] <= high, (key, parameters[key])
    objective = data["objective"]
    assert isinstance(objective, dict)
    assert objective["final"] < 0.05 * objective["initial"]


def test_channel_rms_within_three_percent(calibrated: tuple[Path, dict[str, object]]) -> None:
    _, data = calibrated
    channels = data["channels"]
    assert isinstance(channels, dict)
    assert set(channels) == set(MEASURED_NAMES)
    for name, c in channels.items():
        assert abs(c["rms_after"] / c["reference_rms"] - 1.0) <= RMS_TOLERANCE, (name, c)
        assert abs(c["rms_before"] / c["reference_rms"] - 1.0) > RMS_TOLERANCE  # the fit had something to do


def test_the_overlay_is_a_condition(calibrated: tuple[Path, dict[str, object]]) -> None:
    out, data = calibrated
    overlay = out / "calibrated.yaml"
    config = load_config(str(overlay))
    parameters = data["parameters"]
    assert isinstance(parameters, dict)
    for key, p in parameters.items():
        assert config_value(config, key) == pytest.approx(p["value"], rel=1e-12)
    assert config.condition == "fp6" and config.drive.speed_rpm == 55.0
    done = twin("modes", "--condition", str(overlay), "--json")
    assert done.returncode == 0, done.stderr
    report = (out / "report.html").read_text(encoding="utf-8")
    assert 'id="parameters-table"' in report and "data:image/png;base64," in report
    assert report.count("<figure>") >= len(MEASURED_NAMES) + 2  # PSDs, convergence, correlations
