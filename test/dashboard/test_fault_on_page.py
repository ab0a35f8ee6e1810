"""A fault that starts mid-run on a live twin moves its channel's /diagnostics level after the onset, and the
twin's page shows it (issue 12 with the monitoring issue; docs/faults.md, "How to see a fault live").

A real DDS graph, no mocks: `roadheader-twin up --mode paced --no-random --duration inf --dashboard` with ten
picks of helix 0 lost from 5 s of sim time (`--set faults.lost_picks...`) and the monitor's alert / trip set
from the start (`--monitor-param`) at 1.25x / 2.5x the largest healthy velocity RMS of the same seed, measured
here offline with the monitor core on `simulate`'s run. Mean loads make the levels deterministic: healthy, every
translational channel stays below 22.7 mm/s (1 s windows); from one window after the onset head.ay lies at
33.6-42.7 mm/s (the lost picks leave a once-per-revolution load and its harmonics in the band). The test reads
/diagnostics and the condition indicators through the dashboard's Foxglove WebSocket, loads the page in headless
Chromium and keeps a screenshot in tmp_path (`fault_page.png`)."""

from __future__ import annotations

import asyncio
import json
import signal
import subprocess
import sys
import time
from contextlib import suppress
from pathlib import Path
from typing import Any

import dds_helpers
import numpy as np
import pytest
from cdp import Browser, chromium_path
from foxglove_client import FoxgloveClient, Received

from roadheader_twin.core.config import load_config
from roadheader_twin.core.simulate import run
from roadheader_twin.io.wire.typestore import twin_typestore
from roadheader_twin.monitor.core import ConditionMonitor

pytestmark = [pytest.mark.dds, pytest.mark.skipif(chromium_path() is None, reason="no chromium (tools/setup_env.sh)")]

CHANNEL, ONSET, SEED = "head.ay", 5.0, 1
FS = 2048.0  # Hz, the virtual accelerometer (ConditionIndicators.samples / FS = the window in s)
FAULT = ["faults.lost_picks.picks=[9, 10, 11, 12, 13, 14, 15, 16, 17, 18]", f"faults.lost_picks.onset={ONSET}"]
WATCHED = ("/diagnostics", "/roadheader/condition")
PAGE_PATIENCE_S = 120.0  # s for the page to show the fault once /diagnostics did (30 s was too short at load 25)
OK, WARN, ERROR = 0, 1, 2
PAGE = (
    "JSON.stringify({alarms: [...document.querySelectorAll('#alarms li')].map((li) => li.textContent), "
    "badges: [...document.querySelectorAll('#zones .badge')].map((b) => ({channel: b.dataset.channel, "
    "level: Number(b.dataset.level), text: b.textContent, cls: b.className})), "
    "errors: window.__twin ? __twin.errors : ['no page state']})"
)


def healthy_velocity_peak() -> float:
    """Largest velocity RMS (mm/s, full 1 s windows after the 0.5 s warm-up) over the translational channels of
    the healthy run (mean loads, SEED), by the monitor core on `simulate`'s sensor blocks."""
    config = load_config("fp6")
    monitor = ConditionMonitor()
    monitor.set_rotation(config.drive.speed_rpm / 60.0)
    peak = 0.0
    for block in run(config, seed=SEED, duration=ONSET, random=False).sensor:
        for c in monitor.feed(block).conditions:
            full = c.samples >= round(c.window_s * block.sample_rate)
            if full and c.velocity_unit == "mm/s" and 0.5 + c.window_s <= c.t_s < ONSET:
                peak = max(peak, c.velocity_rms)
    return peak


def stamp_s(header: Any) -> float:
    return float(header.stamp.sec + header.stamp.nanosec * 1e-9)


def diagnostics_of(got: Received, last: int | None = None) -> list[tuple[float, str, int]]:
    """(sim time s, channel, level) of every channel's vibration status in every (the `last`) /diagnostics
    message(s) seen; the envelope statuses (`<node>: <channel> envelope`, their own alarms) are not these."""
    store, out = twin_typestore(), []
    for _, _, payload in got.messages.get("/diagnostics", [])[-last if last else 0:]:
        msg = store.deserialize_cdr(payload, "diagnostic_msgs/msg/DiagnosticArray")
        out += [(stamp_s(msg.header), s.name.split(": ", 1)[-1], int(s.level)) for s in msg.status
                if not s.name.endswith(" envelope")]
    return out


