"""The OPC UA bridge (S-T5): subscribe to a machine controller's variables, emit machine samples.

`OpcUaBridge(settings, emit).run(stop)` connects to `settings.endpoint` (opc.tcp://HOST:PORT[/path]),
checks that every mapped node id exists and holds a value, and subscribes to them (asyncua 2.1.0: one
subscription, publishing interval `publishing_interval_ms`, data-change notifications). Each notification
updates the node's quantity (raw value x the map's scale, column_map); the changes of one notification
message are coalesced into one MachineSample (sequence + 1), stamped with the newest source timestamp of
any value so far (the server's timestamp, else the bridge's clock; so never back in time, and a value
resent after a reconnection keeps its instant) and passed to `emit`. A subscription reports changes only, so
while connected and nothing changes the last state is emitted again every `republish_s` (0.1 s, one load
block; same stamp, next sequence): silence then means a lost link, never a steady machine.

Failures. Before the first sample: an endpoint that cannot be reached, a node id that does not parse or does
not exist, or a value that is not a number is a BridgeError (one line naming the endpoint / node, exit 2).
Once running, a lost connection (the server's keep-alive probe fails, the socket closes) is not an error:
the bridge reports `connected = False` (`on_status`), waits `backoff` s (0.5 s, doubling up to 10 s) and
connects and subscribes again, for as long as it runs; the follower sees no telemetry meanwhile (STALE).
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from roadheader_twin.errors import TwinError
from roadheader_twin.telemetry.column_map import TEXT_FIELDS, ColumnSpec
from roadheader_twin.telemetry.sample import MachineSample

BACKOFF_FIRST_S = 0.5
BACKOFF_MAX_S = 10.0


class BridgeError(TwinError):
    """The bridge cannot start: endpoint, node id or map (one line, exit 2)."""

    exit_code = 2


@dataclass(frozen=True)
class BridgeSettings:
    """Where and what the bridge reads. Times in s, the publishing interval in ms."""

    endpoint: str
    nodes: tuple[ColumnSpec, ...]  # column = the node id, e.g. ns=2;s=Machine.HeadSpeed
    publishing_interval_ms: float = 20.0
    timeout_s: float = 4.0  # per request, and the first connection attempt
    watchdog_s: float = 0.5  # s between two keep-alive probes of the server
    republish_s: float = 0.1  # s: while connected and nothing changes, the last state again (0: changes only)
    backoff_first_s: float = BACKOFF_FIRST_S
    backoff_max_s: float = BACKOFF_MAX_S

    def check(self) -> None:
        """BridgeError for an endpoint that is not opc.tcp://HOST:PORT or a node id that does not parse."""
        from asyncua import ua

        if not self.endpoint.startswith("opc.tcp://") or len(self.endpoint) <= len("opc.tcp://"):
            raise BridgeError(f"--endpoint {self.endpoint!r}: expected opc.tcp://HOST:PORT")
        if not self.nodes:
            raise BridgeError("--node: give at least one FIELD=NODEID, e.g. --node head_speed_rpm=ns=2;s=Speed")
        for spec in self.nodes:
            try:
                ua.NodeId.from_string(spec.column)
            except Exception:  # asyncua raises UaStringParsingError / ValueError / IndexError
                raise BridgeError(
                    f"--node {spec.field}={spec.column}: not an OPC UA node id (e.g. ns=2;s=Machine.Speed, ns=2;i=17)"
                ) from None


def backoff_delays(first_s: float, max_s: float) -> Any:
    """The waits between reconnection attempts: first_s, doubling, capped at max_s (an endless generator)."""
    delay = first_s
    while True:
        yield delay
        delay = min(2.0 * delay, max_s)


class _Handler:
    """asyncua's subscription handler: values into the bridge, one sample per notification message."""

    def __init__(self, bridge: OpcUaBridge) -> None:
        self.bridge = bridge

    def datachange_notification(self, node: Any, val: Any, data: Any) -> None:
        self.bridge.on_change(node.nodeid.to_string(), val, data.monitored_item.Value)

    def status_change_notification(self, status: Any) -> None:
        self.bridge.lost.set()


