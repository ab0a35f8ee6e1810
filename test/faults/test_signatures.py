"""Analytic fault signatures (model.signatures) and the fault labels of `compare` (analysis.peaks)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.analysis.condition import RunCondition
from roadheader_twin.analysis.peaks import candidate_lines, find_psd_peaks
from roadheader_twin.analysis.spectra import welch_psd
from roadheader_twin.core.channels import Channel
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model import signatures as sig
from roadheader_twin.core.model.faults import active_faults, clearance_at, dent_depth, wrap_angle
from roadheader_twin.core.model.rotor import build_rotor, mean_head_load

FR = 55.0 / 60.0  # E-T5


def test_defect_frequencies_from_the_a_b1_radii() -> None:
    c = load_config("fp6")
    # A-B1: b1 r = 124 mm, R = 156 mm, N_b = 24; b2 r = 136.5 mm, R = 163.5 mm, N_b = 31 (E-M2: outer ring fixed)
    assert sig.cage_hz(c.bearings.b1, FR) == pytest.approx(FR * 124 / 280)
    assert sig.bpfo_hz(c.bearings.b1, FR) == pytest.approx(24 * FR * 124 / 280)  # 9.743 Hz
    assert sig.bpfi_hz(c.bearings.b1, FR) == pytest.approx(24 * FR * 156 / 280)  # 12.257 Hz
    assert sig.bpfo_hz(c.bearings.b2, FR) == pytest.approx(31 * FR * 136.5 / 300)  # 12.930 Hz
    for b in (c.bearings.b1, c.bearings.b2):  # a roller meets outer and inner race points N_b f_r times in all
        assert sig.bpfo_hz(b, FR) + sig.bpfi_hz(b, FR) == pytest.approx(b.n_rollers * FR)


def test_a_healthy_configuration_has_no_fault_and_no_fault_line() -> None:
    c = load_config("fp6")
    assert active_faults(c) == () and sig.fault_lines(c) == ()
    assert RunCondition.from_config(c, with_modes=False).fault_lines == ()
    assert "fault_lines" not in RunCondition.from_config(c, with_modes=False).describe()


@pytest.mark.parametrize(
    ("override", "kind"),
    [
        ("faults.bearing_wear.clearance_rate=1e-6", "bearing_wear"),
        ("faults.bearing_wear.clearance_final=5e-5", "bearing_wear"),
        ("faults.race_defect.depth=1e-5", "race_defect"),
        ("faults.lost_picks.picks=[4]", "lost_picks"),
        ("faults.unbalance.mass_eccentricity=1", "unbalance"),
        ("faults.spline_wear.kgc_loss=0.1", "spline_wear"),
        ("faults.spline_wear.eps_gc=0.05", "spline_wear"),
    ],
)
def test_each_severity_switches_its_fault_on(override: str, kind: str) -> None:
    assert active_faults(load_config("fp6", [override])) == (kind,)


def test_wear_below_the_clearance_is_no_wear() -> None:
    # b2 clearance 20 um (T1): a final value at or below it changes nothing
    assert active_faults(load_config("fp6", ["faults.bearing_wear.clearance_final=2e-5"])) == ()
    assert clearance_at(2e-5, 0.0, 1e-5, 0.0, 5.0) == 2e-5
    assert clearance_at(2e-5, 1e-5, 5e-5, 1.0, 0.5) == 2e-5  # before onset
    assert clearance_at(2e-5, 1e-5, 5e-5, 1.0, 2.0) == pytest.approx(3e-5)  # ramp
    assert clearance_at(2e-5, 1e-5, 5e-5, 1.0, 9.0) == 5e-5  # capped
    assert clearance_at(2e-5, 0.0, 5e-5, 1.0, 1.0) == 5e-5  # step at onset


def test_dent_profiles() -> None:
    half = math.radians(2.0)
    assert dent_depth(0.0, half, 1e-5, 0) == 1e-5 and dent_depth(half * 1.01, half, 1e-5, 0) == 0.0
    assert dent_depth(0.0, half, 1e-5, 1) == pytest.approx(1e-5)
    assert dent_depth(half / 2, half, 1e-5, 1) == pytest.approx(0.5e-5)
    assert wrap_angle(2 * math.pi + 0.1) == pytest.approx(0.1) and wrap_angle(math.pi) == pytest.approx(math.pi)


def test_unbalance_receptance_tends_to_the_static_compliance() -> None:
    """At 1 x f_r (0.92 Hz, far below the 36.6 Hz first mode) the head's response to m e w^2 is quasi-static:
    |x| = |K_lin^-1 F| within (f_r / f_1)^2 ~ 1e-3."""
    c = load_config("fp6", ["faults.unbalance.mass_eccentricity=10"])
    rotor = build_rotor(c)
    response = sig.unbalance_response(c, rotor)
    assert response.force == pytest.approx(10 * (2 * math.pi * FR) ** 2)
    k = sig.linearised_stiffness(rotor)
    lateral = [0, 1, 3, 4, 6, 7]
    static = np.linalg.solve(k[np.ix_(lateral, lateral)], np.array([0, 0, 0, 0, response.force, 0.0]))
    assert abs(response.displacement[6]) == pytest.approx(abs(static[4]), rel=3e-3)


def test_bpfo_coincides_with_the_varying_compliance_line() -> None:
    """With the outer ring fixed the healthy bearing already excites N_b f_c (A-B1): an outer-race dent adds
    impulses at the same frequency and its harmonics, so BPFO is told from the healthy line by its level."""
    c = load_config("fp6", ["faults.race_defect.depth=1e-5"])
    lines = {ln.label: ln.frequency_hz for ln in sig.fault_lines(c)}
    condition = RunCondition.from_config(c, with_modes=False)
    assert lines["BPFO b2"] == pytest.approx(condition.bearings[1].frequency(FR))


def test_compare_labels_the_fault_lines_of_the_runs_configuration() -> None:
    c = load_config("fp6", ["faults.race_defect.bearing=b1", "faults.race_defect.race=inner",
                            "faults.race_defect.depth=1e-5", "faults.unbalance.mass_eccentricity=5",
                            "faults.spline_wear.eps_gc=0.1", "rotor.eps_h=0.05"])
    bpfi = sig.bpfi_hz(c.bearings.b1, FR)
    parts = [(2.0, bpfi, "BPFI b1"), (1.0, bpfi - FR, "BPFI b1−f_r"), (1.0, FR, "1×f_r unbalance"),
             (1.0, 49 * FR + 3 * FR, "f_m+3·f_r spline wear")]
    fs, n = 2048.0, 2048 * 20
    t = np.arange(n) / fs
    x = sum(a * np.sin(2 * np.pi * f * t) for a, f, _ in parts)
    x = x + np.random.default_rng(1).normal(0.0, 0.05, n)
    channel = Channel("head.ax", "head", "+X", "m/s^2", fs, 0.5, x)
    condition = RunCondition.from_config(c, with_modes=False)
    peaks = find_psd_peaks(welch_psd(channel), lines=candidate_lines(condition))
    for _, f, label in parts:
        near = [p for p in peaks if abs(p.frequency - f) <= 0.25]
        assert near and max(near, key=lambda p: p.level_db).label == label
    healthy = RunCondition.from_config(load_config("fp6"), with_modes=False)
    plain = find_psd_peaks(welch_psd(channel), lines=candidate_lines(healthy))
    assert not any("BPFI" in p.label or "unbalance" in p.label for p in plain)
    assert "BPFI b1" in condition.describe()["fault_lines"]


def test_load_zone_with_the_shell_is_the_bearing_force_direction_by_hand() -> None:
    """Statics by hand (eqs 23-31, S-H1, S-H2): the spring k_b carries all of bearing 1's load, so the journal of
    b1 pushes its rollers with F1 = k_b (q2 - q1); b2 takes the rest, F1 + F2 = (Rb, Ra), the mean head load;
    the shell, held by k_s alone, moves by (Rb, Ra) / k_s. The load zone is F's direction - the same as without
    the shell, which only translates the rotor - not the direction of the journal's own displacement."""
    config = load_config("fp6", ["shell.enabled=true"])
    rotor = build_rotor(config)
    q = rotor.equilibrium.q_lat  # x1 y1 x2 y2 xh yh xs ys
    ra, rb, _ = mean_head_load(rotor.loads)
    kb = config.rotor.kb
    f1 = np.array([kb * (q[2] - q[0]), kb * (q[3] - q[1])])
    f2 = np.array([rb, ra]) - f1
    assert sig.load_zone_angle(config, "b1", rotor) == pytest.approx(math.atan2(f1[1], f1[0]), abs=1e-9)
    assert sig.load_zone_angle(config, "b2", rotor) == pytest.approx(math.atan2(f2[1], f2[0]), abs=1e-9)
    np.testing.assert_allclose(q[6:], np.array([rb, ra]) / config.shell.k_s, rtol=1e-9)
    plain = load_config("fp6")
    for bearing in ("b1", "b2"):
        without = sig.load_zone_angle(plain, bearing)
        assert sig.load_zone_angle(config, bearing, rotor) == pytest.approx(without, abs=1e-9)
