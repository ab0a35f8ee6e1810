"""The ROS 2 pipeline (three node processes over DDS, started by `roadheader-twin up`): fast-mode throughput
and paced-mode sample loss.

usage: .venv/bin/python benchmarks/bench_pipeline.py [--fast-duration 20] [--paced-duration 10] [--repeat 2]
       (--paced-duration 0: fast mode only)

fast: `up --mode fast` of fp6, seed 1; x real time = sim time reached / wall time from the first block
published to the last (start-up and discovery excluded; "total" includes them: process start, imports,
numba cache load, discovery, handshake, exit). start-up = from `up`'s start to the first block published
(the earliest wall_first_publish of the node summaries), in three phases from the node summaries: imports
(until the last node's imports are done, wall_imported: process start and imports), set-up (until the last
node is set up, wall_ready: rclpy, parameters, the numba cache load, outputs) and the handshake (until the
first block). Best of --repeat runs. "fast, the command" runs the console script `roadheader-twin up --mode fast`
as a user does (a fresh process: interpreter, the ROS wheels' re-exec, the CLI and bring-up imports, then the
nodes): start-up from its process start to the first block.
paced: `up --mode paced`, with a subscriber in this process on /roadheader/acceleration (sensor-data QoS,
best effort, as a dashboard subscribes) and /clock. Lost samples per channel = samples the accelerometer
published (its summary) - samples received with a finite value, from the first block received on (the
subscriber may match after the first block). The /clock rate is sim s per wall s over the run.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test" / "ros"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import dds_helpers
import numpy as np
import pipeline_helpers

from roadheader_twin import topics
from roadheader_twin.io.wire.messages import sensor_block_from_msg
from roadheader_twin.ros.bringup import RunReport, run_bringup
from roadheader_twin.ros.bringup_options import BringupOptions


@dataclass
class StartUp:
    """s from `up`'s start: the last node's imports done, the last node set up, the first block published."""

    imported: float
    ready: float
    first_block: float


def fast(duration: float, repeat: int) -> list[tuple[RunReport, StartUp]]:
    """Fast-mode runs: (report, start-up phases) each."""
    runs = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            options = BringupOptions(duration=duration, mode="fast", log_dir=Path(tmp))
            t0 = time.time()
            report = run_bringup(options, echo=lambda _line: None)
            summaries = [json.loads((Path(tmp) / f"{n}.json").read_text()) for n in pipeline_helpers.NODES]
            first = min(s["wall_first_publish"] for s in summaries if s["wall_first_publish"])
            imported = max(s["wall_imported"] for s in summaries)
            ready = max(s["wall_ready"] for s in summaries)
            runs.append((report, StartUp(imported - t0, ready - t0, first - t0)))
    return runs


def command_start_up(duration: float, repeat: int) -> list[float]:
    """s from starting `roadheader-twin up --mode fast` to the first block, one per run."""
    script = Path(sys.executable).parent / "roadheader-twin"
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}  # as from a shell
    env.pop("ROS_DOMAIN_ID", None)  # `up` picks a private one
    times = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as tmp:
            command = [str(script), "up", "--mode", "fast", "--duration", f"{duration:g}", "--log-dir", tmp]
            t0 = time.time()
            subprocess.run(command, env=env, stdout=subprocess.DEVNULL, check=True)
            summaries = [json.loads((Path(tmp) / f"{n}.json").read_text()) for n in pipeline_helpers.NODES]
            times.append(min(s["wall_first_publish"] for s in summaries if s["wall_first_publish"]) - t0)
    return times


def paced(duration: float) -> dict[str, float | int | dict[str, int]]:
    """One paced run with a best-effort subscriber; lost samples per channel and the /clock rate."""
    domain = dds_helpers.private_domain_id()
    with (
        tempfile.TemporaryDirectory() as tmp,
        pipeline_helpers.collector(domain, [topics.ACCELERATION, topics.CLOCK], fast=False) as c,
    ):
        time.sleep(1.0)
        options = BringupOptions(duration=duration, mode="paced", log_dir=Path(tmp), domain_id=domain)
        report = run_bringup(options, echo=lambda _line: None)
        published = json.loads((Path(tmp) / "virtual_accelerometer.json").read_text())
        time.sleep(0.5)
        blocks = [sensor_block_from_msg(m) for _, m in c.messages[topics.ACCELERATION]]
        clock = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in c.messages[topics.CLOCK]]
    first = blocks[0].first_index if blocks else 0
    expected = int(published["samples_per_channel"]) - first
    lost: dict[str, int] = {}
    for i, name in enumerate(published["channels"]):
        got = sum(int(np.isfinite(b.data[i]).sum()) for b in blocks)
        lost[name] = expected - got
    (w0, s0), (w1, s1) = clock[0], clock[-1]
    return {
        "sim_s": report.sim_time_s,
        "wall_s": report.wall_s,
        "first_sample": first,
        "samples_per_channel": expected,
        "lost": lost,
        "clock_rate": (s1 - s0) / (w1 - w0) if w1 > w0 else math.nan,
        "clock_span_s": w1 - w0,
    }


def main() -> int:
    """Run both cases and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--fast-duration", type=float, default=20.0, help="s of analysed sim time (fast)")
    parser.add_argument(
        "--paced-duration", type=float, default=10.0, help="s of analysed sim time (paced; 0: no paced run)"
    )
    parser.add_argument("--repeat", type=int, default=2, help="fast-mode runs, best reported")
    args = parser.parse_args()
    dds_helpers.ensure_interfaces_built()

    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    runs = fast(args.fast_duration, args.repeat)
    reports = [r for r, _ in runs]
    best = max(reports, key=lambda r: r.real_time_factor)
    print(f"{'case':34s} {'sim s':>7s} {'wall s':>7s} {'x real time':>12s} {'lost':>6s}")
    for r, startup in runs:
        print(
            f"{'fast, streaming':34s} {r.sim_time_s:7.2f} {r.stream_wall_s:7.2f} "
            f"{r.real_time_factor:12.2f} {r.lost_samples:6d}"
        )
        print(
            f"{'fast, total (start-up included)':34s} {r.sim_time_s:7.2f} {r.wall_s:7.2f} "
            f"{r.sim_time_s / r.wall_s:12.2f}"
        )
        print(
            f"{'fast, start-up (to the first block)':34s} {'':7s} {startup.first_block:7.2f}  (imports "
            f"{startup.imported:.2f} s, set-up {startup.ready - startup.imported:.2f} s, handshake "
            f"{startup.first_block - startup.ready:.2f} s)"
        )
    print(f"fast best: {best.real_time_factor:.2f}x real time (target >= 10)")
    for startup in command_start_up(args.fast_duration, args.repeat):
        print(f"{'fast, the command: start-up':34s} {'':7s} {startup:7.2f}  (roadheader-twin up, process start)")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.paced_duration <= 0:
        return 0

    p = paced(args.paced_duration)
    lost = p["lost"]
    assert isinstance(lost, dict)
    print(
        f"paced: {p['sim_s']:.2f} s sim in {p['wall_s']:.2f} s wall, /clock {p['clock_rate']:.4f}x wall clock "
        f"over {p['clock_span_s']:.2f} s; {p['samples_per_channel']} samples per channel at 2048 Hz from "
        f"sample {p['first_sample']}"
    )
    print("  lost samples per channel: " + ", ".join(f"{k} {v}" for k, v in lost.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
