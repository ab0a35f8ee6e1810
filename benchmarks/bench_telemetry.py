"""Telemetry benchmarks (issue 16 §2): lag from a change on the machine's controller to the follower's
operating-point request, and the CPU of the OPC UA bridge.

A real asyncua server in this process stands in for the controller (test/telemetry/opcua_controller.py); the
bridge (`roadheader-twin telemetry opcua`) and the machine_follower node are their own processes; a
subscriber in this process hears /machine/state and /roadheader/operating_point (private localhost domain).
The controller's head speed is stepped CHANGES times between 50 and 52 r/min, every PERIOD_S s; for each
step: controller write -> its MachineState (the bridge's lag) and -> the request (bridge + follower). CPU: the
bridge process's user + system CPU time over the stepping, per s and per sample (psutil), with the speed
changed at 1 / PERIOD_S Hz and, in a second phase, at 50 Hz.

usage: .venv/bin/python benchmarks/bench_telemetry.py [CHANGES] [PERIOD_S]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import psutil

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "test" / "telemetry"))
sys.path.insert(0, str(REPO / "test" / "ros"))
import dds_helpers  # noqa: E402
from opcua_controller import Controller, node_id  # noqa: E402
from roadheader_twin_msgs.msg import MachineState, OperatingPoint  # noqa: E402
from ros_listener import Listener  # noqa: E402

from roadheader_twin import topics  # noqa: E402

CLI = [sys.executable, "-m", "roadheader_twin.cli"]


def percentiles(values_s: list[float]) -> str:
    ms = np.asarray(values_s) * 1e3
    return f"median {np.median(ms):.1f} ms, p95 {np.percentile(ms, 95):.1f} ms, max {ms.max():.1f} ms (n={ms.size})"


def main(changes: int = 40, period_s: float = 0.5) -> None:
    domain = dds_helpers.private_domain_id()
    env = dds_helpers.dds_env(domain)
    controller = Controller().start()
    listener = Listener(domain, {topics.MACHINE_STATE: MachineState, topics.OPERATING_POINT: OperatingPoint})
    follower = dds_helpers.spawn_node_process(
        [sys.executable, "-m", "roadheader_twin.ros.run", "machine_follower", "--ros-args",
         "-p", "stale_after_s:=5.0", "-p", "speed_deadband_rpm:=0.1"], env)
    bridge = dds_helpers.spawn_node_process(
        [*CLI, "telemetry", "opcua", "--endpoint", controller.endpoint,
         "--node", f"head_speed_rpm={node_id('HeadSpeed')}", "--node", f"motor_power_kw={node_id('MotorPower')}:W"],
        env)
    try:
        listener.wait(topics.OPERATING_POINT, lambda m: m.speed_rpm == 55.0, 120)
        process = psutil.Process(bridge.pid)
        to_state, to_request = [], []
        cpu0, wall0 = process.cpu_times(), time.monotonic()
        for k in range(changes):
            speed = 50.0 if k % 2 == 0 else 52.0
            changed = time.monotonic()
            controller.set("HeadSpeed", speed)
            t_state, _ = listener.wait(topics.MACHINE_STATE, lambda m, v=speed: m.head_speed_rpm == v, 30, changed)
            t_req, _ = listener.wait(topics.OPERATING_POINT, lambda m, v=speed: m.speed_rpm == v, 30, changed)
            to_state.append(t_state - changed)
            to_request.append(t_req - changed)
            time.sleep(max(0.0, changed + period_s - time.monotonic()))
        cpu1, wall1 = process.cpu_times(), time.monotonic()
        samples_slow = changes
        for k in range(250):  # 5 s at 50 Hz: small steps, within the rate limits
            controller.set("HeadSpeed", 50.0 + 0.01 * (k % 50))
            time.sleep(0.02)
        cpu2, wall2 = process.cpu_times(), time.monotonic()
        busy_slow = (cpu1.user + cpu1.system) - (cpu0.user + cpu0.system)
        busy_fast = (cpu2.user + cpu2.system) - (cpu1.user + cpu1.system)
        print(f"controller -> /machine/state (bridge):            {percentiles(to_state)}")
        print(f"controller -> operating_point (bridge + follower): {percentiles(to_request)}")
        print(f"bridge CPU at {1 / period_s:g} Hz of changes: {100 * busy_slow / (wall1 - wall0):.2f} % of a core, "
              f"{1e3 * busy_slow / samples_slow:.2f} ms per change (10 Hz republish included)")
        print(f"bridge CPU at ~50 Hz of changes: {100 * busy_fast / (wall2 - wall1):.2f} % of a core, "
              f"{1e3 * busy_fast / 250:.2f} ms per change")
        print(f"load average: {' '.join(f'{x:.1f}' for x in psutil.getloadavg())}")
    finally:
        dds_helpers.stop_process_group(bridge)
        dds_helpers.stop_process_group(follower)
        listener.close()
        controller.close()


if __name__ == "__main__":
    main(*(int(sys.argv[1]),) if len(sys.argv) > 1 else (), *(float(sys.argv[2]),) if len(sys.argv) > 2 else ())