def conditions_of(got: Received) -> list[tuple[float, str, int, float, int]]:
    """(sim time s, channel, level, velocity RMS, samples) of every ConditionIndicators seen."""
    store, out = twin_typestore(), []
    for _, _, payload in got.messages.get("/roadheader/condition", []):
        m = store.deserialize_cdr(payload, "roadheader_twin_msgs/msg/ConditionIndicators")
        out.append((stamp_s(m.header), m.channel, int(m.level), float(m.velocity_rms), int(m.samples)))
    return out


def fault_shown(got: Received) -> bool:
    """The newest /diagnostics says CHANNEL is above OK, at a sim time 2 s past the onset."""
    return any(ch == CHANNEL and level > OK and t >= ONSET + 2.0 for t, ch, level in diagnostics_of(got, last=1))


def page_shows(state: dict[str, Any]) -> bool:
    badge = [b for b in state["badges"] if b["channel"] == CHANNEL]
    alarm = [a for a in state["alarms"] if CHANNEL in a and "WARN" in a]
    return bool(alarm) and bool(badge) and badge[0]["level"] >= WARN


async def watch(ws_url: str, page_url: str, profile: Path, shot: Path) -> tuple[FoxgloveClient, dict[str, Any]]:
    """Read /diagnostics through the dashboard until the fault shows there, then until the page shows it."""
    client, browser = FoxgloveClient(ws_url, topics=WATCHED), Browser(profile)  # never behind the data
    await client.connect()
    # the client reads from the start, in the background: one that stops reading while Chromium starts (10-30 s
    # on a loaded machine) or while the page is evaluated falls behind the server's queues and was cut
    reading = asyncio.create_task(client.run(180.0, until=fault_shown))
    try:
        await browser.start()
        await browser.open(page_url)
        await reading
        reading = asyncio.create_task(client.run(PAGE_PATIENCE_S + 10.0))  # read on while the page catches up
        deadline, state = time.monotonic() + PAGE_PATIENCE_S, {}
        while time.monotonic() < deadline:
            text = await browser.evaluate(PAGE)
            state = json.loads(text) if text else {}
            if state and page_shows(state):
                break
            await asyncio.sleep(0.5)
        await asyncio.sleep(0.5)  # one more redraw (250 ms) before the picture
        await browser.screenshot(shot)
        return client, state
    finally:
        reading.cancel()
        with suppress(asyncio.CancelledError):
            await reading
        await browser.close()
        await client.close()


