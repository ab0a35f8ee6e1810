"""The in-kernel faults (bearing wear, race dent, unbalance, spline wear) against their analytic signatures.

Mean loads (random=False) and the accelerated step (integrator.step_control=period_error, 250 us: accurate
below 400 Hz, docs/model.md) unless said otherwise. Spectral tolerances are one bin of the record, 1/T.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fault_runs import config_with, line_amplitude, revolutions_record

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.dofs import PHIH, X2, XH, YH
from roadheader_twin.core.model import signatures
from roadheader_twin.core.model.bearing import bearing_force, make_bearing
from roadheader_twin.core.model.faults import fault_inputs, roller_gaps
from roadheader_twin.core.model.integrator import RotorIntegrator
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.core.model.step_control import resolve_step

REVOLUTIONS = 8  # 8.73 s at fp6: one bin = f_r / 8 = 0.115 Hz, below the f_r sideband spacing
BEARING_FORCE = {"b1": (0, 1), "b2": (2, 3)}  # columns of StateBlock.bearing_force


@pytest.fixture(scope="module")
def healthy() -> tuple[StateBlock, float]:
    return revolutions_record(config_with(), REVOLUTIONS)


def dent_config(bearing: str, race: str, depth: float = 2e-5) -> TwinConfig:
    return config_with(
        f"faults.race_defect.bearing={bearing}", f"faults.race_defect.race={race}",
        f"faults.race_defect.depth={depth}", "faults.race_defect.width_deg=4",
    )


# --- the dent in the roller sum ------------------------------------------------------------------------------

def gaps_of(config: TwinConfig, bearing_row: int, cage: float, spin: float, angle: float) -> np.ndarray:
    faults = fault_inputs(config, angle)
    n = getattr(config.bearings, config.faults.race_defect.bearing).n_rollers
    gaps = np.empty(n)
    clearance = getattr(config.bearings, config.faults.race_defect.bearing).clearance
    roller_gaps(faults, bearing_row, clearance, cage, spin, 10.0, 0, n, gaps)
    return gaps


@pytest.mark.parametrize("race", ["outer", "inner"])
def test_the_dent_deepens_the_gap_of_the_rollers_over_it_only(race: str) -> None:
    """Outer race: the dent is fixed in space at angle_deg; inner race: it turns with the spindle (E-M2)."""
    config = dent_config("b2", race)
    n = config.bearings.b2.n_rollers
    spin = 1.0
    cage = make_bearing(config.bearings.b2, 1.0).cage_ratio * spin
    angle = cage + 2 * math.pi * 5 / n - (spin if race == "inner" else 0.0)  # centred on roller 5
    gaps = gaps_of(config, 1, cage, spin, angle)
    expected = np.full(n, config.bearings.b2.clearance)
    expected[5] += 2e-5
    np.testing.assert_array_equal(gaps, expected)
    assert np.all(gaps_of(config, 0, cage, spin, angle) == config.bearings.b2.clearance)  # the other bearing row


def test_the_bearing_tangent_with_a_dent_is_the_exact_derivative() -> None:
    """Central differences of [Fx, Fy] against [kxx, kxy, kyy] with a 30 um dent under a loaded roller (E-M7)."""
    config = dent_config("b2", "outer", 3e-5)
    bearing = make_bearing(config.bearings.b2, 1.0)
    cage = 0.31
    load_dir = cage + 2 * math.pi * 20 / bearing.n_rollers  # roller 20 carries the most load
    gaps = gaps_of(config, 1, cage, 0.0, load_dir)
    assert gaps[20] > bearing.clearance  # the dent is under the loaded roller
    x, y = 1.2e-4 * math.cos(load_dir) + 3e-6, 1.2e-4 * math.sin(load_dir) - 2e-6
    out = bearing_force(bearing, x, y, cage, gaps)
    assert not np.allclose(out, bearing_force(bearing, x, y, cage))  # the dent changes the force
    h = 1e-10
    dfx = (bearing_force(bearing, x + h, y, cage, gaps) - bearing_force(bearing, x - h, y, cage, gaps)) / (2 * h)
    dfy = (bearing_force(bearing, x, y + h, cage, gaps) - bearing_force(bearing, x, y - h, cage, gaps)) / (2 * h)
    np.testing.assert_allclose([dfx[0], dfx[1], dfy[1]], [out[2], out[3], out[4]], rtol=1e-5)
    assert dfy[0] == pytest.approx(out[3], rel=1e-5)


# --- race defect: the line at BPFO / BPFI ------------------------------------------------------------------------

@pytest.mark.parametrize(("bearing", "race"), [("b1", "outer"), ("b2", "outer"), ("b1", "inner"), ("b2", "inner")])
def test_a_race_dent_puts_its_line_within_one_bin_of_the_defect_frequency(
    healthy: tuple[StateBlock, float], bearing: str, race: str
) -> None:
    """The dent's part of the bearing force (faulty minus healthy, same mean loads): its strongest line below
    the first mode (36.6 Hz) is BPFO (outer) or BPFI (inner, eq 15 radii) within one bin 1/T; an inner-race
    dent's line carries f_r sidebands (it passes the load zone once per revolution)."""
    config = dent_config(bearing, race)
    faulty, _ = revolutions_record(config, REVOLUTIONS)
    base, _ = healthy
    f_r = signatures.rotation_hz(config)
    cfg = getattr(config.bearings, bearing)
    f_d = signatures.bpfo_hz(cfg, f_r) if race == "outer" else signatures.bpfi_hz(cfg, f_r)
    n = len(faulty)
    bin_hz = 1.0 / (n * faulty.period)
    freq = np.fft.rfftfreq(n, faulty.period)
    window = np.hanning(n)
    diff = faulty.bearing_force - base.bearing_force
    power = sum(np.abs(np.fft.rfft(window * (diff[:, c] - diff[:, c].mean()))) ** 2 for c in BEARING_FORCE[bearing])
    band = (freq > 2.0) & (freq < 30.0)
    peak = freq[np.argmax(np.where(band, power, 0.0))]
    assert abs(peak - f_d) <= bin_hz
    if race == "inner":
        line = power[np.argmin(abs(freq - f_d))]
        for side in (f_d - f_r, f_d + f_r):
            assert power[np.argmin(abs(freq - side))] > 0.3 * line


