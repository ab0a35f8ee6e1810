"""The OPC UA bridge against a real asyncua server on the loopback standing in for the controller (S-T5).

Changing the controller's head-speed variable reaches the bridge as a MachineSample within one load block
(0.1 s of sim time, which paced is 0.1 s of wall time; measured here ~20 ms with a 20 ms publishing interval).
The bound is 1.0 s of wall time: 10 load blocks, so a loaded 2-core machine does not fail it, while a bridge
that polls slowly or misses data changes does. A lost server is reconnected with backoff; an endpoint that is
down, a node id that does not exist or does not parse are one-line BridgeErrors.
"""

from __future__ import annotations

import asyncio
import math
import time

import pytest
from opcua_controller import Controller, LossyLink, free_port, node_id

from roadheader_twin.telemetry.column_map import parse_map
from roadheader_twin.telemetry.opcua_bridge import BridgeError, BridgeSettings, OpcUaBridge, backoff_delays
from roadheader_twin.telemetry.sample import MachineSample

FOLLOW_BOUND_S = 1.0
MAP = [
    f"head_speed_rpm={node_id('HeadSpeed')}",
    f"motor_power_kw={node_id('MotorPower')}:W",
    f"swing_m_per_min={node_id('SwingSpeed')}:mm/s",
    f"boom_swing_rad={node_id('BoomSwing')}:deg",
    f"rock_class={node_id('RockClass')}",
]



def settings(endpoint: str, items: list[str] = MAP, **more: float) -> BridgeSettings:
    return BridgeSettings(endpoint, tuple(parse_map(items, "--node")), **more)


