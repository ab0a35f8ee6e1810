"""The monitor's envelope cost per block (issue 18 §3): ConditionMonitor fed a healthy fp6 run's SensorBlocks
(2048 Hz, 128-sample blocks, the default settings: 8 s records every 1 s of sim time), once with the envelope
indicators and once without. Prints the thread CPU time per block (median, p95) and per spectrum update (the
blocks that carry spectra: there the kurtogram and envelope spectra run), and the envelope's share, so the
figure is a ratio of CPU times and holds on a loaded machine.

usage: .venv/bin/python benchmarks/bench_monitor_envelope.py [DURATION_S] [SAMPLE_RATE_HZ]
"""

from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
from roadheader_twin.monitor.core import ConditionMonitor, MonitorSettings


def costs(blocks: list, envelope: bool) -> tuple[np.ndarray, np.ndarray]:
    """Thread CPU s per block, and per block that carried spectra."""
    monitor = ConditionMonitor(MonitorSettings(envelope=envelope))
    monitor.set_rotation(55.0 / 60.0)
    every, with_spectra = [], []
    for block in blocks:
        t0 = time.thread_time()
        update = monitor.feed(block)
        dt = time.thread_time() - t0
        every.append(dt)
        if update.spectra is not None:
            with_spectra.append(dt)
    return np.asarray(every), np.asarray(with_spectra)


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 2048.0
    config = load_config("fp6")
    config = dataclasses.replace(config, sensor=dataclasses.replace(config.sensor, sample_rate=rate))
    blocks = list(run(config, 1, duration).sensor)
    channels = len(blocks[0].channels)
    print(f"fp6, {duration:g} s, {rate:g} Hz, {channels} channels, {len(blocks)} blocks of {len(blocks[0])} samples")
    results = {}
    for envelope in (False, True):
        costs(blocks[:200], envelope)  # warm caches (scipy plans, numpy)
        results[envelope] = costs(blocks, envelope)
    for envelope, (every, spectra) in results.items():
        print(f"envelope {'on ' if envelope else 'off'}: per block median {np.median(every) * 1e3:.2f} ms, p95 "
              f"{np.percentile(every, 95) * 1e3:.2f} ms, mean {np.mean(every) * 1e3:.2f} ms; per spectrum update "
              f"median {np.median(spectra) * 1e3:.1f} ms ({spectra.size} updates)")
    extra = np.mean(results[True][0]) - np.mean(results[False][0])
    per_update = np.median(results[True][1]) - np.median(results[False][1])
    ratio = np.mean(results[True][0]) / np.mean(results[False][0])
    print(f"envelope: +{extra * 1e3:.2f} ms per block on average, +{per_update * 1e3:.1f} ms per spectrum update "
          f"({per_update / channels * 1e3:.1f} ms per channel), x{ratio:.2f} of the monitor's CPU time")


if __name__ == "__main__":
    main()
