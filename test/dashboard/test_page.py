"""Headless Chromium loads the twin's page from the dashboard, which plays the sample bag: data arrives over
the Foxglove WebSocket, the page decodes it, and every plot holds points. A screenshot is kept in tmp_path."""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import Any

import pytest
from cdp import Browser, chromium_path
from conftest import LiveDashboard

pytestmark = [pytest.mark.dds, pytest.mark.skipif(chromium_path() is None, reason="no chromium (tools/setup_env.sh)")]

STATE = "JSON.stringify(window.__twin ? {counts: __twin.counts, plots: __twin.plots, errors: __twin.errors, " \
        "lost: __twin.lostSamples, latency: __twin.latency.length, clock: __twin.clock.length, " \
        "uplot: typeof uPlot, badges: document.querySelectorAll('#zones .badge').length, scales: __twin.scales, " \
        "restarts: __twin.restarts} : null)"


def ready(state: dict[str, Any] | None) -> bool:
    if not state:
        return False
    plots, counts = state["plots"], state["counts"]
    topics = ("/roadheader/acceleration", "/roadheader/condition", "/roadheader/spectrum", "/diagnostics")
    return (
        all(plots.get(k, 0) > 0 for k in ("acc", "rms", "vel", "spec", "waterfall"))
        and plots["acc"] > 500 and plots["rms"] > 5  # what the test asserts: wait until it can hold (60 s)
        and all(counts.get(topic, 0) > 0 for topic in topics)
        and state["badges"] >= 6
        and state["restarts"] >= 1  # the looping player went back to the bag's start at least once
    )


async def load(url: str, profile: Path, shot: Path) -> dict[str, Any]:
    import json

    browser = Browser(profile)
    try:
        await browser.start()
        await browser.open(url)
        deadline, state = time.monotonic() + 60, None
        while time.monotonic() < deadline:
            text = await browser.evaluate(STATE)
            state = json.loads(text) if text else None
            if ready(state):
                break
            await asyncio.sleep(0.5)
        await asyncio.sleep(1.0)  # one more redraw before the picture
        await browser.screenshot(shot)
        return state or {}
    finally:
        await browser.close()


# rerun: the Foxglove server sometimes refuses a subscription to a channel it has just advertised (see
# test_fault_on_page.py); the page then never gets that topic (the CI run's /roadheader/condition: 0)
@pytest.mark.flaky(reruns=2)
def test_page_shows_live_data(live_dashboard: LiveDashboard, tmp_path: Path) -> None:
    shot = tmp_path / "page.png"
    state = asyncio.run(load(live_dashboard.page_url, tmp_path / "profile", shot))
    assert state.get("uplot") == "function", "uPlot not loaded (tools/vendor_uplot.sh)"
    assert state["errors"] == []
    counts = state["counts"]
    for topic in ("/roadheader/acceleration", "/roadheader/condition", "/roadheader/spectrum", "/diagnostics"):
        assert counts.get(topic, 0) > 0, (topic, counts)
    plots = state["plots"]
    assert plots["acc"] > 500 and plots["spec"] == 2001 and plots["rms"] > 5 and plots["waterfall"] >= 1, plots
    assert state["clock"] > 10 and state["badges"] >= 6
    assert shot.stat().st_size > 20_000  # a picture with content, not a blank page
    assert state["restarts"] >= 1, "the replay never looped while the page watched"
    for plot in ("acc", "rms", "vel"):
        assert state["scales"][plot]["sorted"], (plot, "time goes back on the x axis after the replay looped")
        check_axes_per_unit(state["scales"][plot], plot, sized=plot == "acc")


def check_axes_per_unit(note: dict[str, Any], plot: str, sized: bool) -> None:
    """head.alpha (rad/s^2, mrad/s) has its own y scale; the linear channels share one, which holds their data
    and (`sized`: the accelerations, signed around 0) is no wider than 4 x their span: no rad/s^2 range."""
    series = note["series"]
    linear = {name: scale for name, scale in series.items() if not name.endswith(".alpha")}
    assert "head.alpha" in series and len(linear) >= 6, series
    assert len(set(linear.values())) == 1 and series["head.alpha"] not in linear.values(), (plot, series)
    for scale, (lo, hi) in note["data"].items():
        low, high = note["range"][scale]
        assert low <= lo <= hi <= high, (plot, scale, note)
        if sized:
            assert high - low <= 4 * max(hi - lo, 1e-12), (plot, scale, note)  # the data's (+ uPlot's rounding)