async def wait_for(samples: list[tuple[float, MachineSample]], test: object, timeout: float) -> float:
    """Wall time (monotonic) at which a sample satisfying `test` arrived; TimeoutError after timeout s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for t, s in samples:
            if test(s):  # type: ignore[operator]
                return t
        await asyncio.sleep(0.005)
    raise TimeoutError(f"no matching sample in {timeout} s; last {samples[-1:]}")


def test_a_speed_change_on_the_controller_is_bridged_within_one_load_block(fresh_controller: Controller) -> None:
    controller = fresh_controller
    samples: list[tuple[float, MachineSample]] = []

    async def scenario() -> tuple[float, MachineSample]:
        bridge = OpcUaBridge(settings(controller.endpoint), lambda s: samples.append((time.monotonic(), s)))
        stop = asyncio.Event()
        task = asyncio.ensure_future(bridge.run(stop))
        await wait_for(samples, lambda s: s.head_speed_rpm == 55.0, 30.0)  # subscribed: the initial values
        changed = time.monotonic()
        await asyncio.to_thread(controller.set, "HeadSpeed", 27.0)
        arrived = await wait_for(samples, lambda s: s.head_speed_rpm == 27.0, 10.0)
        stop.set()
        await task
        return arrived - changed, samples[-1][1]

    lag, last = asyncio.run(scenario())
    assert lag < FOLLOW_BOUND_S
    assert last.motor_power_kw == pytest.approx(200.0) and last.swing_m_per_min == pytest.approx(1.5)
    assert last.boom_swing_rad == pytest.approx(math.radians(3.0)) and last.rock_class == "fairly hard"
    assert last.source == "opcua" and math.isnan(last.motor_current_a)  # not mapped: not provided
    assert last.t_s == pytest.approx(time.time(), abs=30.0)  # the server's source timestamp (UTC epoch s)
    sequences = [s.sequence for _, s in samples]
    assert sequences == list(range(1, len(samples) + 1))


def test_a_lost_connection_is_reconnected_with_backoff(fresh_controller: Controller) -> None:
    controller = fresh_controller
    link = LossyLink(controller).restore()
    samples: list[tuple[float, MachineSample]] = []
    statuses: list[bool] = []

    async def scenario() -> OpcUaBridge:
        bridge = OpcUaBridge(
            settings(link.endpoint, MAP[:1], watchdog_s=0.3, backoff_first_s=0.2, backoff_max_s=1.0),
            lambda s: samples.append((time.monotonic(), s)),
            log=lambda _text: None,
            on_status=lambda ok, _text: statuses.append(ok),
        )
        stop = asyncio.Event()
        task = asyncio.ensure_future(bridge.run(stop))
        await wait_for(samples, lambda s: s.head_speed_rpm == 55.0, 30.0)
        await asyncio.to_thread(link.cut)
        deadline = time.monotonic() + 20.0
        while bridge.connected and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
        assert not bridge.connected
        await asyncio.sleep(1.0)  # a few refused attempts
        await asyncio.to_thread(controller.set, "HeadSpeed", 31.0)  # changed while the link is down
        await asyncio.to_thread(link.restore)
        await wait_for(samples, lambda s: s.head_speed_rpm == 31.0, 30.0)  # the new subscription's initial value
        stop.set()
        await task
        return bridge

    try:
        bridge = asyncio.run(scenario())
    finally:
        link.cut()
    assert bridge.reconnects == 1 and bridge.connects == 2
    assert statuses[0] is True and statuses.count(False) >= 2 and statuses[-1] is True  # lost + refused attempts
    assert all(s.head_speed_rpm in (55.0, 31.0) for _, s in samples)


def test_a_steady_machine_is_republished_so_that_silence_means_a_lost_link(fresh_controller: Controller) -> None:
    samples: list[tuple[float, MachineSample]] = []

    async def scenario() -> None:
        bridge = OpcUaBridge(settings(fresh_controller.endpoint, MAP[:1], republish_s=0.1),
                             lambda s: samples.append((time.monotonic(), s)))
        stop = asyncio.Event()
        task = asyncio.ensure_future(bridge.run(stop))
        first = await wait_for(samples, lambda s: True, 30.0)
        await wait_for(samples, lambda s: s.sequence >= 4, 10.0)  # nothing changed on the controller
        stop.set()
        await task
        assert samples[3][0] - first >= 0.3 * 0.95  # not sooner than every republish_s

    asyncio.run(scenario())
    assert {s.t_s for _, s in samples} == {samples[0][1].t_s}  # the same instant: repeats, not new data
    assert {s.head_speed_rpm for _, s in samples} == {55.0}
    assert [s.sequence for _, s in samples] == list(range(1, len(samples) + 1))


def test_backoff_doubles_up_to_its_cap() -> None:
    delays = backoff_delays(0.5, 10.0)
    assert [next(delays) for _ in range(7)] == [0.5, 1.0, 2.0, 4.0, 8.0, 10.0, 10.0]


def test_an_endpoint_that_is_down_is_one_line() -> None:
    endpoint = f"opc.tcp://127.0.0.1:{free_port()}"
    bridge = OpcUaBridge(settings(endpoint, MAP[:1], timeout_s=2.0), lambda _s: None)
    with pytest.raises(BridgeError, match=f"--endpoint {endpoint}: cannot connect") as caught:
        asyncio.run(bridge.run(asyncio.Event()))
    assert "\n" not in str(caught.value) and caught.value.exit_code == 2


def test_a_node_id_the_controller_does_not_have_is_one_line(controller: Controller) -> None:
    bridge = OpcUaBridge(settings(controller.endpoint, ["head_speed_rpm=ns=2;s=Machine.Nope"]), lambda _s: None)
    with pytest.raises(BridgeError, match=r"--node head_speed_rpm=ns=2;s=Machine.Nope: .*BadNodeIdUnknown"):
        asyncio.run(bridge.run(asyncio.Event()))


def test_a_text_variable_mapped_to_a_number_is_refused(controller: Controller) -> None:
    bridge = OpcUaBridge(settings(controller.endpoint, [f"head_speed_rpm={node_id('RockClass')}"]), lambda _s: None)
    with pytest.raises(BridgeError, match="holds 'fairly hard', not a number"):
        asyncio.run(bridge.run(asyncio.Event()))


@pytest.mark.parametrize(
    ("endpoint", "items", "text"),
    [("http://127.0.0.1:4840", MAP[:1], "expected opc.tcp://HOST:PORT"),
     ("opc.tcp://127.0.0.1:4840", ["head_speed_rpm=ns=x;q=1"], "not an OPC UA node id")],
)
def test_bad_endpoint_or_node_syntax_is_refused_before_connecting(endpoint: str, items: list[str], text: str) -> None:
    with pytest.raises(BridgeError, match=text):
        settings(endpoint, items).check()
