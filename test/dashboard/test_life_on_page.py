"""The page's bearing-life panel: BearingLife and RockEstimate messages published on the live dashboard's domain
(as the load_estimator does) reach the page over the Foxglove WebSocket, and the panel shows their values."""

from __future__ import annotations

import asyncio
import json
import math
import os
import threading
import time
from pathlib import Path
from typing import Any

import dds_helpers
import pytest
import rclpy
from cdp import Browser, chromium_path
from conftest import LiveDashboard
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from roadheader_twin_msgs.msg import BearingLife, RockEstimate

from roadheader_twin import topics
from roadheader_twin.estimation.life import BEARING_NAMES, life_at
from roadheader_twin.estimation.rock import CLASS_EDGES, CLASS_LABELS
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg

pytestmark = [pytest.mark.dds, pytest.mark.skipif(chromium_path() is None, reason="no chromium (tools/setup_env.sh)")]

STATE = "JSON.stringify({life: window.__twin && __twin.life, rock: window.__twin && __twin.rock, " \
        "rows: [...document.querySelectorAll('#life tbody tr')].map((r) => [...r.cells].map((c) => c.textContent)), " \
        "rockText: document.getElementById('rock').textContent, errors: window.__twin ? __twin.errors : []})"
LIVES = tuple(life_at(name, rating, load, 55.0, 3600.0) for name, rating, load in
              zip(BEARING_NAMES, (6.27e5, 5.35e5), (4.2e4, 8.6e4), strict=True))


def life_fields() -> dict[str, Any]:
    return {"header": {"stamp": {"sec": 12, "nanosec": 0}}, "bearing": [life.name for life in LIVES],
            "dynamic_load_rating_n": [life.rating_n for life in LIVES],
            "equivalent_load_n": [life.equivalent_load_n for life in LIVES], "l10_h": [life.l10_h for life in LIVES],
            "damage": [life.damage for life in LIVES],
            "damage_per_cutting_hour": [life.damage_per_cutting_hour for life in LIVES],
            "projected_life_h": [life.projected_life_h for life in LIVES], "cutting_time_h": 1.0}


def rock_fields() -> dict[str, Any]:
    return {"header": {"stamp": {"sec": 12, "nanosec": 0}}, "rock_f": 6.3, "rock_f_std": 0.4,
            "class_labels": list(CLASS_LABELS), "class_f_edges": [float(e) for e in CLASS_EDGES],
            "class_probability": [0.01, 0.97, 0.02, 0.0]}


class Publisher:
    """Publishes one BearingLife and one RockEstimate every 0.5 s in the dashboard's domain."""

    def __init__(self, domain: int) -> None:
        with dds_helpers.environ_set(dds_helpers.dds_overrides(domain)):
            self.context = Context()
            rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
            self.node = Node(f"test_life_publisher_{os.getpid()}", context=self.context)
        self.life = self.node.create_publisher(BearingLife, topics.BEARING_LIFE,
                                               qos.topic_profile(topics.BEARING_LIFE, False))
        self.rock = self.node.create_publisher(RockEstimate, topics.ROCK_ESTIMATE,
                                               qos.topic_profile(topics.ROCK_ESTIMATE, False))
        self.stop = False
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        next_at = 0.0
        while not self.stop:
            if time.monotonic() >= next_at:
                self.life.publish(to_msg(BearingLife, life_fields()))
                self.rock.publish(to_msg(RockEstimate, rock_fields()))
                next_at = time.monotonic() + 0.5
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.stop = True
        self.thread.join(timeout=5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


async def watch(url: str, profile: Path) -> dict[str, Any]:
    browser = Browser(profile)
    try:
        await browser.start()
        await browser.open(url)
        deadline, state = time.monotonic() + 90, {}
        while time.monotonic() < deadline:
            text = await browser.evaluate(STATE)
            state = json.loads(text) if text else {}
            if state.get("life") and state.get("rock"):
                break
            await asyncio.sleep(0.5)
        return state
    finally:
        await browser.close()


def test_bearing_life_and_rock_on_the_page(live_dashboard: LiveDashboard, tmp_path: Path) -> None:
    publisher = Publisher(live_dashboard.domain)
    try:
        state = asyncio.run(watch(live_dashboard.page_url, tmp_path / "profile"))
    finally:
        publisher.close()
    assert state.get("life"), state
    rows = {r["bearing"]: r for r in state["life"]["rows"]}
    for life in LIVES:  # the decoded values, and the table's text rounded as the page shows them
        row = rows[life.name]
        assert row["p_kn"] == pytest.approx(life.equivalent_load_n / 1e3, rel=1e-12)
        assert row["l10_h"] == pytest.approx(life.l10_h, rel=1e-12)
        assert row["damage"] == pytest.approx(life.damage, rel=1e-12)
        assert row["projected_h"] == pytest.approx(life.projected_life_h, rel=1e-12)
    cells = {r[0]: r for r in state["rows"]}
    assert cells["b1"][1] == f"{LIVES[0].equivalent_load_n / 1e3:.1f}" and cells["b2"][1] == "86.0"
    assert math.isclose(float(cells["b2"][2]), LIVES[1].l10_h, rel_tol=1e-2)
    assert state["rock"]["label"] == "medium" and state["rock"]["f"] == pytest.approx(6.3)
    assert state["rockText"].startswith("f = 6.3 ± 0.4, medium"), state["rockText"]
    assert state["errors"] == []
