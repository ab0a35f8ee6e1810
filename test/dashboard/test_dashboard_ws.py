"""The dashboard's Foxglove endpoint, driven by a `websockets` client offering only foxglove.sdk.v1: every
advertised channel carries CDR that the twin's own types decode, /clock is the server time, the monitor's
thresholds are parameters, reset-alarms is a service, and a client that stops reading costs the others nothing."""

from __future__ import annotations

import asyncio
import json
import subprocess
import sys
from typing import Any

import pytest
from conftest import LiveDashboard
from foxglove_client import FoxgloveClient, Received

from roadheader_twin.dashboard.schemas import ros2msg_schema
from roadheader_twin.io.wire.typestore import twin_typestore

pytestmark = pytest.mark.dds

EXPECTED = {
    "/roadheader/acceleration", "/roadheader/condition", "/roadheader/spectrum", "/diagnostics",
    "/roadheader/imu/head", "/roadheader/cutting_load/wrench", "/roadheader/dashboard/status",
}


def every_channel_has_data(got: Received) -> bool:
    topics = {ch["topic"] for ch in got.channels.values()}
    return topics >= EXPECTED and all(got.messages.get(t) for t in topics) and bool(got.parameters)


def overflowed(got: Received, stalled: FoxgloveClient) -> bool:
    status = got.messages.get("/roadheader/dashboard/status")
    address = "{}:{}".format(*stalled.ws.local_address[:2])
    return bool(status) and address in json.loads(status[-1][2])["client_overflows"]


# s a wait may last before it gives up; each returns as soon as its condition holds (at a load average of 25 the
# good client had no acceleration block after 40 s, and the bag played at 0.46x)
PATIENCE_S = 180.0


async def session(url: str) -> dict[str, Any]:
    good, stalled = FoxgloveClient(url), FoxgloveClient(url)
    await good.connect()
    await stalled.connect(receive_buffer=4096)
    await stalled.run(3.0, until=lambda g: any(c["topic"] == "/roadheader/acceleration" for c in g.channels.values()))
    await stalled.run(0.5)  # subscribed to everything; from now on it reads nothing
    await good.wait_parameters(20.0)
    await good.run(PATIENCE_S, until=every_channel_has_data)
    await good.call_service("/roadheader/monitor/reset_alarms", b"\x00\x01\x00\x00\x00")
    await good.run(8.0, until=lambda g: bool(g.service_responses))
    # read on while the stalled client overflows: at a load of 24 the bag played at 0.46x real time and 15 s
    # were not enough to fill its queue (a bound, it returns once the status names the stalled client)
    await good.run(PATIENCE_S, until=lambda g: overflowed(g, stalled))
    stalled_address = "{}:{}".format(*stalled.ws.local_address[:2])
    await good.close()
    await stalled.close()
    return {"got": good.got, "stalled": stalled_address}


@pytest.fixture(scope="module")
def seen(live_dashboard: LiveDashboard) -> dict[str, Any]:
    return asyncio.run(session(live_dashboard.ws_url))


def test_server_info(seen: dict[str, Any]) -> None:
    info = seen["got"].server_info
    assert {"time", "parameters", "services"} <= set(info["capabilities"])
    assert "cdr" in info["supportedEncodings"]


def test_every_channel_decodes_with_the_twin_types(seen: dict[str, Any]) -> None:
    """Each CDR channel: schema = the typestore's ros2msg text; every message deserialises; numbers make sense."""
    got: Received = seen["got"]
    store = twin_typestore()
    topics = {ch["topic"]: ch for ch in got.channels.values()}
    assert set(topics) >= EXPECTED, sorted(topics)
    assert "/roadheader/rotor_state" not in topics  # opt-in
    for topic, ch in topics.items():
        assert got.messages.get(topic), f"no message on {topic}"
        if ch["encoding"] == "json":
            continue
        assert ch["encoding"] == "cdr" and ch["schemaEncoding"] == "ros2msg"
        assert ch["schema"] == ros2msg_schema(ch["schemaName"])
        for _, _, payload in got.messages[topic]:
            store.deserialize_cdr(payload, ch["schemaName"])
    acc = [store.deserialize_cdr(p, "roadheader_twin_msgs/msg/AccelerationBlock")
           for _, _, p in got.messages["/roadheader/acceleration"]]
    assert {len(m.channels) for m in acc if m.samples_per_channel} == {7}
    cond = [store.deserialize_cdr(p, "roadheader_twin_msgs/msg/ConditionIndicators")
            for _, _, p in got.messages["/roadheader/condition"]]
    assert {c.channel for c in cond} == {ch.name for ch in acc[0].channels}
    assert all(c.velocity_unit in ("mm/s", "mrad/s") for c in cond)
    spec = store.deserialize_cdr(got.messages["/roadheader/spectrum"][0][2], "roadheader_twin_msgs/msg/Spectrum")
    assert spec.resolution_hz == 0.25 and len(spec.psd) == 2001


def test_clock_is_server_time(seen: dict[str, Any]) -> None:
    """Server time ops carry the bag's sim time (0 - 4.5 s, looping)."""
    times = seen["got"].times
    assert len(times) > 50 and min(times) >= 0 and max(times) < 5e9  # looping


def test_parameters_and_reset_service(seen: dict[str, Any]) -> None:
    params = {p["name"]: p["value"] for p in seen["got"].parameters}
    assert params["/roadheader/monitor.alert_mm_s"] == 4.5 and params["/roadheader/monitor.trip_mm_s"] == 7.1
    assert params["/roadheader/monitor.velocity_band_hz"] == [2.0, 1000.0]
    response = seen["got"].service_responses[0]
    assert response[4] == 1  # CDR header (4 bytes), then bool success
    assert b"every channel back to OK" in response


def test_stalled_client_costs_the_others_nothing(seen: dict[str, Any]) -> None:
    """While another client reads nothing, this one gets every acceleration block of each loop in order that the
    dashboard got, and the status channel counts the stalled client's overflow. The dashboard's own subscription
    is best effort (it never holds the twin back): on a busy machine it loses blocks before anything is
    forwarded (8 gaps at a load average of 24), which its status counts as lost_samples; what this client misses
    must be no more than that."""
    got: Received = seen["got"]
    store = twin_typestore()
    status_received, _, status_payload = got.messages["/roadheader/dashboard/status"][-1]
    index = [store.deserialize_cdr(p, "roadheader_twin_msgs/msg/AccelerationBlock")
             for received, _, p in got.messages["/roadheader/acceleration"] if received <= status_received]
    expected_next, missed = None, 0
    for m in index:
        first, n = int(m.first_sample_index), int(m.samples_per_channel)
        if expected_next is not None and first != 0:  # 0: the looping player started the bag again
            assert first >= expected_next, (first, expected_next)  # in order
            missed += first - expected_next
        expected_next = first + n
    assert len(index) > 50
    status = json.loads(status_payload)  # the last status: it counts every loss before the blocks above
    assert missed <= status["lost_samples"], (missed, status)  # lost before the dashboard, none for this client
    assert status["client_overflows"].get(seen["stalled"], 0) >= 1, status
    assert status["forwarded"]["/roadheader/acceleration"] >= len(index)


def test_port_in_use_is_one_line_and_exit_2(live_dashboard: LiveDashboard) -> None:
    port = live_dashboard.ws_url.rsplit(":", 1)[1]
    result = subprocess.run([sys.executable, "-m", "roadheader_twin.cli", "dashboard", "--port", port,
                             "--http-port", "0"], capture_output=True, text=True, timeout=60, check=False)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and f"ws port {port}" in result.stderr
