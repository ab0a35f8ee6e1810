"""Fixtures shared across the test tree: the repository, the sample bag, the CLI as a user runs it, a short run."""

from __future__ import annotations

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
from twin_cli import REPO, run_twin

RunCli = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="session")
def repo() -> Path:
    """The repository root."""
    return REPO


@pytest.fixture(scope="session")
def sample_bag() -> Path:
    """bags/fp6_sample: 4.5 s of the virtual accelerometer (AccelerationBlock only) with its configuration."""
    return REPO / "bags" / "fp6_sample"


@pytest.fixture(scope="session")
def run_cli() -> RunCli:
    """run_cli(*args, timeout=300, env=None): `roadheader-twin ARGS` in a child process, from the repo root."""
    return run_twin


@pytest.fixture(scope="session")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 0.3 s fp6 simulate folder (seed 3) with timeseries.npz, summary.json, config.yaml and bag/."""
    from roadheader_twin.core.config import load_config
    from roadheader_twin.core.simulate import run
    from roadheader_twin.output import write_simulation

    out = tmp_path_factory.mktemp("short_run") / "run"
    write_simulation(run(load_config("fp6"), 3, 0.3), out)
    return out
