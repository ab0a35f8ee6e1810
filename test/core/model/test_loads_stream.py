"""The streamed pick factors of unbounded runs (A-N5s): draw order, statistics, continuity, bounded memory."""

from __future__ import annotations

import gc
import math
import tracemalloc

import numpy as np
import pytest
from reference_loads import ar1_lfilter
from test_loads import assert_autocorrelation_decays, batch_standard_error

from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.loads import (
    STREAM_CHUNK_SAMPLES,
    FactorStream,
    LoadGenerator,
    generate_factors,
    load_model,
)


@pytest.fixture(scope="module")
def fp6():
    return load_config("fp6")


@pytest.mark.parametrize("overrides", [[], ["load.rho_mode=uniform"], ["load.eta3_mode=white"]])
def test_first_chunk_is_the_finite_batch_of_one_chunk(overrides) -> None:
    """A-N5s chunk 0 draws e1, e2, e3 of shape (C, 38) first: exactly A-N5's batch of C samples."""
    config = load_config("fp6", overrides)
    model = load_model(config)
    stream = FactorStream(config, model, seed=5).window(0, STREAM_CHUNK_SAMPLES)
    batch = generate_factors(config, model, STREAM_CHUNK_SAMPLES, seed=5)
    assert np.array_equal(stream.z, batch.z) and np.array_equal(stream.y, batch.y)


def test_stream_is_the_lfilter_recursion_over_the_chunked_draws(fp6) -> None:
    """The AR(1) state continues across chunks: the stream equals one lfilter pass over the concatenated
    innovations of the A-N5s draw order (e1, e2, e3 per chunk), not a restart per chunk."""
    model = load_model(fp6)
    chunk, chunks = 500, 6
    rng = np.random.default_rng(9)
    draws = [[rng.standard_normal((chunk, 38)) for _ in range(3)] for _ in range(chunks)]
    e1, e2, e3 = (np.concatenate([d[k] for d in draws]) for k in range(3))
    load = fp6.load
    rho = math.exp(-model.alpha * load.dt / 2.0)
    z_cp = ar1_lfilter(e1, rho) ** 2 + ar1_lfilter(e2, rho) ** 2 - 2.0
    eta3 = ar1_lfilter(e3, rho * rho)
    z_ref = 1.0 + load.V_Z * z_cp / 2.0
    y_ref = np.maximum(1.0 + load.V_Y * (load.R_ZY * z_cp / 2.0 + math.sqrt(1.0 - load.R_ZY**2) * eta3), 0.0)
    got = FactorStream(fp6, model, seed=9, chunk=chunk).window(0, chunk * chunks)
    assert np.abs(got.z - z_ref).max() < 1e-6 and np.abs(got.y - y_ref).max() < 1e-6  # float32 storage
    restarted = generate_factors(fp6, model, chunk, seed=9)  # what a reset at each chunk would give for chunk 0
    assert np.array_equal(got.z[:chunk], restarted.z)


def test_factors_do_not_depend_on_the_block_sizes_asked_for(fp6) -> None:
    model = load_model(fp6)
    whole = FactorStream(fp6, model, seed=3).window(0, 3 * STREAM_CHUNK_SAMPLES + 17)
    for size in (150, 977, STREAM_CHUNK_SAMPLES + 1):
        stream = FactorStream(fp6, model, seed=3)
        parts, first = [], 0
        while first < len(whole.z):
            stop = min(first + size, len(whole.z))
            parts.append(stream.window(first, stop).z)
            first = stop
        assert np.array_equal(np.concatenate(parts), whole.z), size


@pytest.fixture(scope="module")
def long_stream():
    """50 s of streamed factors in chunks of 400 samples (500 chunk boundaries), V_Y = 0.3 (no clipping)."""
    config = load_config("fp6", ["load.V_Y=0.3"])
    model = load_model(config)
    chunk = 400
    return config, model, chunk, FactorStream(config, model, seed=21, chunk=chunk).window(0, 200_000)


def test_streamed_factor_statistics(long_stream) -> None:
    """Z/Zbar: mean 1, std V_Z (E-L3); Y/Ybar: mean 1, std V_Y (E-L3b); within 5 batch-means standard errors."""
    config, _, _, factors = long_stream
    z, y = factors.z.astype(np.float64), factors.y.astype(np.float64)
    for values, target, stat in (
        (z, 1.0, np.mean), (z, config.load.V_Z, np.std), (y, 1.0, np.mean), (y, config.load.V_Y, np.std),
    ):  # fmt: skip
        estimate, error = batch_standard_error(values, stat)
        assert abs(estimate - target) < 5 * error, (estimate, target, error)


