"""The page with twin and machine side by side, in headless Chromium: paired channels overlaid, the operating
point over time, the order map.

The test process plays a twin and a "machine" (1.5x the twin's signal, its own noise) as AccelerationBlocks
whose lines sit at the 3rd head order and the spline mesh (z = 49) of a speed that ramps 55 -> 27 r/min, and
announces that ramp on operating_point/applied. Real nodes do the rest: the monitor on the twin (no RotorState:
the applied speed is its tachometer), a monitor on the machine (`-r __ns:=/machine`), residual_monitor and
the dashboard. The page must overlay head.ax of both, plot the set point against the measured speed, and its
order map must peak at order 3 in every row while the speed ramps.
"""

from __future__ import annotations

import asyncio
import json
import os
import threading
import time
from pathlib import Path
from typing import Any

import dds_helpers
import numpy as np
import pipeline_helpers
import pytest
import rclpy
from cdp import Browser, chromium_path
from conftest import start_dashboard
from rclpy.context import Context
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from residual_helpers import synthetic_baseline
from roadheader_twin_msgs.msg import AccelerationBlock, OperatingPoint

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo
from roadheader_twin.io.wire.messages import acceleration_block_fields, header_fields, time_ns
from roadheader_twin.monitor.baseline import write_baseline
from roadheader_twin.monitor.speed import SpeedTrack
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg

pytestmark = [pytest.mark.dds, pytest.mark.skipif(chromium_path() is None, reason="no chromium (tools/setup_env.sh)")]

FS, BLOCK, RATE = 2048.0, 128, 2.0  # sim time at 2x wall clock
CHANNELS = (SensorChannelInfo("head.ax", "head", "+X", "m/s^2", 0.01, 1e-3, 800.0),
            SensorChannelInfo("head.ay", "head", "+Y", "m/s^2", 0.01, 1e-3, 800.0))
EVENTS = ((0.0, 55.0, 0.0, 6.0), (6.0, 27.0, 20.0, 10.0))  # (t s, speed r/min, ramp s, rock f)
STATE = ("JSON.stringify(window.__twin ? {counts: __twin.counts, plots: __twin.plots, errors: __twin.errors, "
         "peaks: __twin.orderPeaks || [], pairs: [...document.querySelectorAll('#pair option')].map(o => o.value), "
         "pairLevel: document.getElementById('pair-level').dataset.level} : null)")


def track() -> SpeedTrack:
    speed = SpeedTrack(EVENTS[0][1])
    for t, rpm, ramp, _ in EVENTS:
        speed.apply(t, rpm, ramp)
    return speed


class Player:
    """Publishes both sides' blocks at RATE x wall clock and the operating point events, until stopped."""

    def __init__(self, domain: int) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(f"test_side_by_side_{os.getpid()}", context=self.context)
        self.twin = self.node.create_publisher(AccelerationBlock, "/roadheader/acceleration", qos.keep_all_reliable())
        self.machine = self.node.create_publisher(AccelerationBlock, "/machine/acceleration", qos.keep_all_reliable())
        self.op = self.node.create_publisher(OperatingPoint, "/roadheader/operating_point/applied",
                                             qos.keep_all_reliable())
        self.stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _events(self) -> None:
        for k, (t, rpm, ramp, rock) in enumerate(EVENTS):
            self.op.publish(to_msg(OperatingPoint, {
                "header": header_fields(time_ns(t), ""), "request_id": k, "speed_rpm": rpm, "swing_m_per_min": 1.5,
                "rock_f": rock, "ramp_s": ramp, "source": "scenario", "accepted": True, "reason": "",
                "first_load_index": 0}))

    def _run(self) -> None:
        speed, rng = track(), np.random.default_rng(9)
        theta, k, start = 0.0, 0, time.monotonic()
        while not self.stop:
            t = (k + np.arange(BLOCK)) / FS
            rev = theta + np.cumsum([speed.at(ti) / 60.0 / FS for ti in t])
            theta = float(rev[-1])
            clean = 2.0 * np.sin(2 * np.pi * 3 * rev) + 0.5 * np.sin(2 * np.pi * 49 * rev)
            twin = np.vstack([clean, 0.5 * clean]) + 0.05 * rng.standard_normal((2, BLOCK))
            machine = 1.5 * np.vstack([clean, 0.5 * clean]) + 0.05 * rng.standard_normal((2, BLOCK))
            if k % (4 * round(FS)) == 0:
                self._events()  # again every 4 s: a page that connects late still gets the history
            for pub, data in ((self.twin, twin), (self.machine, machine)):
                pub.publish(to_msg(AccelerationBlock, acceleration_block_fields(SensorBlock(k, FS, CHANNELS, data))))
            k += BLOCK
            time.sleep(max(start + k / FS / RATE - time.monotonic(), 0.0))

    def close(self) -> None:
        self.stop = True
        self.thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def ready(state: dict[str, Any] | None) -> bool:
    if not state:
        return False
    plots = state["plots"]
    return (plots.get("pairAcc", 0) > 500 and plots.get("pairVel", 0) > 16 and plots.get("op", 0) > 16
            and plots.get("opEvents", 0) >= 2 and len(state["peaks"]) >= 14 and state["pairLevel"] not in ("", None))


