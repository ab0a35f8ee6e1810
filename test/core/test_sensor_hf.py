"""The sensor chain of the high-frequency path: the mounted resonance (S-HF3) and SCADAS rates (S-HF4)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.signal import sosfreqz

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.channels import SensorChannel
from roadheader_twin.core.config import SensorConfig, load_config
from roadheader_twin.core.sensor import SensorRateError, VirtualAccelerometer, concatenate_sensor

CHANNEL = (SensorChannel("probe.ax", "probe", "+X", "m/s^2", (0,), (1.0,)),)


def sensor_config(**values: float) -> SensorConfig:
    base = load_config("fp6_hf", ["sensor.noise_density=0"]).sensor
    return dataclasses.replace(base, **values)


def acquire(config: SensorConfig, period: float, signal: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """The probe channel of `signal` (m/s^2 at every `period` s) as the accelerometer samples it."""
    sensor = VirtualAccelerometer(config, seed=1, input_period=period, channels=CHANNEL)
    blocks = []
    for start in range(0, signal.size, chunk):
        part = signal[start:start + chunk, None]
        zeros, zeros4 = np.zeros_like(part), np.zeros((part.shape[0], 4))
        blocks += sensor.feed(StateBlock(start, period, zeros, zeros, part, zeros4, zeros4,
                                         np.zeros(part.shape[0], np.uint8)))
    blocks += sensor.flush()
    return concatenate_sensor(blocks).data[0]


def tone_amplitude(samples: np.ndarray, rate: float, freq: float) -> float:
    """Least-squares amplitude of a sine at `freq` Hz in the second half of `samples`."""
    x = samples[samples.size // 2:]
    t = np.arange(x.size) / rate
    basis = np.column_stack([np.cos(2 * math.pi * freq * t), np.sin(2 * math.pi * freq * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(math.hypot(coef[0], coef[1]))


def mount_gain(freq: float, mount_hz: float, zeta: float) -> float:
    r = freq / mount_hz
    return 1.0 / math.sqrt((1.0 - r * r) ** 2 + (2.0 * zeta * r) ** 2)


@pytest.mark.parametrize("freq", [5e3, 20e3, 28e3])
def test_mount_resonance_is_the_base_excited_sdof(freq: float) -> None:
    """|H| = 1/sqrt((1 - r^2)^2 + (2 zeta r)^2): 1.03 at 5 kHz, 2.0 at 20 kHz, 1/(2 zeta) = 25 at 28 kHz."""
    period = 1.0 / 409_600.0  # a record fast enough to carry 28 kHz; the 102.4 kHz acquisition's corner is 46 kHz
    config = sensor_config(sample_rate=102_400.0)
    n = 40_960 * 4  # 0.4 s: the resonance's transient (1/(zeta w) = 0.3 ms) long gone
    signal = np.sin(2 * math.pi * freq * np.arange(n) * period)
    out = acquire(config, period, signal)
    sensor = VirtualAccelerometer(config, seed=1, input_period=period, channels=CHANNEL)
    _, aa = sosfreqz(sensor.sos, worN=[freq], fs=1.0 / period)
    # the mount acts on the record's piecewise-linear interpolant, whose fundamental is the sine's times sinc^2(f T)
    hold = np.sinc(freq * period) ** 2
    expected = mount_gain(freq, config.mount_hz, config.mount_zeta) * abs(aa[0]) * hold
    assert tone_amplitude(out, config.sample_rate, freq) == pytest.approx(expected, rel=2e-3)


def test_mount_off_is_the_chain_without_it() -> None:
    period = 2.5e-5
    rng = np.random.default_rng(4)
    signal = rng.standard_normal(20_000)
    off = acquire(sensor_config(mount_hz=0.0), period, signal)
    plain = acquire(sensor_config(mount_hz=0.0, mount_zeta=0.7), period, signal)
    assert np.array_equal(off, plain)
    assert not np.array_equal(off, acquire(sensor_config(), period, signal))


def test_mount_state_carries_over_blocks() -> None:
    period = 2.5e-5
    signal = np.random.default_rng(5).standard_normal(30_000)
    one = acquire(sensor_config(), period, signal, chunk=30_000)
    many = acquire(sensor_config(), period, signal, chunk=777)
    np.testing.assert_allclose(many, one, rtol=0, atol=1e-12 * np.abs(one).max())


def test_anti_alias_filter_at_25_6_khz() -> None:
    """From the 40 kHz record of fp6_hf: 8th-order Butterworth at 0.45 x 25.6 kHz = 11.52 kHz, then linear
    interpolation at the acquisition instants, whose fundamental is the tone's times sinc^2(f T) (T = 25 us:
    0.99 at 2 kHz, 0.75 at the corner). A 17 kHz tone, which would alias to 8.6 kHz, comes out below the analog
    Butterworth's 1/sqrt(1 + (f/fc)^16) = 0.044."""
    period = 2.5e-5
    config = sensor_config(mount_hz=0.0)
    sensor = VirtualAccelerometer(config, seed=1, input_period=period, channels=CHANNEL)
    t = np.arange(40_000) * period
    corner = config.cutoff_ratio * config.sample_rate
    assert corner == pytest.approx(11_520.0)
    for freq in (2e3, 6e3, corner):
        _, aa = sosfreqz(sensor.sos, worN=[freq], fs=1.0 / period)
        expected = abs(aa[0]) * np.sinc(freq * period) ** 2
        out = acquire(config, period, np.sin(2 * math.pi * freq * t))
        assert tone_amplitude(out, config.sample_rate, freq) == pytest.approx(expected, rel=0.02)
        if freq == corner:
            assert abs(aa[0]) == pytest.approx(1 / math.sqrt(2), rel=1e-6)
    aliased = acquire(config, period, np.sin(2 * math.pi * 17e3 * t))
    alias_hz = config.sample_rate - 17e3
    assert tone_amplitude(aliased, config.sample_rate, alias_hz) < 1.0 / math.sqrt(1.0 + (17e3 / corner) ** 16)


@pytest.mark.parametrize("rate", [51_200.0, 102_400.0])
def test_scadas_rates_need_a_record_as_fast(rate: float) -> None:
    """51.2 and 102.4 kHz are refused from the 40 kHz record and taken from one at least as fast."""
    config = sensor_config(sample_rate=rate)
    with pytest.raises(SensorRateError, match=r"sensor\.sample_rate"):
        VirtualAccelerometer(config, seed=1, input_period=2.5e-5, channels=CHANNEL)
    steps = math.ceil(rate * 2.5e-4)  # integrator.dt = load.dt / k, recorded at every step
    VirtualAccelerometer(config, seed=1, input_period=2.5e-4 / steps, channels=CHANNEL)
