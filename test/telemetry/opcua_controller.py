"""A real asyncua server on the loopback standing in for the roadheader's controller (tests only).

`Controller(port=0)` runs the server in a thread with its own event loop: `start()` binds a free port (or the
one given: a restart after `stop()` comes back on the same port), `set(name, value)` writes a variable as
the controller would, `stop()` shuts the server down (the bridge's connection is lost). Variables live in
namespace 2 under string node ids `Machine.<name>` (ns=2;s=Machine.HeadSpeed ...).
"""

from __future__ import annotations

import asyncio
import socket
import threading
from collections.abc import Coroutine
from typing import Any

VARIABLES = {
    "HeadSpeed": 55.0,  # r/min
    "MotorPower": 200000.0,  # W
    "MotorCurrent": 330.0,  # A
    "SwingSpeed": 25.0,  # mm/s (1.5 m/min)
    "BoomSwing": 3.0,  # deg
    "BoomLift": -2.0,  # deg
    "RockF": 6.0,
    "RockClass": "fairly hard",
}
NAMESPACE_URI = "urn:xtr260:controller"


START_TIMEOUT_S = 600.0  # s for the server to come up (a bound for a hung start, not a speed check)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def node_id(name: str) -> str:
    """The node id string of a controller variable."""
    return f"ns=2;s=Machine.{name}"


class Controller:
    """The stand-in controller (module text)."""

    def __init__(self, port: int = 0) -> None:
        self.port = port or free_port()
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.server: Any = None
        self.nodes: dict[str, Any] = {}

    @property
    def endpoint(self) -> str:
        """opc.tcp://127.0.0.1:PORT/xtr260/"""
        return f"opc.tcp://127.0.0.1:{self.port}/xtr260/"

    def _run(self, coro: Coroutine[Any, Any, Any], timeout: float = 60.0) -> Any:
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    async def _start(self) -> None:
        from asyncua import Server, ua

        server = Server()
        await server.init()
        server.set_endpoint(self.endpoint)
        server.set_security_policy([ua.SecurityPolicyType.NoSecurity])
        index = await server.register_namespace(NAMESPACE_URI)
        assert index == 2
        machine = await server.nodes.objects.add_object(ua.NodeId("Machine", index), "Machine")
        for name, value in VARIABLES.items():
            current = self.nodes[name].value if name in self.nodes else value
            variable = await machine.add_variable(ua.NodeId(f"Machine.{name}", index), name, current)
            variable.value = current
            self.nodes[name] = variable
        await server.start()
        self.server = server

    def start(self) -> Controller:
        """Start (or restart on the same port) the server: building the address space took > 60 s at a load
        average of 25 on 2 cores (10-20 s at 10), hence START_TIMEOUT_S."""
        self._run(self._start(), START_TIMEOUT_S)
        return self

    def set(self, name: str, value: Any) -> None:
        """Write a variable, as the controller's program would."""
        node = self.nodes[name]
        node.value = value
        self._run(node.write_value(value))

    def stop(self) -> None:
        """Shut the server down (clients lose their connection)."""
        if self.server is not None:
            self._run(self.server.stop())
            self.server = None

    def close(self) -> None:
        """Stop the server and its thread; the sessions of clients whose link was cut are cancelled, not left
        pending (asyncio's "Task was destroyed but it is pending" at exit)."""
        self.stop()
        self._run(_cancel_other_tasks())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(10)
        if not self.thread.is_alive():
            self.loop.close()


async def _cancel_other_tasks() -> None:
    tasks = [task for task in asyncio.all_tasks() if task is not asyncio.current_task()]
    for task in tasks:
        task.cancel()
    await asyncio.gather(*tasks, return_exceptions=True)


class LossyLink:
    """A TCP forwarder between a client and the controller, on the controller's event loop: `cut()` drops
    every connection and refuses new ones (a cable pulled, a switch rebooting), `restore()` accepts again on
    the same port. Cheaper than restarting the server (whose address space takes seconds to build)."""

    def __init__(self, controller: Controller) -> None:
        self.controller = controller
        self.port = free_port()
        self.server: Any = None
        self.writers: list[asyncio.StreamWriter] = []

    @property
    def endpoint(self) -> str:
        """opc.tcp://127.0.0.1:PORT/xtr260/ through the link."""
        return f"opc.tcp://127.0.0.1:{self.port}/xtr260/"

    async def _pipe(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            while data := await reader.read(65536):
                writer.write(data)
                await writer.drain()
        except (ConnectionError, OSError):
            pass
        finally:
            writer.close()

    async def _on_client(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        up_reader, up_writer = await asyncio.open_connection("127.0.0.1", self.controller.port)
        self.writers += [writer, up_writer]
        await asyncio.gather(self._pipe(reader, up_writer), self._pipe(up_reader, writer))

    async def _listen(self) -> None:
        self.server = await asyncio.start_server(self._on_client, "127.0.0.1", self.port, reuse_address=True)

    async def _cut(self) -> None:
        if self.server is not None:
            self.server.close()
            self.server = None
        for writer in self.writers:
            writer.transport.abort()
        self.writers.clear()

    def restore(self) -> LossyLink:
        """Accept connections (again)."""
        self.controller._run(self._listen())
        return self

    def cut(self) -> None:
        """Drop every connection, refuse new ones."""
        self.controller._run(self._cut())