# Was a flake after the round-3 merges (the Foxglove client cut, ConnectionClosedOK, in a session with the other
# dashboard modules; reruns=2). Two causes removed: its domain was `1 + own % 101`, another pytest process's own
# when their pids were consecutive (now a claimed domain of its own), and its client did not read while Chromium
# started (now a background reader from the connection on).
# A third cause is open: the Foxglove server (foxglove-sdk 0.30.3) sometimes refuses a client's subscription to a
# channel it has just advertised ("attempted to subscribe to unknown channel: N" in dashboard.log), and that
# client never gets the topic (here /roadheader/condition: no condition at all). Rerun until the race is handled
# (a client that resubscribes on that status, or channels created before the server accepts clients).
@pytest.mark.flaky(reruns=2)
def test_a_fault_switched_on_mid_run_moves_its_diagnostics_level_and_the_page_shows_it(tmp_path: Path) -> None:
    dds_helpers.ensure_interfaces_built()
    healthy = healthy_velocity_peak()  # measured 22.7 mm/s (head.ay)
    alert, trip = 1.25 * healthy, 2.5 * healthy  # the ISO 20816-3 Annex suggestion: relative to a baseline
    logs = tmp_path / "logs"
    args = [sys.executable, "-m", "roadheader_twin.cli", "up", "--mode", "paced", "--no-random", "--seed", str(SEED),
            "--duration", "inf", "--log-dir", str(logs), "--dashboard", "--dashboard-port", "0", "--http-port", "0",
            "--monitor-param", f"alert_mm_s={alert:.3f}", "--monitor-param", f"trip_mm_s={trip:.3f}"]
    for override in FAULT:
        args += ["--set", override]
    # a domain of its own: the package's live_dashboard fixture (the sample bag, default thresholds) has another
    domain = dds_helpers.private_domain_id("fault_on_page")
    proc = subprocess.Popen(args, env=dds_helpers.dds_env(domain), cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    shot = tmp_path / "fault_page.png"
    try:
        ready = logs / "dashboard_ready.json"
        dds_helpers.wait_until(lambda: ready.exists() or proc.poll() is not None, 120, "the dashboard to serve")
        assert proc.poll() is None, dds_helpers.stop_process_group(proc)
        ports = json.loads(ready.read_text())
        client, page = asyncio.run(watch(f"ws://127.0.0.1:{ports['ws_port']}",
                                         f"http://127.0.0.1:{ports['http_port']}/", tmp_path / "profile", shot))
        proc.send_signal(signal.SIGINT)  # the unbounded run ends as by Ctrl-C
        output, _ = proc.communicate(timeout=90)
    finally:
        output_left = dds_helpers.stop_process_group(proc)
    assert proc.returncode == 130, output + output_left

    # /diagnostics through the dashboard: every channel OK before the onset, CHANNEL WARN after it
    diagnostics = diagnostics_of(client.got)
    before = [(t, ch, lv) for t, ch, lv in diagnostics if t < ONSET]
    assert {ch for t, ch, _ in before if t >= 1.5} >= {CHANNEL}, diagnostics[:20]  # full windows before the onset
    assert all(lv == OK for _, _, lv in before), before
    levels = [(t, lv) for t, ch, lv in diagnostics if ch == CHANNEL]
    first = next(t for t, lv in levels if lv > OK)
    # full windows only: a block the best-effort monitor lost restarts them (shorter windows scatter more)
    conditions = conditions_of(client.got)
    full = max(c[4] for c in conditions)
    conditions = [c for c in conditions if c[4] == full]
    # the level moves once a full window (1 s) lies in the fault, the minimum duration (0.5 s) and a block
    # (0.0625 s) later, + one diagnostics period (1 s wall, <= 1 s of sim time paced) if the client lost the change's
    # message. The window is the monitor's own first full one after the onset, not ONSET + 1 s: each block the
    # best-effort monitor loses restarts its windows, and how many it loses depends on the load (2.7 s at load 24)
    window_in_fault = min((t for t, ch, _, _, n in conditions if ch == CHANNEL and t - n / FS >= ONSET), default=None)
    assert window_in_fault is not None, "no full window of the fault reached the client"
    assert ONSET < first <= window_in_fault + 0.5 + 0.0625 + 1.0, (levels, window_in_fault)
    assert {lv for t, lv in levels if t >= first} == {WARN}, levels  # below the trip: 33.6-42.7 < 2.5 x 22.7 mm/s

    # the condition indicators say the same with the velocity they carry
    settled = [c for c in conditions if 1.5 <= c[0] < ONSET and not c[1].endswith("alpha")]  # mm/s channels
    # every translational channel has full windows before the onset, all OK; how many depends on the load (16 per
    # channel and s when the monitor loses nothing; 69 of 96 at a load average of 24), so it is not counted
    assert len({c[1] for c in settled}) == 6 and all(lv == OK for _, _, lv, _, _ in settled), settled
    assert max(v for _, _, _, v, _ in settled) <= healthy * (1 + 1e-9)  # the live twin is the offline run
    after = np.array([v for t, ch, _, v, _ in conditions if ch == CHANNEL and t >= ONSET + 1.0])
    assert after.size >= 16 and after.min() > alert, after  # every full window of the fault above the alert

    # the page: the alarm in #alarms, the badge of CHANNEL at WARN, no decoding error; the screenshot kept
    assert page_shows(page), page
    assert page["errors"] == [], "page errors (uPlot missing? tools/vendor_uplot.sh)"
    assert shot.stat().st_size > 20_000
