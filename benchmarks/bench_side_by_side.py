"""Side-by-side benchmarks (docs/sync.md): CPU per block of the monitor core with and without the order spectra
(head speed known vs unknown), and of the residual monitor per machine condition.

Feeds 30 s of a 7-channel, 2048 Hz synthetic signal (lines at orders 3 and 49 of 55 r/min plus noise) in
128-sample blocks through ConditionMonitor; prints the median and p95 thread CPU time per block, and per
ResidualMonitor.machine() call for 6 pairs. The machine is shared and loaded: read ratios, not absolutes.

usage: .venv/bin/python benchmarks/bench_side_by_side.py [SECONDS]
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.monitor.baseline import Baseline, BaselinePoint, ChannelBaseline, IndicatorLevels, indicator_names
from roadheader_twin.monitor.core import ConditionMonitor
from roadheader_twin.monitor.residuals import ResidualMonitor, parse_pairs

FS, BLOCK = 2048.0, 128
NAMES = ("head.ax", "head.ay", "spindle2.ax", "spindle2.ay", "spindle1.ax", "spindle1.ay", "head.alpha")


def blocks(seconds: float) -> list[SensorBlock]:
    info = tuple(SensorChannelInfo(n, n.split(".")[0], "+X", "m/s^2", 0.01, 1e-3, 800.0) for n in NAMES)
    t = np.arange(round(seconds * FS)) / FS
    theta = 55.0 / 60.0 * t
    rng = np.random.default_rng(1)
    clean = 2 * np.sin(2 * np.pi * 3 * theta) + 0.5 * np.sin(2 * np.pi * 49 * theta)
    data = clean[None, :] + rng.standard_normal((len(NAMES), t.size))
    return [SensorBlock(k, FS, info, data[:, k : k + BLOCK]) for k in range(0, t.size, BLOCK)]


def cpu_ms(calls: list[float]) -> str:
    a = np.asarray(calls) * 1e3
    return f"median {np.median(a):.3f} ms, p95 {np.percentile(a, 95):.3f} ms, max {a.max():.2f} ms (n = {a.size})"


def monitor_cpu(data: list[SensorBlock], rotation_hz: float) -> tuple[list[float], list]:  # type: ignore[type-arg]
    monitor = ConditionMonitor()
    monitor.set_rotation(rotation_hz)
    times, conditions = [], []
    for block in data:
        t0 = time.thread_time()
        update = monitor.feed(block)
        times.append(time.thread_time() - t0)
        conditions.append(update.conditions)
    return times, conditions


def main() -> None:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    data = blocks(seconds)
    monitor_cpu(data[:80], 55 / 60)  # warm-up: imports, FFT plans
    with_orders, conditions = monitor_cpu(data, 55.0 / 60.0)
    without, _ = monitor_cpu(data, math.nan)
    print(f"monitor, f_r known (order spectra every 1 s): {cpu_ms(with_orders)}")
    print(f"monitor, f_r unknown (no order spectra):      {cpu_ms(without)}")
    levels = {n: IndicatorLevels(1, 1, 1.0, 0.1, (), 2.0, 3.0, (None, None), (None, None), 1.0, 2.0)
              for n in indicator_names((2.0, 10.0, 100.0, 1000.0))}
    channels = {n: ChannelBaseline("m/s^2", "mm/s", levels) for n in NAMES}
    baseline = Baseline(1.0, (2.0, 1000.0), (2.0, 10.0, 100.0, 1000.0), 0.99, 0.999,
                        (BaselinePoint("fp6", (), {}, 55.0, 1.5, (1,), 60.0, channels),))
    residuals = ResidualMonitor(parse_pairs(f"{n}={n}" for n in NAMES[:6]), baseline)
    calls = []
    for update in conditions:
        for c in update:
            residuals.twin(c)
        for c in update:
            t0 = time.thread_time()
            residuals.machine(c)
            calls.append(time.thread_time() - t0)
    print(f"residual monitor, per machine condition (6 pairs): {cpu_ms(calls)}")


if __name__ == "__main__":
    main()