class OpcUaBridge:
    """Subscribes to the controller's variables and emits MachineSamples (module text)."""

    def __init__(
        self,
        settings: BridgeSettings,
        emit: Callable[[MachineSample], None],
        log: Callable[[str], None] = print,
        on_status: Callable[[bool, str], None] | None = None,
    ) -> None:
        settings.check()
        self.settings = settings
        self.emit = emit
        self.log = log
        self.on_status = on_status or (lambda _connected, _text: None)
        self.by_node: dict[str, ColumnSpec] = {}
        self.values: dict[str, Any] = {}
        self.sequence = 0
        self.connects = 0
        self.reconnects = 0
        self.connected = False
        self.lost = asyncio.Event()
        self._t_source: float | None = None
        self._flush_scheduled = False
        self._last_emit = 0.0  # monotonic s of the last sample emitted

    # ------------------------------------------------------------------------------------------- values

    def on_change(self, node_id: str, value: Any, data_value: Any) -> None:
        """One data change: store the scaled value, schedule the coalesced sample."""
        spec = self.by_node.get(node_id)
        if spec is None:
            return
        self.values[spec.field] = self._scaled(spec, value)
        stamp = getattr(data_value, "SourceTimestamp", None) or getattr(data_value, "ServerTimestamp", None)
        t_s = stamp.timestamp() if stamp is not None else time.time()
        self._t_source = t_s if self._t_source is None else max(self._t_source, t_s)  # never back in time
        if not self._flush_scheduled:
            self._flush_scheduled = True
            asyncio.get_running_loop().call_soon(self._flush)

    def _scaled(self, spec: ColumnSpec, value: Any) -> Any:
        if spec.field in TEXT_FIELDS:
            return "" if value is None else str(value)
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.log(f"node {spec.column} ({spec.field}): value {value!r} is not a number, taken as NaN")
            return math.nan
        return number * spec.scale()

    def _flush(self) -> None:
        self._flush_scheduled = False
        self._last_emit = time.monotonic()
        self.sequence += 1
        t_s = self._t_source if self._t_source is not None else time.time()
        self.emit(MachineSample(t_s=t_s, source="opcua", sequence=self.sequence, **self.values))

    # ------------------------------------------------------------------------------------------- session

    async def _session(self, first: bool) -> Any:
        """Connect, check the nodes, subscribe; the client (BridgeError on a first-time failure)."""
        from asyncua.client.client import Client
        from asyncua.ua.uaerrors import UaError, UaStatusCodeError

        s = self.settings
        client = Client(s.endpoint, timeout=s.timeout_s, watchdog_intervall=s.watchdog_s)

        async def lost(_error: Exception) -> None:
            self.lost.set()

        client.connection_lost_callback = lost
        try:
            await asyncio.wait_for(client.connect(), timeout=s.timeout_s + 1.0)
        except (OSError, TimeoutError, UaError, ConnectionError) as error:
            await _close(client)
            what = str(error) or type(error).__name__
            raise BridgeError(f"--endpoint {s.endpoint}: cannot connect ({what})") from None
        try:
            nodes = []
            for spec in s.nodes:
                node = client.get_node(spec.column)
                try:
                    value = await node.read_value()
                except UaStatusCodeError as error:
                    raise BridgeError(f"--node {spec.field}={spec.column}: {error}".splitlines()[0]) from None
                if spec.field not in TEXT_FIELDS and not _numeric(value):
                    raise BridgeError(f"--node {spec.field}={spec.column}: holds {value!r}, not a number")
                self.by_node[node.nodeid.to_string()] = spec
                nodes.append(node)
            subscription = await client.create_subscription(s.publishing_interval_ms, _Handler(self))
            await subscription.subscribe_data_change(nodes)
        except BaseException:
            await _close(client)
            raise
        self.lost.clear()
        self.connected = True
        self.connects += 1
        self.on_status(True, f"connected to {s.endpoint}, {len(nodes)} node(s) subscribed")
        return client

    def _republish(self) -> None:
        """The last state again (same stamp, next sequence) if nothing was emitted for republish_s."""
        period = self.settings.republish_s
        if self.sequence and period > 0 and time.monotonic() - self._last_emit >= period:
            self._flush()

    async def run(self, stop: asyncio.Event) -> None:
        """Bridge until `stop` is set; reconnect with backoff after a lost connection (module text)."""
        client = await self._session(first=True)
        delays = backoff_delays(self.settings.backoff_first_s, self.settings.backoff_max_s)
        period = self.settings.republish_s if self.settings.republish_s > 0 else None
        try:
            while not stop.is_set():
                await _first_of(stop, self.lost, timeout=period)
                if stop.is_set():
                    break
                if not self.lost.is_set():
                    self._republish()
                    continue
                self.connected = False
                self.on_status(False, f"connection to {self.settings.endpoint} lost; reconnecting")
                self.log(f"connection to {self.settings.endpoint} lost; reconnecting with backoff")
                await _close(client)
                client = None
                while client is None and not stop.is_set():
                    delay = next(delays)
                    try:
                        client = await self._session(first=False)
                    except BridgeError as error:
                        self.on_status(False, f"{error}; next attempt in {delay:g} s")
                        await _first_of(stop, asyncio.Event(), timeout=delay)
                self.reconnects += 1 if client is not None else 0
                delays = backoff_delays(self.settings.backoff_first_s, self.settings.backoff_max_s)
                if client is not None:
                    self.log(f"reconnected to {self.settings.endpoint}")
        finally:
            if client is not None:
                await _close(client)
            self.connected = False


def _numeric(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


async def _close(client: Any) -> None:
    """Disconnect, ignoring what a dead connection raises."""
    with contextlib.suppress(Exception):  # a dead transport raises whatever it raises: it is closed either way
        await asyncio.wait_for(client.disconnect(), timeout=2.0)


async def _first_of(a: asyncio.Event, b: asyncio.Event, timeout: float | None = None) -> None:
    """Wait until either event is set (or timeout s)."""
    tasks = [asyncio.ensure_future(a.wait()), asyncio.ensure_future(b.wait())]
    try:
        await asyncio.wait(tasks, timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for task in tasks:
            task.cancel()
