"""CPU of a stage node while it waits for readers that are not there (issue 15: it polled every 10 ms).

Starts one node alone on a private localhost domain (it waits for ever, wait_timeout 0), lets its set-up and
the start-up burst pass, then reads the process's CPU time (/proc/<pid>/stat: utime + stime, every thread,
the DDS ones included) over `--seconds` of waiting, and the spin loop's wake-ups from its summary file when
the code reports them (`spin_wakeups`).

usage: .venv/bin/python benchmarks/bench_waiting.py [--node rotor_simulator] [--seconds 10] [--repeat 3]
Run it with another tree first on PYTHONPATH to measure that tree's code (before / after).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

TICKS = os.sysconf("SC_CLK_TCK")


def cpu_s(pid: int) -> float:
    """utime + stime of process `pid` in s."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def read_summary(path: Path) -> dict[str, Any]:
    try:
        data: dict[str, Any] = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return data


def measure(node: str, seconds: float, domain: int) -> tuple[float, float | None]:
    """(CPU % of one core, wake-ups per s or None) of `node` waiting for `seconds`."""
    with tempfile.TemporaryDirectory() as tmp:
        summary = Path(tmp) / "node.json"
        env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
        cmd = [sys.executable, "-m", f"roadheader_twin.ros.{node}", "--ros-args", "-p", f"summary_file:={summary}"]
        # cwd: not a source tree (python -m would put it first on sys.path); PYTHONPATH picks the code
        proc = subprocess.Popen(cmd, env=env, cwd=tmp, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            deadline = time.monotonic() + 120
            while read_summary(summary).get("wall_ready") is None:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise SystemExit(f"bench_waiting: {node} did not set up")
                time.sleep(0.1)
            time.sleep(3.0)  # start-up burst and discovery announcements over
            c0, w0, t0 = cpu_s(proc.pid), read_summary(summary).get("spin_wakeups"), time.monotonic()
            time.sleep(seconds)
            c1, w1, t1 = cpu_s(proc.pid), read_summary(summary).get("spin_wakeups"), time.monotonic()
        finally:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
    wakeups = (w1 - w0) / (t1 - t0) if w0 is not None and w1 is not None else None
    return 100 * (c1 - c0) / (t1 - t0), wakeups


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--node", default="rotor_simulator")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    domain = 1 + os.getpid() % 101
    for k in range(args.repeat):
        cpu, wakeups = measure(args.node, args.seconds, domain)
        rate = f"{wakeups:.1f}/s" if wakeups is not None else "not reported"
        print(f"{args.node} waiting, run {k + 1}: CPU {cpu:.2f} % of a core, spin wake-ups {rate}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
