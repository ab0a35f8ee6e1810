"""Pick layout, chi-square pick loads and cutting-head loads (eqs 1-12, E-L*, A-L*, A-G*)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference_loads import generate_factors_reference

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.layout import kinematics, pick_layout
from roadheader_twin.core.model.loads import (
    LoadGenerator,
    generate_factors,
    head_loads,
    load_model,
    pick_arrays,
    pick_law,
)
from roadheader_twin.core.model.projection import head_load_series
from roadheader_twin.core.model.rotor import mean_head_load


@pytest.fixture(scope="module")
def fp6():
    return load_config("fp6")


def test_layout_and_kinematics_give_the_spec_numbers(fp6) -> None:
    layout, kin = pick_layout(fp6), kinematics(fp6)
    assert layout.n_picks == 38
    assert layout.mean_radius == pytest.approx(0.460, abs=5e-4)  # A-L6 rbar
    assert kin.f_r == pytest.approx(0.9167, abs=1e-4) and kin.f_m == pytest.approx(44.92, abs=0.01)  # E-T5
    assert kin.h_max == pytest.approx(13.6e-3, abs=0.05e-3)  # A-G6
    theta = np.linspace(0, 2 * math.pi, 7200, endpoint=False)
    engaged = layout.engaged(theta).sum(axis=1)
    assert engaged.mean() == pytest.approx(38 * 120 / 360, rel=1e-3)  # arc of 120 deg (A-G5): 12.7 picks
    assert engaged.min() == 11 and engaged.max() == 15


def test_load_scale_gives_the_rated_power(fp6) -> None:
    model = load_model(fp6)
    assert model.mean_torque == pytest.approx(45.1e3, rel=2e-3)  # A-L1
    assert model.z_ref == pytest.approx(10.8e3, rel=5e-3)  # A-L2
    assert model.alpha == pytest.approx(97.2, rel=1e-3)  # A-L6
    _, _, m = mean_head_load(model)
    assert m == pytest.approx(model.mean_torque, rel=5e-4)  # revolution-averaged sum Zbar r = Mbar
    fp10 = load_model(load_config("fp10"))
    assert fp10.z_ref == pytest.approx(22.0e3, rel=5e-3) and fp10.alpha == pytest.approx(35.1, rel=2e-3)


def test_literal_eqs_9_and_10_equal_the_vector_form(fp6) -> None:
    """E-L5: with theta_i = -pi/2 - beta_i the printed sums are the physical force on the head."""
    model = load_model(fp6)
    rng = np.random.default_rng(4)
    head_angle = rng.uniform(0, 2 * math.pi, 50)
    z_f = rng.uniform(0.5, 1.5, (50, 38))
    y_f = rng.uniform(0.5, 1.5, (50, 38))
    ra, rb, _, m, _ = head_loads(model, head_angle, z_f, y_f)
    layout = model.layout
    beta = layout.beta0[None, :] + head_angle[:, None]
    engaged = layout.engaged(head_angle)
    z = np.where(engaged, model.z_ref * np.cos(beta), 0.0) * z_f
    y = model.k_y * np.where(engaged, model.z_ref * np.cos(beta), 0.0) * y_f
    theta = -math.pi / 2 - beta
    ra_lit = (z * np.sin(theta) + y * np.cos(theta)).sum(axis=1)  # eq 9
    rb_lit = (y * np.sin(theta) - z * np.cos(theta)).sum(axis=1)  # eq 10
    m_lit = (z * layout.radius).sum(axis=1)  # eq 12
    scale = np.abs(ra_lit).max()
    assert np.abs(ra - ra_lit).max() <= 1e-12 * scale
    assert np.abs(rb - rb_lit).max() <= 1e-12 * scale
    assert np.allclose(m, m_lit, rtol=1e-12)
    # the cutting resistance opposes the picks' velocity: the load torque resists the rotation (E-M8)
    assert np.all(m > 0)


def test_compiled_projection_equals_the_vectorised_one(fp6) -> None:
    model = load_model(fp6)
    rng = np.random.default_rng(8)
    theta = rng.uniform(0, 40, 200)
    z_f = rng.uniform(0.5, 1.5, (200, 38)).astype(np.float32)
    y_f = rng.uniform(0.0, 1.5, (200, 38)).astype(np.float32)
    ra, rb, rc, m, count = head_loads(model, theta, z_f.astype(float), y_f.astype(float))
    out = np.empty((200, 4))
    engaged = np.empty(200, dtype=np.uint16)
    head_load_series(theta, z_f, y_f, pick_arrays(model.layout), pick_law(model), out, engaged)
    assert np.allclose(out, np.column_stack([ra, rb, rc, m]), rtol=1e-10, atol=1e-6)
    assert np.array_equal(engaged, count)


def batch_standard_error(values: np.ndarray, statistic, batches: int = 40) -> tuple[float, float]:
    """The statistic over all samples and its standard error from batch means (rows = time)."""
    parts = np.array_split(values, batches)
    per_batch = np.array([statistic(p) for p in parts])
    return float(statistic(values)), float(per_batch.std(ddof=1) / math.sqrt(batches))


@pytest.fixture(scope="module")
def long_factors():
    config = load_config("fp6", ["load.V_Y=0.3"])  # V_Y = 0.3: Y never clips at 0, corr(Z, Y) is exact
    model = load_model(config)
    return config, model, generate_factors(config, model, 200_000, seed=11)  # 50 s x 38 picks


def test_chi_square_factor_statistics(long_factors) -> None:
    """Z/Zbar: mean 1, std V_Z, >= 1 - V_Z >= 0 (E-L3); Y/Ybar: mean 1, std V_Y; corr = R_ZY (E-L3b)."""
    config, _, factors = long_factors
    z = factors.z.astype(np.float64)
    y = factors.y.astype(np.float64)
    v_z, v_y, r_zy = config.load.V_Z, config.load.V_Y, config.load.R_ZY
    assert z.min() >= (1 - v_z) - 1e-6 and z.min() >= 0.0
    for values, target, stat in (
        (z, 1.0, np.mean), (z, v_z, np.std), (y, 1.0, np.mean), (y, v_y, np.std),
    ):
        estimate, error = batch_standard_error(values, stat)
        assert abs(estimate - target) < 5 * error, (estimate, target, error)

    def corr(block: np.ndarray) -> float:
        half = block.shape[1] // 2
        return float(np.corrcoef(block[:, :half].ravel(), block[:, half:].ravel())[0, 1])

    estimate, error = batch_standard_error(np.hstack([z, y]), corr)
    assert abs(estimate - r_zy) < 5 * error, (estimate, error)


def assert_autocorrelation_decays(z_factor: np.ndarray, alpha: float, dt: float) -> None:
    """The autocorrelation of Z/Zbar - 1 at tau = 0.5, 1, 2 / alpha is exp(-alpha tau), within 5 standard errors."""
    z = z_factor.astype(np.float64) - 1.0
    for tau in (0.5 / alpha, 1.0 / alpha, 2.0 / alpha):
        lag = round(tau / dt)

        def acf(block: np.ndarray, lag: int = lag) -> float:
            return float((block[:-lag] * block[lag:]).mean() / (block * block).mean())

        estimate, error = batch_standard_error(z, acf)
        assert abs(estimate - math.exp(-alpha * lag * dt)) < 5 * error, (tau, estimate, error)


def test_autocorrelation_decays_as_exp_minus_alpha_tau(long_factors) -> None:
    """E-L0: the squares of Gaussians correlated exp(-alpha|tau|/2) are correlated exp(-alpha|tau|)."""
    config, model, factors = long_factors
    assert_autocorrelation_decays(factors.z, model.alpha, config.load.dt)


def test_compiled_generator_equals_the_lfilter_reference(fp6) -> None:
    model = load_model(fp6)
    fast = generate_factors(fp6, model, 3000, seed=2)
    reference = generate_factors_reference(fp6, model, 3000, seed=2)
    assert np.abs(fast.z - reference.z).max() < 1e-6  # float32 factors: the same to the last bit or two
    assert np.abs(fast.y - reference.y).max() < 1e-6


def test_literal_uniform_rho_reading_is_available_and_different(fp6) -> None:
    uniform = load_config("fp6", ["load.rho_mode=uniform"])
    model = load_model(uniform)
    literal = generate_factors(uniform, model, 4000, seed=1)
    default = generate_factors(fp6, load_model(fp6), 4000, seed=1)
    assert not np.array_equal(literal.z, default.z)
    z = literal.z.astype(float) - 1
    lag1 = (z[:-1] * z[1:]).mean() / (z * z).mean()
    assert lag1 < 0.5  # rho ~ U(0, 1): E[rho^2] = 1/3, far from the OU reading's 0.976


def test_generator_blocks_concatenate_and_repeat_with_the_seed(fp6) -> None:
    a = LoadGenerator(fp6, seed=7, duration=0.3)
    b = LoadGenerator(fp6, seed=7, duration=0.3)
    blocks = [a.next_block(150) for _ in range(9) if not a.finished]
    whole = b.next_block(10_000)
    assert sum(len(x) for x in blocks) == len(whole) == 1201
    assert np.array_equal(np.concatenate([x.ra for x in blocks]), whole.ra)
    assert np.array_equal(np.concatenate([x.z_factor for x in blocks]), whole.z_factor)
    other = LoadGenerator(fp6, seed=8, duration=0.3).next_block(10_000)
    assert not np.array_equal(other.z_factor, whole.z_factor)
    mean_loads = LoadGenerator(fp6, seed=7, duration=0.3, random=False).next_block(10)
    assert np.all(mean_loads.z_factor == 1.0) and np.all(mean_loads.y_factor == 1.0)