# --- head unbalance: m e w^2 through the receptance ----------------------------------------------------------------

def test_unbalance_gives_its_1xfr_line_at_m_e_w2_over_the_head_receptance(healthy: tuple[StateBlock, float]) -> None:
    """50 kg*m (1.66 kN at fp6): the 1 x f_r head displacement, faulty minus healthy, against
    signatures.unbalance_response in amplitude and phase (the record starts at t0)."""
    config = config_with("faults.unbalance.mass_eccentricity=50", "faults.unbalance.angle_deg=30")
    faulty, t0 = revolutions_record(config, REVOLUTIONS)
    base, _ = healthy
    f_r = signatures.rotation_hz(config)
    expected = signatures.unbalance_response(config)
    assert expected.force == pytest.approx(50 * (2 * math.pi * f_r) ** 2)
    phase = np.exp(2j * math.pi * f_r * t0)
    for dof in (XH, YH):
        measured = line_amplitude(faulty.q[:, dof], faulty.period, f_r)
        measured -= line_amplitude(base.q[:, dof], base.period, f_r)
        ratio = measured / (expected.displacement[dof] * phase)
        assert abs(ratio) == pytest.approx(1.0, abs=0.03)  # measured 1.000 / 1.010 (x / y)
        assert abs(np.angle(ratio)) < 0.03


# --- spline wear: the f_m line of head.alpha -----------------------------------------------------------------------

@pytest.mark.parametrize("override", ["faults.spline_wear.eps_gc=0.1", "faults.spline_wear.kgc_loss=0.3"])
def test_spline_wear_raises_the_mesh_line_of_the_head_torsion_to_its_analytic_value(
    healthy: tuple[StateBlock, float], override: str
) -> None:
    """f_m = z f_r = 44.9 Hz (odd order: no mean-load line there): the head's torsional acceleration against
    signatures.spline_mesh_response (eps Mbar between phi_2 and phi_h; k_gc lost in the linearisation)."""
    config = config_with(override)
    faulty, _ = revolutions_record(config, REVOLUTIONS)
    base, _ = healthy
    f_m = config.rotor.spline_teeth * signatures.rotation_hz(config)
    before = abs(line_amplitude(base.qdd[:, PHIH], base.period, f_m))
    after = abs(line_amplitude(faulty.qdd[:, PHIH], faulty.period, f_m))
    assert before == pytest.approx(signatures.spline_mesh_response(config_with()).acceleration[PHIH], rel=0.03)
    assert after == pytest.approx(signatures.spline_mesh_response(config).acceleration[PHIH], rel=0.05)
    assert after > 1.4 * before


# --- bearing wear: the bearing-dominated mode goes down as the linearised modes say --------------------------------

def ringdown_hz(config: TwinConfig, kick: float = 1e-4) -> float:
    """Frequency in Hz of the x2 free response: a velocity kick of x2 at 1 s under mean loads, minus the same
    run unkicked (the perturbation about the loaded, rotating bearing), peak of its zero-padded spectrum in
    60-150 Hz."""
    config = resolve_step(config)
    records = []
    for dv in (0.0, kick):
        generator = LoadGenerator(config, seed=1, duration=2.0, random=False)
        integrator = RotorIntegrator(config)
        integrator.feed(generator.next_block(round(1.0 / config.load.dt)))
        integrator.v[X2] += dv
        records.append(integrator.feed(generator.next_block(generator.n_load)))
    free = records[1].q[:, X2] - records[0].q[:, X2]
    n_fft = 1 << 18
    freq = np.fft.rfftfreq(n_fft, records[0].period)
    spectrum = np.abs(np.fft.rfft(free, n_fft))
    band = (freq > 60.0) & (freq < 150.0)
    return float(freq[np.argmax(np.where(band, spectrum, 0.0))])


