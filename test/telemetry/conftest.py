"""Fixtures of the telemetry tests: one real asyncua server (the controller stand-in) for the whole session.

Its address space takes 10-20 s to build on a loaded machine, so it is built once; a test that changes a
variable sets what it expects first.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from opcua_controller import VARIABLES, Controller


@pytest.fixture(scope="session")
def controller() -> Iterator[Controller]:
    server = Controller().start()
    yield server
    server.close()


@pytest.fixture
def fresh_controller(controller: Controller) -> Controller:
    """The session's controller with every variable back at its initial value."""
    for name, value in VARIABLES.items():
        controller.set(name, value)
    return controller
