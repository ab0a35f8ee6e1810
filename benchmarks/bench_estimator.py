"""CPU cost of the online estimator at the sensor rate (docs/BENCHMARKS.md): the core the load_estimator node
runs, fed 128-sample blocks of a synthetic 2-channel stream at 2048 Hz.

    python benchmarks/bench_estimator.py [--seconds 20] [--lag 256] [--repeats 5]

Prints the median CPU time (process time) per second of data, i.e. the fraction of one core.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.core.config import load_config
from roadheader_twin.estimation.online import OnlineEstimator

FS, BLOCK = 2048.0, 128


def main() -> None:
    """Run the benchmark."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--lag", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    info = tuple(SensorChannelInfo(n, "shell", d, "m/s^2", 0.01, 0.0, 900.0)
                 for n, d in (("shell.ax", "+X"), ("shell.ay", "+Y")))
    config = load_config("fp6", ["shell.enabled=true"])
    n = int(args.seconds * FS) // BLOCK * BLOCK
    data = np.random.default_rng(1).standard_normal((2, n))
    blocks = [SensorBlock(k, FS, info, data[:, k:k + BLOCK]) for k in range(0, n, BLOCK)]
    warm = OnlineEstimator(config, ("shell.ax", "shell.ay"), FS, lag=args.lag)
    for block in blocks[:40]:  # compile the filter loops, tune
        warm.feed(block)
    fractions = []
    for _ in range(args.repeats):
        est = warm
        start = time.process_time()
        for block in blocks:
            est.feed(SensorBlock(block.first_index + 40 * BLOCK + n * len(fractions), FS, info, block.data))
        fractions.append((time.process_time() - start) / (n / FS))
    print(f"online estimator, 2 channels, lag {args.lag}: median {statistics.median(fractions) * 100:.2f} % of one "
          f"core at {FS:g} Hz (runs: {', '.join(f'{f * 100:.2f}' for f in fractions)} %)")


if __name__ == "__main__":
    main()
