"""The closed loop's benchmarks (issue 16 §4, docs/sync.md "The loop").

1. Lag: a real asyncua server in this process is the machine's controller (test/telemetry/opcua_controller.py);
   `roadheader-twin telemetry opcua` bridges it to a paced twin run with `up --follow --duration inf`. The
   controller's head speed is stepped CHANGES times between 50 and 52 r/min, every PERIOD_S s (default
   1.037 s: not a multiple of the 0.1 s block, so the writes fall at every phase of a block). For each step:
   wall s from the controller write to the follower's request and to the twin's applied event heard, and the
   sim s from the block being published at the write to the first load sample at the new point
   (first_load_index).
2. CPU per twin: a paced `up --duration DURATION` (no follower); the user + system CPU of its three stage
   processes (load_generator, rotor_simulator, virtual_accelerometer) over 15 s of its steady run, per wall s
   (psutil): 1 / that is how many twins one core keeps in step at 1.0x.

usage: .venv/bin/python benchmarks/bench_loop.py [CHANGES] [PERIOD_S] [DURATION]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "test" / "telemetry"))
sys.path.insert(0, str(REPO / "test" / "ros"))
import dds_helpers  # noqa: E402
from loop_helpers import CLI, DT_L, applied_for, block_at, loop_listener, start_bridge, start_twin  # noqa: E402
from opcua_controller import Controller  # noqa: E402

from roadheader_twin import topics  # noqa: E402

STAGES = ("load_generator", "rotor_simulator", "virtual_accelerometer")


def summary(values: list[float], unit: str, scale: float = 1.0) -> str:
    v = np.asarray(values) * scale
    return f"median {np.median(v):.3g} {unit}, max {v.max():.3g} {unit} (n={v.size})"


def lag(changes: int, period_s: float, work: Path) -> None:
    """Part 1: the loop's lag over `changes` speed steps."""
    domain = dds_helpers.private_domain_id()
    controller = Controller().start()
    listener = loop_listener(domain)
    twin = start_twin(domain, work / "lag" / "logs")
    bridge = None
    try:
        listener.wait(topics.CUTTING_LOAD_WRENCH, lambda m: True, 300)
        bridge = start_bridge(domain, controller.endpoint)
        _, first = listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 55.0, 120)
        applied_for(listener, first.request_id, 60)
        to_request, to_applied, sim_lag, blocks_after = [], [], [], []
        for k in range(changes):
            speed = 50.0 if k % 2 == 0 else 52.0
            time.sleep(period_s)
            written = time.monotonic()
            block_written = block_at(listener, written)
            controller.set("HeadSpeed", speed)
            arrived, request = listener.wait(topics.OPERATING_POINT, lambda m, s=speed: m.speed_rpm == s, 30,
                                             after=written)
            applied, event = applied_for(listener, request.request_id, 30)
            assert event.accepted, event
            to_request.append(arrived - written)
            to_applied.append(applied - written)
            sim_lag.append((int(event.first_load_index) - block_written) * DT_L)
            blocks_after.append((int(event.first_load_index) - block_at(listener, arrived)) / 400)
        print(f"controller write -> follower request: {summary(to_request, 'ms', 1e3)}")
        print(f"controller write -> applied event heard: {summary(to_applied, 'ms', 1e3)}")
        print(f"block published at the write -> first load sample at the new point: {summary(sim_lag, 's sim')}")
        print(f"blocks from the request's block to the applied one: {sorted(set(blocks_after))}")
    finally:
        if bridge is not None:
            dds_helpers.stop_process_group(bridge)
        dds_helpers.stop_process_group(twin, timeout=30)
        listener.close()
        controller.close()


def cpu(duration: float, work: Path) -> None:
    """Part 2: CPU of one paced twin's three stages per wall s."""
    domain = dds_helpers.private_domain_id()
    listener = loop_listener(domain)
    log_dir = work / "cpu" / "logs"
    log_dir.parent.mkdir(parents=True)
    with (log_dir.parent / "up.log").open("w") as log:
        up = subprocess.Popen([*CLI, "up", "--duration", str(duration), "--log-dir", str(log_dir)],
                              env=dds_helpers.dds_env(domain), cwd=log_dir.parent, stdout=log,
                              stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        listener.wait(topics.CUTTING_LOAD_WRENCH, lambda m: True, 300)
        time.sleep(2.0)  # past the first blocks
        pids = json.loads((log_dir / "processes.json").read_text())
        stages = [psutil.Process(pids[name]) for name in STAGES]

        def used() -> float:
            return sum(t.user + t.system for t in (p.cpu_times() for p in stages))

        cpu0, wall0 = used(), time.monotonic()
        time.sleep(min(15.0, duration - 4.0))
        cpu1, wall1 = used(), time.monotonic()
        per_wall = (cpu1 - cpu0) / (wall1 - wall0)
        print(f"paced twin, three stages: {per_wall:.3f} CPU s per wall s over {wall1 - wall0:.1f} s "
              f"-> {1.0 / per_wall:.1f} twins per core at 1.0x")
        up.wait(duration + 120)
    finally:
        dds_helpers.stop_process_group(up, timeout=30)
        listener.close()


def main(changes: int = 20, period_s: float = 1.037, duration: float = 20.0) -> None:
    print(f"load average {psutil.getloadavg()[0]:.1f} on {psutil.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as work:
        lag(changes, period_s, Path(work))
        cpu(duration, Path(work))
    print(f"load average {psutil.getloadavg()[0]:.1f} on {psutil.cpu_count()} cores")


if __name__ == "__main__":
    main(*(int(a) if i == 0 else float(a) for i, a in enumerate(sys.argv[1:])))
