"""VirtualAccelerometer: anti-alias filter, resampling to 2048 Hz, noise and block framing."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.signal import sosfreqz

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.core.sensor import VirtualAccelerometer, concatenate_sensor

PERIOD = 1e-4  # s, the rotor's output interval (A-N7)
CHANNELS = sensor_channels(load_config("fp6"))


def states_with(signal: np.ndarray, dof: int = 6, first: int = 0) -> StateBlock:
    n = signal.shape[0]
    qdd = np.zeros((n, 9))
    qdd[:, dof] = signal
    zeros9, zeros4 = np.zeros((n, 9)), np.zeros((n, 4))
    return StateBlock(first, PERIOD, zeros9, zeros9, qdd, zeros4, zeros4, np.zeros(n, np.uint8))


def run(sensor: VirtualAccelerometer, signal: np.ndarray, chunk: int) -> np.ndarray:
    blocks = []
    for start in range(0, signal.shape[0], chunk):
        blocks += sensor.feed(states_with(signal[start:start + chunk], first=start))
    blocks += sensor.flush()
    assert all(len(b) == sensor.block_size for b in blocks[:-1])
    return concatenate_sensor(blocks).data


def test_sine_is_sampled_at_2048_hz_with_the_filter_gain() -> None:
    config = load_config("fp6", ["sensor.noise_density=0"]).sensor
    sensor = VirtualAccelerometer(config, seed=1, input_period=PERIOD, channels=CHANNELS)
    t = np.arange(20000) * PERIOD
    f = 120.0
    data = run(sensor, 10.0 * np.sin(2 * math.pi * f * t), 1000)
    head_ax = data[0]
    assert head_ax.shape[0] == math.floor(19999 * PERIOD * 2048) + 1
    ts = np.arange(head_ax.shape[0]) / 2048.0
    _, response = sosfreqz(sensor.sos, worN=[f], fs=1 / PERIOD)
    gain, phase = abs(response[0]), np.angle(response[0])
    expected = 10.0 * gain * np.sin(2 * math.pi * f * ts + phase)
    settled = ts > 0.05
    # linear interpolation of a 120 Hz sine sampled at 10 kHz errs by at most (w h)^2/8 of the amplitude
    bound = 10.0 * (2 * math.pi * f * PERIOD) ** 2 / 8
    assert np.abs(head_ax[settled] - expected[settled]).max() <= bound
    assert np.all(data[1:] == 0.0)


def test_feeding_in_any_chunks_gives_the_same_samples() -> None:
    config = load_config("fp6").sensor
    rng = np.random.default_rng(2)
    signal = rng.standard_normal(12345)
    a = run(VirtualAccelerometer(config, seed=5, input_period=PERIOD, channels=CHANNELS), signal, 1000)
    b = run(VirtualAccelerometer(config, seed=5, input_period=PERIOD, channels=CHANNELS), signal, 333)
    assert np.array_equal(a, b)


def test_noise_has_the_configured_density() -> None:
    config = load_config("fp6", ["sensor.noise_density=0.01"]).sensor
    data = run(VirtualAccelerometer(config, seed=9, input_period=PERIOD, channels=CHANNELS), np.zeros(200_000), 5000)
    sigma = 0.01 * math.sqrt(2048 / 2)
    n = data.size
    # the sample standard deviation of n Gaussian samples has a relative standard error 1/sqrt(2n)
    assert data.std() == pytest.approx(sigma, rel=5 / math.sqrt(2 * n))


def test_channel_table() -> None:
    sensor = VirtualAccelerometer(load_config("fp6").sensor, seed=1, input_period=PERIOD, channels=CHANNELS)
    names = [c.name for c in sensor.channels]
    assert names == ["head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay",
                     "head.alpha"]
    assert sensor.channels[-1].unit == "rad/s^2" and sensor.channels[0].direction == "+X"
    assert sensor.channels[0].cutoff_hz == pytest.approx(0.45 * 2048)


def test_a_rate_the_chain_cannot_do_is_a_config_error_naming_the_key() -> None:
    from roadheader_twin.core.sensor import SensorRateError, sensor_rate_limits
    from roadheader_twin.errors import ConfigError

    # config.py refuses this rate when a file or --set gives it; the sensor guards its own API as well
    base = load_config("fp6")
    config = dataclasses.replace(base, sensor=dataclasses.replace(base.sensor, sample_rate=1e5))
    low, high = sensor_rate_limits(config)
    assert low == 0.0 and high == pytest.approx(1.0 / PERIOD)  # 1/(dt * output_every) = 10 kHz (A-N7)
    with pytest.raises(SensorRateError) as caught:
        VirtualAccelerometer(config.sensor, seed=1, input_period=PERIOD, channels=CHANNELS)
    assert isinstance(caught.value, ConfigError) and "sensor.sample_rate = 100000 Hz" in str(caught.value)
    VirtualAccelerometer(
        load_config("fp6", ["sensor.sample_rate=1e4"]).sensor, seed=1, input_period=PERIOD, channels=CHANNELS
    )