def test_streamed_autocorrelation_decays_as_exp_minus_alpha_tau(long_stream) -> None:
    """E-L0 over the stream: lags of 0.5, 1 and 2 / alpha span chunk boundaries (400 samples = 0.1 s)."""
    config, model, _, factors = long_stream
    assert_autocorrelation_decays(factors.z, model.alpha, config.load.dt)


def test_lag_one_correlation_across_a_chunk_boundary_equals_the_one_inside(long_stream) -> None:
    """corr(z[n], z[n+1]) = 1 - E[(z[n+1] - z[n])^2] / (2 var z), at the 499 boundaries x 38 picks and inside.

    A restart at each boundary would make the boundary pairs independent (correlation 0 instead of 0.976)."""
    config, model, chunk, factors = long_stream
    z = factors.z.astype(np.float64)
    var = z.var()
    step_sq = np.diff(z, axis=0) ** 2  # row n: z[n+1] - z[n]
    at_boundary = np.zeros(len(step_sq), dtype=bool)
    at_boundary[chunk - 1 :: chunk] = True
    boundary, inside = step_sq[at_boundary].ravel(), step_sq[~at_boundary].ravel()
    corr_boundary = 1.0 - boundary.mean() / (2 * var)
    corr_inside = 1.0 - inside.mean() / (2 * var)
    # the boundary pairs lie 0.1 s = 9.7/alpha apart and the picks are independent: plain standard error
    error = boundary.std(ddof=1) / math.sqrt(len(boundary)) / (2 * var)
    assert abs(corr_boundary - corr_inside) < 5 * error, (corr_boundary, corr_inside, error)
    expected = math.exp(-model.alpha * config.load.dt)  # E-L0 at one sample
    assert corr_inside == pytest.approx(expected, abs=2e-3)
    assert corr_boundary > 0.9  # far from the 0 of a restart


def test_unbounded_generator_memory_does_not_grow_with_the_blocks_drawn(fp6) -> None:
    generator = LoadGenerator(fp6, seed=1, duration=math.inf)
    assert generator.unbounded and generator.stream is not None
    chunk_bytes = STREAM_CHUNK_SAMPLES * 38 * 4 * 2  # z and y, float32

    def draw(blocks: int) -> None:
        for _ in range(blocks):
            block = generator.next_block(400)
            assert len(block) == 400
            assert generator.stream is not None and generator.stream.held_samples <= 2 * STREAM_CHUNK_SAMPLES
        assert not generator.finished

    tracemalloc.start()
    try:
        draw(20)  # 2 chunks: the working set is allocated
        gc.collect()
        before = tracemalloc.get_traced_memory()[0]
        draw(400)  # 40 more chunks (40 s of loads, 48 MB if kept)
        gc.collect()
        grown = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert grown < chunk_bytes, grown
    assert generator.next_index == 420 * 400
    with pytest.raises(ValueError, match="dropped"):
        generator.block(0, 10)  # forward only


def test_unbounded_generator_starts_as_the_finite_run_of_one_chunk(fp6) -> None:
    """The head loads of a run of C samples (A-N5) and of an unbounded run (A-N5s) agree over those samples;
    the lost-pick fault (F-P1) and the mean loads work on the stream as on the batch."""
    dt = fp6.load.dt
    finite = LoadGenerator(fp6, seed=4, duration=(STREAM_CHUNK_SAMPLES - 1) * dt)
    assert finite.n_load == STREAM_CHUNK_SAMPLES
    endless = LoadGenerator(fp6, seed=4, duration=math.inf)
    a, b = finite.next_block(STREAM_CHUNK_SAMPLES), endless.next_block(STREAM_CHUNK_SAMPLES)
    assert np.array_equal(a.ra, b.ra) and np.array_equal(a.m, b.m)
    lost = load_config("fp6", ["faults.lost_picks.picks=[3]", "faults.lost_picks.onset=1.5"])
    blocks = LoadGenerator(lost, seed=4, duration=math.inf)
    first = [blocks.next_block(1000) for _ in range(8)]
    z = np.concatenate([x.z_factor for x in first])
    onset = round(1.5 / dt)
    assert np.all(z[onset:, 3] == 0.0) and np.all(z[:onset, 3] > 0.0)
    assert np.all(z[:, [2, 4]] > 0.0)
    mean = LoadGenerator(fp6, seed=4, duration=math.inf, random=False).next_block(500)
    assert np.all(mean.z_factor == 1.0) and np.all(mean.y_factor == 1.0)
