"""A live dashboard for the tests of this folder: `play --loop --rate 3` of the sample bag (3x: a stalled
client overflows sooner), the monitor node and
`roadheader-twin dashboard` (any free ports) on a private localhost domain, each in its own process group."""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ros"))

import dds_helpers
import pipeline_helpers

SAMPLE_BAG = dds_helpers.REPO / "bags" / "fp6_sample"


@dataclass
class LiveDashboard:
    """Ports and processes of one dashboard session."""

    ws_url: str
    page_url: str
    domain: int
    procs: dict[str, Any]


def start_dashboard(domain: int, out: Path, extra: list[str]) -> tuple[Any, dict[str, int]]:
    """`roadheader-twin dashboard --port 0 --http-port 0`; its process and ports once it serves."""
    ready = out / "dashboard_ready.json"
    args = [sys.executable, "-m", "roadheader_twin.cli", "dashboard", "--port", "0", "--http-port", "0",
            "--ready-file", str(ready), *extra]
    proc = dds_helpers.spawn_node_process(args, pipeline_helpers.node_env(domain))
    dds_helpers.wait_until(lambda: ready.exists() or proc.poll() is not None, 60, "the dashboard to serve")
    if proc.poll() is not None:
        raise RuntimeError(f"dashboard exited {proc.returncode}: {dds_helpers.stop_process_group(proc)}")
    return proc, json.loads(ready.read_text())


@pytest.fixture(scope="module")  # stopped after each module: a session-long looping player slowed later DDS tests
def live_dashboard(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveDashboard]:
    dds_helpers.ensure_interfaces_built()
    domain = dds_helpers.private_domain_id("live_dashboard")  # not the test process's: later DDS tests use that
    out = tmp_path_factory.mktemp("dashboard")
    env = pipeline_helpers.node_env(domain)
    procs: dict[str, Any] = {}
    try:
        procs["monitor"] = dds_helpers.spawn_node_process(pipeline_helpers.node_args("monitor", {}), env)
        procs["dashboard"], ports = start_dashboard(domain, out, ["--backlog", "64"])
        procs["play"] = dds_helpers.spawn_node_process(
            [sys.executable, "-m", "roadheader_twin.cli", "play", str(SAMPLE_BAG), "--loop", "--rate", "3"], env
        )
        yield LiveDashboard(
            f"ws://127.0.0.1:{ports['ws_port']}", f"http://127.0.0.1:{ports['http_port']}/", domain, procs
        )
    finally:
        for proc in reversed(list(procs.values())):
            dds_helpers.stop_process_group(proc)
