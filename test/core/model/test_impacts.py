"""The impact option (load.impacts, docs/model.md S-I1 to S-I5): its statistics, how it acts on the head loads,
and that it leaves the chi-square draws and the default run alone."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from twin_cli import run_twin

from roadheader_twin.core.config import SCHEMA, load_config
from roadheader_twin.core.model.impacts import FADE, MAX_RATE_HZ, PULSE_MEAN, ImpactProcess, mean_load_factor
from roadheader_twin.core.model.loads import LoadGenerator

IMPACTS_ON = ["load.impacts.enabled=true"]


def impacts(*settings: str) -> list[str]:
    return IMPACTS_ON + [f"load.impacts.{s}" for s in settings]


def gain_record(process: ImpactProcess, seconds: float, step: float, chunk_s: float = 100.0) -> np.ndarray:
    """1 + g(t) on t = 0, step, ... < seconds, read forward in chunks (as an unbounded run reads it)."""
    parts = []
    per_chunk = round(chunk_s / step)
    for first in range(0, round(seconds / step), per_chunk):
        parts.append(process.gain((first + np.arange(per_chunk)) * step))
    return np.concatenate(parts)


def test_rate_and_mean_amplitude_are_recovered_from_a_long_record() -> None:
    rate, amplitude, duration, seconds, step = 0.5, 0.4, 0.01, 4000.0, 5e-4
    config = load_config("fp6", impacts(f"rate_hz={rate}", f"amplitude={amplitude}", f"duration_s={duration}"))
    g = gain_record(ImpactProcess(config.load.impacts, seed=3), seconds, step) - 1.0
    assert g.min() >= 0.0
    pulse = g > 0.0
    starts = np.flatnonzero(pulse[1:] & ~pulse[:-1]) + 1
    stops = np.flatnonzero(pulse[:-1] & ~pulse[1:]) + 1
    starts, stops = starts[: stops.size], stops[stops > starts[0]][: starts.size]
    # S-I5: the visible events (weight w > 0) are a Poisson process of rate lambda (1 + FADE/2); a pulse that
    # overlaps the next one (probability 1 - exp(-visible T)) shows as one, longer
    visible = rate * (1 + FADE / 2)
    expected = visible * seconds * math.exp(-visible * duration)
    n = starts.size
    assert abs(n - expected) < 4.0 * math.sqrt(visible * seconds)  # Poisson count: sd sqrt(rate T_rec)
    rate_hat = n / ((1 + FADE / 2) * seconds * math.exp(-visible * duration))
    assert rate_hat == pytest.approx(rate, rel=4.0 / math.sqrt(rate * seconds))
    single = (stops - starts) * step <= duration + 2 * step
    peaks = np.array([g[a:b].max() for a, b in zip(starts[single], stops[single], strict=True)])
    # a sampled half-sine peaks within cos(pi step / (2 T)) of its amplitude (0.3 % here). A visible event's
    # amplitude is A E w: mean A / (1 + FADE/2) (E[w | w > 0]), so A-hat = mean * (1 + FADE/2); its second
    # moment 2 A^2 (1 - FADE/6) / (1 + FADE/2). Sd of the mean of N: at most sqrt(2) A / sqrt(N); of the mean
    # of squares at most sqrt(24) A^2 / sqrt(N) (E[E^4] = 24)
    low = math.cos(math.pi * step / (2 * duration))
    amplitude_hat = peaks.mean() * (1 + FADE / 2)
    sd_mean = math.sqrt(2) * amplitude * (1 + FADE / 2) / math.sqrt(peaks.size)
    assert low * amplitude - 4 * sd_mean < amplitude_hat < amplitude + 4 * sd_mean
    second = 2 * amplitude**2 * (1 - FADE / 6) / (1 + FADE / 2)
    assert np.mean(peaks**2) == pytest.approx(second, abs=4 * math.sqrt(24) * amplitude**2 / math.sqrt(peaks.size))


def test_the_mean_gain_is_campbells_lambda_a_t_two_over_pi() -> None:
    rate, amplitude, duration, seconds, step = 5.0, 1.0, 0.05, 2000.0, 1e-3
    config = load_config("fp6", impacts(f"rate_hz={rate}", f"amplitude={amplitude}", f"duration_s={duration}"))
    g = gain_record(ImpactProcess(config.load.impacts, seed=8), seconds, step) - 1.0
    excess = rate * amplitude * duration * PULSE_MEAN
    assert mean_load_factor(config.load.impacts) == pytest.approx(1.0 + excess)
    # sd of a time mean of shot noise over T_rec: sqrt(lambda E[a^2] (integral of the pulse)^2 / T_rec)
    sd = math.sqrt(rate * 2 * amplitude**2 * (duration * PULSE_MEAN) ** 2 / seconds)
    assert abs(g.mean() - excess) < 4 * sd + 1e-3 * excess  # + the Riemann sum's error on the 1 ms grid
    # and its variance: lambda E[(a w)^2] integral of the pulse squared = lambda 2 A^2 (1 - FADE/6) T / 2. The
    # sample variance scatters by ~sqrt((2 + kurtosis excess) T / T_rec) = 3 % (excess ~9 / (lambda T) = 36)
    assert g.var() == pytest.approx(rate * amplitude**2 * duration * (1 - FADE / 6), rel=0.1)


def test_a_change_of_the_parameters_moves_no_event_and_changes_the_gain_continuously() -> None:
    times = np.arange(80_000) * 2.5e-4  # 20 s

    def process(rate: float, amplitude: float = 0.3, duration: float = 0.02) -> ImpactProcess:
        return ImpactProcess(load_config("fp6", impacts(f"rate_hz={rate}", f"amplitude={amplitude}",
                                                        f"duration_s={duration}")).load.impacts, seed=2)
    low, high = process(1.0).events(0.0, 20.0), process(2.0).events(0.0, 20.0)
    assert set(low.times) <= set(high.times)  # common random numbers: a higher rate adds events, moves none
    common = np.isin(high.times, low.times)
    assert np.all(high.amplitudes[common] >= low.amplitudes)  # and raises the fading ones' weights
    base = process(1.0).gain(times)
    # a relative change d of lambda changes a weight by at most d (1 + FADE/2) / FADE (S-I5)
    for d in (1e-4, 1e-3):
        moved = process(1.0 * (1 + d)).gain(times)
        # amplitude A E w with E a unit exponential: E < 10 for all ~22 visible events but with p = 1e-3
        bound = d * (1 + FADE / 2) / FADE * 0.3 * 10.0 * 2  # and at most two pulses overlap here
        assert 0.0 < np.abs(moved - base).max() <= bound
    scaled = process(1.0, amplitude=0.33).gain(times) - 1.0  # the amplitude scales every event, moves none
    np.testing.assert_allclose(scaled, (base - 1.0) * 1.1, rtol=1e-9, atol=1e-15)


def stream_blocks(overrides: list[str], seed: int, seconds: float, block: int = 4000) -> list:
    generator = LoadGenerator(load_config("fp6", overrides), seed, math.inf)
    return [generator.next_block(block) for _ in range(round(seconds / (block * generator.period)))]


def test_an_event_scales_the_engaged_picks_and_so_every_head_load_by_the_gain() -> None:
    on = impacts("rate_hz=5", "amplitude=1.0", "duration_s=0.05")
    seconds = 100.0
    with_impacts, without = stream_blocks(on, 4, seconds), stream_blocks([], 4, seconds)
    process = ImpactProcess(load_config("fp6", on).load.impacts, seed=4)
    period = 2.5e-4
    m_on, m_off, gains = [], [], []
    for a, b in zip(with_impacts, without, strict=True):
        gain = process.gain((a.first_index + np.arange(len(a))) * period)
        # the chi-square draws are the run's without impacts (S-I5): only the gain multiplies them
        np.testing.assert_array_equal(a.z_factor, (b.z_factor * gain[:, None]).astype(np.float32))
        np.testing.assert_array_equal(a.y_factor, (b.y_factor * gain[:, None]).astype(np.float32))
        np.testing.assert_array_equal(a.engaged, b.engaged)
        for on_load, off_load in ((a.ra, b.ra), (a.rb, b.rb), (a.m, b.m)):  # eqs 9-12 are linear in the factors
            np.testing.assert_allclose(on_load, gain * off_load, rtol=1e-6, atol=1e-6 * np.abs(off_load).max())
        m_on.append(a.m)
        m_off.append(b.m)
        gains.append(gain)
    ratio = np.concatenate(m_on).mean() / np.concatenate(m_off).mean()
    excess = 5.0 * 1.0 * 0.05 * PULSE_MEAN  # lambda A T 2/pi = 0.159
    sd = math.sqrt(5.0 * 2 * (0.05 * PULSE_MEAN) ** 2 / seconds)  # the time mean of the gain over 100 s
    assert abs(ratio - 1.0 - excess) < 4 * sd
    assert np.concatenate(gains).max() > 1.0 + 2.0  # some events exceed twice the mean amplitude (p = e^-2)


def test_events_depend_on_the_seed_only_not_on_the_blocks_or_the_run_length() -> None:
    config = load_config("fp6", impacts("rate_hz=20", "amplitude=0.5", "duration_s=0.03"))
    times = np.arange(40_000) * 2.5e-4
    whole = ImpactProcess(config.load.impacts, seed=6).gain(times)
    chunked = ImpactProcess(config.load.impacts, seed=6)
    parts = np.concatenate([chunked.gain(times[a:a + 777]) for a in range(0, times.size, 777)])
    np.testing.assert_array_equal(parts, whole)
    with pytest.raises(ValueError, match="were dropped"):
        chunked.gain(times[:10])
    # a finite run (A-N5) and an unbounded one (A-N5s) draw different chi-square factors but the same events
    for duration in (10.0, math.inf):
        on = LoadGenerator(config, 6, duration).next_block(40_000)
        off = LoadGenerator(load_config("fp6"), 6, duration).next_block(40_000)
        np.testing.assert_array_equal(on.z_factor, (off.z_factor * whole[:, None]).astype(np.float32))
    assert np.any(whole > 1.0)
    assert not np.array_equal(ImpactProcess(config.load.impacts, seed=7).gain(times), whole)


def test_off_or_empty_leaves_the_run_bit_identical() -> None:
    base = LoadGenerator(load_config("fp6"), 5, 1.0).next_block(4001)
    for overrides in (impacts("rate_hz=0"), impacts("amplitude=0"), ["load.impacts.amplitude=2.0"]):
        block = LoadGenerator(load_config("fp6", overrides), 5, 1.0).next_block(4001)
        for name in ("z_factor", "y_factor", "ra", "rb", "rc", "m"):
            np.testing.assert_array_equal(getattr(block, name), getattr(base, name))
    mean_run = LoadGenerator(load_config("fp6", impacts("rate_hz=40")), 5, 1.0, random=False).next_block(4001)
    assert np.all(mean_run.z_factor == 1.0)  # random=False drives the mean loads: no impacts either


def test_the_schema_keeps_the_rate_inside_the_candidate_process() -> None:
    assert SCHEMA["load.impacts.rate_hz"][1].metadata["hi"] < MAX_RATE_HZ


@pytest.mark.parametrize(
    ("setting", "expected"),
    [
        ("load.impacts.rate_hz=-1", "load.impacts.rate_hz = -1: out of range, allowed [0, 40] 1/s"),
        ("load.impacts.amplitude=20", "load.impacts.amplitude = 20: out of range, allowed [0, 10]"),
        ("load.impacts.duration_s=0", "load.impacts.duration_s = 0: out of range, allowed (0, 1] s"),
        ("load.impacts.enabled=maybe", "load.impacts.enabled = 'maybe': expected true or false"),
        ("load.impacts.duration_s=1e-4", "load.impacts.duration_s = 0.0001 s must be at least 2 * load.dt"),
    ],
)
def test_a_bad_impact_value_is_one_line_and_exit_2(setting: str, expected: str, tmp_path: Path) -> None:
    proc = run_twin("simulate", "--condition", "fp6", "--set", "load.impacts.enabled=true", "--set", setting,
                    "--duration", "1", "--out", str(tmp_path / "run"), timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], proc.stderr
    assert not (tmp_path / "run").exists()