@pytest.mark.parametrize("clearance", [None, 1e-4, 4e-4])
def test_bearing_wear_lowers_the_x2_mode_as_the_linearised_modes_predict(clearance: float | None) -> None:
    """b2 worn to 100 / 400 um (a step at onset 0): the x2-dominated mode of the kernel's free response against
    model.modes at the worn clearance (104.2 -> 102.1 -> 97.2 Hz). Tolerance 1.5 Hz: a quarter of the
    half-power bandwidth 2 zeta f = 6.4 Hz of that mode (zeta = 0.031), the width of the free response's line."""
    overrides = [] if clearance is None else ["faults.bearing_wear.bearing=b2",
                                              f"faults.bearing_wear.clearance_final={clearance}"]
    config = config_with(*overrides)
    gap = config.bearings.b2.clearance if clearance is None else clearance
    (mode,) = [m for m in signatures.bearing_modes(config, gap) if m.dominant_dof == "x2"]
    assert ringdown_hz(config) == pytest.approx(mode.frequency_hz, abs=1.5)  # measured 104.4 / 102.5 / 97.9


def mean_load_journal(config: TwinConfig, clearance: float) -> np.ndarray:
    """(x2, y2) in m of the cage-averaged static equilibrium under the mean load with b2 at `clearance` (A-D1)."""
    rotor = signatures.worn_rotor(config, clearance)  # a replaced Rotor solves its own equilibrium
    return np.asarray(rotor.equilibrium.q_lat[2:4])


def test_bearing_wear_at_a_rate_moves_the_journal_to_the_worn_equilibrium() -> None:
    """b2 wearing at 20 um/s from 1 s, capped at 120 um (reached at 6 s): the journal's mean position over a
    revolution, before the onset and after the cap, against the mean-load equilibrium at 20 and 120 um."""
    config = config_with("faults.bearing_wear.bearing=b2", "faults.bearing_wear.clearance_rate=2e-5",
                         "faults.bearing_wear.clearance_final=1.2e-4", "faults.bearing_wear.onset=1.0")
    generator = LoadGenerator(resolve_step(config), seed=1, duration=8.5, random=False)
    state = RotorIntegrator(resolve_step(config)).feed(generator.next_block(generator.n_load))
    per_rev = round(1.0 / signatures.rotation_hz(config) / state.period)
    early, late = state.q[:per_rev, 3:5].mean(axis=0), state.q[-per_rev:, 3:5].mean(axis=0)
    expected_early = mean_load_journal(config, config.bearings.b2.clearance)
    expected_late = mean_load_journal(config, 1.2e-4)
    moved = np.linalg.norm(expected_late - expected_early)
    assert np.linalg.norm(early - expected_early) < 0.05 * moved
    assert np.linalg.norm(late - expected_late) < 0.05 * moved


# --- live switch: the same as an onset ----------------------------------------------------------------------------

def test_faults_set_at_a_block_boundary_are_the_run_with_that_onset_bit_for_bit() -> None:
    """set_faults at 1.0 s (live) against the configuration with onset 1.0 s from the start (offline)."""
    fields = ["faults.unbalance.mass_eccentricity=40", "faults.race_defect.depth=1e-5",
              "faults.spline_wear.eps_gc=0.05", "faults.bearing_wear.clearance_final=6e-5",
              "faults.race_defect.race=inner"]
    onsets = [f"faults.{k}.onset=1.0" for k in ("unbalance", "race_defect", "spline_wear", "bearing_wear")]
    offline_cfg = resolve_step(config_with(*fields, *onsets))
    generator = LoadGenerator(offline_cfg, seed=4, duration=1.5)
    offline = RotorIntegrator(offline_cfg).feed(generator.next_block(generator.n_load))
    healthy_cfg = resolve_step(config_with())
    generator = LoadGenerator(healthy_cfg, seed=4, duration=1.5)
    live = RotorIntegrator(healthy_cfg)
    first = live.feed(generator.next_block(4000))  # to 1.0 s
    live.set_faults(offline_cfg)
    second = live.feed(generator.next_block(generator.n_load))
    assert np.array_equal(np.concatenate([first.qdd, second.qdd]), offline.qdd)
    generator = LoadGenerator(healthy_cfg, seed=4, duration=1.5)
    healthy = RotorIntegrator(healthy_cfg).feed(generator.next_block(generator.n_load))
    switch = len(first)
    assert np.array_equal(healthy.qdd[:switch], offline.qdd[:switch])
    assert not np.allclose(healthy.qdd[switch + 10:], offline.qdd[switch + 10:])
