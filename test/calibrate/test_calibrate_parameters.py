"""The fitted set, --fit parsing and ranges, and the band grid (no simulation)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from roadheader_twin.calibrate.errors import CalibrationError
from roadheader_twin.calibrate.features import MIN_BINS, band_grid, bins_per_band, twin_axis, windowed_max
from roadheader_twin.calibrate.parameters import DEFAULT_FIT, LINEAR, LOG, fit_parameters, parse_fit
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.loads import load_model


def test_the_default_set_is_the_issue_9_set_with_numeric_starts() -> None:
    config = load_config("fp6")
    fitted = fit_parameters(config, ())
    assert [p.key for p in fitted] == ["load.V_Z", "load.V_Y", "load.alpha", "rotor.xi_h", "load.P_cut"]
    alpha = fitted[2]
    assert alpha.start == pytest.approx(load_model(config).alpha) == pytest.approx(97.2, abs=0.1)  # A-L6 auto
    assert (alpha.lower, alpha.upper) == pytest.approx((alpha.start / 10, alpha.start * 10))
    assert (fitted[0].lower, fitted[0].upper, fitted[0].scale) == (0.0, 1.0, LINEAR)  # schema range
    assert fitted[3].scale == LOG and fitted[3].range_source == "default table"
    for p in fitted:
        assert p.to_unit(p.from_unit(0.37)) == pytest.approx(0.37)
    assert [line.key for line in DEFAULT_FIT if line.when == "shell.enabled"]  # the shell hook exists


def test_the_impact_keys_join_the_default_set_only_when_the_impacts_are_on() -> None:
    keys = ["load.impacts.rate_hz", "load.impacts.amplitude", "load.impacts.duration_s"]
    on = fit_parameters(load_config("fp6", ["load.impacts.enabled=true"]), ())
    assert [p.key for p in on][-3:] == keys and len(on) == 8
    rate, amplitude, duration = on[-3:]
    assert (rate.start, rate.lower, rate.upper, rate.scale) == (1.0, 0.1, 20.0, LOG)
    assert (amplitude.start, amplitude.lower, amplitude.upper) == (0.3, 0.02, 2.0)
    assert (duration.start, duration.lower, duration.upper) == (0.02, 0.002, 0.2)
    both = fit_parameters(load_config("fp6", ["load.impacts.enabled=true", "shell.enabled=true"]), ())
    assert len(both) == 11 and [p.key for p in both][-3:] == keys
    off = fit_parameters(load_config("fp6", ["load.impacts.amplitude=0.5"]), ())  # values set, switch off
    assert not any(p.key.startswith("load.impacts.") for p in off)
    on_config = load_config("fp6", ["load.impacts.enabled=true"])
    (p,) = fit_parameters(on_config, ["load.impacts.amplitude=0.1:1"])  # --fit takes it explicitly
    assert (p.lower, p.upper, p.range_source) == (0.1, 1.0, "--fit")


@pytest.mark.parametrize(("key", "switch"), [("load.impacts.amplitude=0.1:1", "load.impacts.enabled"),
                                             ("load.impacts.rate_hz", "load.impacts.enabled"),
                                             ("shell.k_s", "shell.enabled")])
def test_fitting_a_key_of_an_option_that_is_off_is_refused(key: str, switch: str) -> None:
    # the objective does not depend on it: a zero Jacobian column, a fit that cannot move (and once a crash)
    with pytest.raises(CalibrationError, match=rf"has no effect while {switch} is false \(add --set {switch}=true\)"):
        fit_parameters(load_config("fp6"), [key])


def test_fit_ranges_narrow_the_schema_and_never_leave_it() -> None:
    config = load_config("fp6")
    (p,) = fit_parameters(config, ["rotor.xi_h=0.01:0.1"])
    assert (p.lower, p.upper, p.range_source) == (0.01, 0.1, "--fit")
    with pytest.raises(CalibrationError, match=r"bound 1\.5 lies outside the schema's range \[0, 1\]"):
        fit_parameters(config, ["load.V_Z=0.1:1.5"])
    with pytest.raises(CalibrationError, match="bound 0 lies outside"):  # P_cut's range is open at 0
        fit_parameters(config, ["load.P_cut=0:3e5"])
    with pytest.raises(CalibrationError, match=r"unknown configuration key 'load.V_X' \(did you mean load.V_[YZ]\?\)"):
        fit_parameters(config, ["load.V_X"])
    with pytest.raises(CalibrationError, match="not a continuous number"):
        fit_parameters(config, ["head.lines"])
    with pytest.raises(CalibrationError, match="start value"):
        fit_parameters(config, ["rotor.xi_h=0.05:0.1"])  # 0.03 lies outside
    with pytest.raises(CalibrationError, match="more than once"):
        fit_parameters(config, ["rotor.xi_h", "rotor.xi_h=0.01:0.1"])
    with pytest.raises(CalibrationError, match="give a finite search range"):
        fit_parameters(config, ["rotor.kh"])  # (0, inf): no range without LO:HI
    with pytest.raises(CalibrationError, match="LO = 2 must be smaller"):
        parse_fit("rotor.xi_h=2:1")
    for bad in ("rotor.xi_h=0.01", "rotor.xi_h=0.01:x", "rotor.xi_h=0.01:inf", "rotor.xi_h=nan:0.1"):
        with pytest.raises(CalibrationError, match=f"--fit {bad}: expected KEY=LO:HI with two numbers"):
            parse_fit(bad)
    assert parse_fit("rotor.xi_h= 0.01 : 0.1 ") == ("rotor.xi_h", (0.01, 0.1))  # float() takes the spaces


def test_bands_hold_enough_bins_of_both_axes() -> None:
    coarse = np.arange(0.0, 200.0, 1.25)  # a measured spectrum with 1.25 Hz lines
    edges = band_grid(1.5, 150.0, [twin_axis(), coarse])
    assert edges[0] == 1.5 and edges[-1] == pytest.approx(150.0)
    for axis in (twin_axis(), coarse):
        assert min(bins_per_band(axis, edges)) >= MIN_BINS
    assert all(b > a for a, b in itertools.pairwise(edges))


def test_a_maximum_over_windows_is_the_mean_of_the_window_maxima() -> None:
    data = np.array([1.0, -5.0, 2.0, 0.5, 3.0, -1.0, 0.0, 4.0])
    assert windowed_max(data, 1.0, None) == 5.0
    assert windowed_max(data, 1.0, 4.0) == pytest.approx((5.0 + 4.0) / 2)
    assert windowed_max(data, 1.0, 100.0) == 5.0  # a window longer than the record: the record's max