async def load(url: str, profile: Path, shot: Path) -> dict[str, Any]:
    browser = Browser(profile)
    try:
        await browser.start()
        await browser.open(url)
        deadline, state = time.monotonic() + 90, None
        while time.monotonic() < deadline:
            text = await browser.evaluate(STATE)
            state = json.loads(text) if text else None
            if ready(state):
                break
            await asyncio.sleep(0.5)
        await asyncio.sleep(1.0)
        await browser.screenshot(shot)
        return state or {}
    finally:
        await browser.close()


def test_twin_and_machine_side_by_side(tmp_path: Path) -> None:
    dds_helpers.ensure_interfaces_built()
    domain = dds_helpers.private_domain_id("side_by_side")
    env = pipeline_helpers.node_env(domain)
    baseline = tmp_path / "baseline.yaml"
    write_baseline(synthetic_baseline(), baseline)
    procs: dict[str, Any] = {}
    player = None
    try:
        procs["monitor"] = dds_helpers.spawn_node_process(pipeline_helpers.node_args(
            "monitor", {"reliable_input": True}), env)  # a lost block restarts the windows: none on a busy machine
        procs["machine_monitor"] = dds_helpers.spawn_node_process(pipeline_helpers.node_args(
            "monitor", {"reliable_input": True}, ["-r", "__ns:=/machine", "-r", "__node:=machine_monitor"]), env)
        procs["residual"] = dds_helpers.spawn_node_process(pipeline_helpers.node_args(
            "residual_monitor", {"baseline": str(baseline), "pairs": "head.ax=head.ax", "reliable_input": True}), env)
        procs["dashboard"], ports = start_dashboard(domain, tmp_path, [])
        player = Player(domain)
        dds_helpers.wait_for_subscribers(player.twin, timeout=60)
        dds_helpers.wait_for_subscribers(player.machine, timeout=60)
        player.thread.start()
        shot = tmp_path / "side_by_side.png"
        state = asyncio.run(load(f"http://127.0.0.1:{ports['http_port']}/", tmp_path / "profile", shot))
    finally:
        if player is not None:
            player.close()
        outputs = {name: dds_helpers.stop_process_group(p) for name, p in reversed(list(procs.items()))}
    assert state.get("errors") == [], state
    assert ready(state), (json.dumps(state)[:2000], {k: v[-500:] for k, v in outputs.items()})
    for topic in ("/machine/acceleration", "/machine/condition", "/roadheader/order_spectrum",
                  "/roadheader/operating_point/applied", "/roadheader/residual"):
        assert state["counts"].get(topic, 0) > 0, (topic, state["counts"])
    assert sorted(state["pairs"]) == ["head.ax", "head.ay"]  # the residual's pair and the same-name channel
    # one order row per s of sim time from t = 4 s: rows 3.. lie in the ramp (6-26 s), the 3rd order stays put
    assert all(p == 3.0 for p in state["peaks"]), state["peaks"]
    assert shot.stat().st_size > 20_000
