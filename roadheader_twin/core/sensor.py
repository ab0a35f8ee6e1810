"""VirtualAccelerometer: a SCADAS-like acquisition of the rotor's accelerations; the same object offline
and in the virtual_accelerometer node.

Per channel: an 8th-order Butterworth anti-alias low-pass (corner cutoff_ratio * sample_rate) run on the
rotor's recorded accelerations (10 kHz, A-N7) with its state kept between blocks, then linear interpolation at
the acquisition instants k / sample_rate, then white noise of the configured density. The sensor sits on the
configured sensor points (channels.sensor_channels): by default the rotating DOFs of eq 22 (cutting head, front
and rear spindle mass); the paper's sensors sat on the non-rotating cantilever shell (MODEL.md section 3), which
the shell option (shell.enabled, S-H1) adds as the channels shell.ax, shell.ay and cutting_arm.ay.
With sensor.mount_hz > 0 (S-HF3) each channel first passes the accelerometer's mounted resonance: the
base-excited SDOF H(s) = w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) of a stud-mounted sensor, discretised exactly for
the piecewise-linear record the chain interpolates (first-order hold), so it holds for a resonance above the
record's Nyquist frequency too. The rates of a SCADAS (25.6, 51.2, 102.4 kHz) need a rotor record at least that
fast (integrator.dt, output_every; docs/model.md S-HF4).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.signal import butter, cont2discrete, lfilter, lfilter_zi, sosfilt, sosfilt_zi

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo, StateBlock
from roadheader_twin.core.channels import SensorChannel
from roadheader_twin.errors import ConfigError

if TYPE_CHECKING:
    from roadheader_twin.core.config import SensorConfig, TwinConfig

FloatArray = npt.NDArray[np.float64]


class SensorRateError(ConfigError):
    """sensor.sample_rate is more than the anti-alias chain can do from the rotor's output rate (exit code 2)."""


def max_sample_rate(input_period: float, cutoff_ratio: float) -> float:
    """Largest acquisition rate in Hz the sensor chain can do from rotor outputs every input_period s.

    Two relations must hold: sample_rate <= 1/input_period (the chain resamples down, never up), and the
    anti-alias corner cutoff_ratio * sample_rate < 1/(2 input_period) (below the rotor record's Nyquist
    frequency); with cutoff_ratio < 0.5 (the schema's range) the first one is the binding one.
    """
    input_rate = 1.0 / input_period
    return min(input_rate, 0.5 * input_rate / cutoff_ratio)


def sensor_rate_limits(config: TwinConfig, input_period: float | None = None) -> tuple[float, float]:
    """(lowest, highest) sensor.sample_rate in Hz that `config` can run, both inclusive.

    input_period: the rotor's output interval in s; by default integrator.dt * integrator.output_every as
    configured (with integrator.step_control=period_error the run resolves its own, and the
    VirtualAccelerometer checks the rate again against it).
    """
    period = config.integrator.dt * config.integrator.output_every if input_period is None else input_period
    return 0.0, max_sample_rate(period, config.sensor.cutoff_ratio)


def check_sample_rate(config: SensorConfig, input_period: float) -> None:
    """SensorRateError naming the keys unless sensor.sample_rate fits the rotor output rate."""
    highest = max_sample_rate(input_period, config.cutoff_ratio)
    if not config.sample_rate <= highest or not config.sample_rate > 0.0:
        raise SensorRateError(
            f"sensor.sample_rate = {config.sample_rate:g} Hz: must be in (0, {highest:g}] Hz, the rotor output "
            f"rate 1/(integrator.dt * integrator.output_every) = {1.0 / input_period:g} Hz (with "
            f"sensor.cutoff_ratio = {config.cutoff_ratio:g} below its Nyquist frequency)"
        )


def mount_filter(mount_hz: float, zeta: float, input_period: float) -> tuple[FloatArray, FloatArray]:
    """(b, a) of the mounted resonance H(s) = w_n^2 / (s^2 + 2 zeta w_n s + w_n^2), w_n = 2 pi mount_hz, for
    inputs every input_period s, first-order hold: exact for a piecewise-linear input (S-HF3); H(0) = 1."""
    wn = 2.0 * math.pi * mount_hz
    num, den, _ = cont2discrete(([wn * wn], [1.0, 2.0 * zeta * wn, wn * wn]), input_period, method="foh")
    b = np.asarray(num, dtype=np.float64).ravel()
    a = np.asarray(den, dtype=np.float64).ravel()
    return b / a[0], a / a[0]


class VirtualAccelerometer:
    """Turns StateBlocks into SensorBlocks of `block_size` samples at `sample_rate`."""

    def __init__(
        self,
        config: SensorConfig,
        seed: int,
        input_period: float,
        channels: tuple[SensorChannel, ...],
    ) -> None:
        """channels: the run's sensor points, channels.sensor_channels(config) (the only source, S-P1)."""
        self.config = config
        self.sample_rate = config.sample_rate
        self.block_size = config.block_size
        self.input_period = input_period
        check_sample_rate(config, input_period)
        self.step_ratio = (1.0 / input_period) / config.sample_rate  # input samples per sensor sample
        cutoff = config.cutoff_ratio * config.sample_rate
        self.sos = butter(8, cutoff, btype="low", fs=1.0 / input_period, output="sos")
        self.mount = mount_filter(config.mount_hz, config.mount_zeta, input_period) if config.mount_hz > 0 else None
        self._mount_zi: FloatArray | None = None
        self.sensors = channels
        self.channels = tuple(
            SensorChannelInfo(
                name=c.name,
                point=c.point,
                direction=c.direction,
                unit=c.unit,
                sensitivity=config.sensitivity,
                noise_density=config.noise_density,
                cutoff_hz=cutoff,
            )
            for c in channels
        )
        self.noise_sigma = config.noise_density * math.sqrt(config.sample_rate / 2.0)
        self.rng = np.random.default_rng(seed + config.seed_offset)
        self._zi: FloatArray | None = None
        self._last: FloatArray | None = None  # last filtered input sample, index _next_input - 1
        self._next_input = 0
        self._next_sample = 0  # index of the next acquisition sample to compute
        self._pending: list[FloatArray] = []
        self._pending_first = 0

    def feed(self, states: StateBlock) -> list[SensorBlock]:
        """Filter and sample a StateBlock; returns every full block that became available."""
        if len(states) == 0:
            return []
        if states.first_index != self._next_input:
            raise ValueError(f"state block starts at {states.first_index}, expected {self._next_input}")
        x = np.array([c.values(states.qdd) for c in self.sensors])
        if self.mount is not None:  # S-HF3: the mounted resonance acts on the acceleration before the electronics
            b, a = self.mount
            if self._mount_zi is None:  # settled on the first sample (H(0) = 1), as the anti-alias filter
                self._mount_zi = lfilter_zi(b, a)[None, :] * x[:, :1]
            x, self._mount_zi = lfilter(b, a, x, axis=-1, zi=self._mount_zi)
        if self._zi is None:
            self._zi = sosfilt_zi(self.sos)[:, None, :] * x[None, :, 0, None]
        y, self._zi = sosfilt(self.sos, x, axis=-1, zi=self._zi)
        base = self._next_input
        if self._last is not None:
            y = np.concatenate([self._last[:, None], y], axis=1)
            base -= 1
        last_input = self._next_input + x.shape[1] - 1
        self._next_input += x.shape[1]
        self._last = y[:, -1].copy()
        k_stop = math.floor(last_input / self.step_ratio) + 1  # samples at or before the last input
        if k_stop > self._next_sample:
            k = np.arange(self._next_sample, k_stop)
            position = k * self.step_ratio - base
            left = np.minimum(np.floor(position).astype(np.int64), y.shape[1] - 1)
            right = np.minimum(left + 1, y.shape[1] - 1)
            frac = position - left
            samples = y[:, left] + frac * (y[:, right] - y[:, left])
            if self.noise_sigma > 0.0:
                samples = samples + self.noise_sigma * self.rng.standard_normal((len(k), len(self.sensors))).T
            self._pending.append(samples)
            self._next_sample = k_stop
        return self._emit(final=False)

    def resume_at(self, first_input: int) -> None:
        """Start at input sample `first_input` instead of 0 (before the first feed): an accelerometer joining a
        run in progress. The filter starts settled on the first sample it gets, as at index 0; acquisition
        samples start at the first instant at or after that input (the noise is not that of a full run)."""
        if self._next_input != 0 or self._pending or self._zi is not None or self._mount_zi is not None:
            raise ValueError("resume_at() must come before the first feed()")
        self._next_input = first_input
        self._next_sample = math.ceil(first_input / self.step_ratio)
        self._pending_first = self._next_sample

    def flush(self) -> list[SensorBlock]:
        """Emit what is left as a last, shorter block."""
        return self._emit(final=True)

    def _emit(self, final: bool) -> list[SensorBlock]:
        if not self._pending:
            return []
        data = np.concatenate(self._pending, axis=1)
        blocks = []
        start = 0
        while data.shape[1] - start >= self.block_size or (final and start < data.shape[1]):
            stop = min(start + self.block_size, data.shape[1])
            blocks.append(
                SensorBlock(
                    self._pending_first + start, self.sample_rate, self.channels, data[:, start:stop].copy()
                )
            )
            start = stop
        self._pending = [data[:, start:]] if start < data.shape[1] else []
        self._pending_first += start
        return blocks


def concatenate_sensor(blocks: list[SensorBlock]) -> SensorBlock:
    """Join consecutive SensorBlocks into one."""
    if not blocks:
        raise ValueError("no sensor blocks to join")
    data = np.concatenate([b.data for b in blocks], axis=1)
    return SensorBlock(blocks[0].first_index, blocks[0].sample_rate, blocks[0].channels, data)
