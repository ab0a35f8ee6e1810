"""What a node process loads before it can start: only the libraries its node needs (docs/BENCHMARKS.md, start-up).

Importing is most of a node's start-up (seconds under load): numba costs 0.25 s of CPU to import and 0.35 s to
load its first cached kernel, scipy.signal 0.6 s (1.5 s since scipy 1.17: it pulls in scipy.stats, optimize,
sparse, interpolate; the sensor's anti-alias filter does without it, core/antialias.py).
Each case imports one module in a fresh interpreter and lists which heavy libraries ended up in sys.modules.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
# the heavy libraries of the package's other parts (analysis, sweep, calibration, LMS and bag files)
HEAVY = (
    "numba",
    "scipy",
    "scipy.linalg",
    "scipy.signal",
    "scipy.stats",
    "scipy.optimize",
    "matplotlib",
    "pandas",
    "pyarrow",
    "dask",
    "distributed",
    "pyuff",
    "rosbags",
    "rclpy",
)
STATEMENTS = {
    # numba (kernels) yes; scipy.signal / stats / optimize no (numba itself imports scipy and, once a cached
    # kernel loads, scipy.linalg for its BLAS)
    "roadheader_twin.ros.rotor_simulator": "import roadheader_twin.ros.rotor_simulator",
    "roadheader_twin.ros.load_generator": "import roadheader_twin.ros.load_generator",
    # numba yes (the anti-alias section filter), scipy.signal no (core/antialias.py designs it without)
    "roadheader_twin.ros.virtual_accelerometer": "import roadheader_twin.ros.virtual_accelerometer",
    # neither numba nor scipy: bags in, bags out
    "roadheader_twin.ros.recorder": "import roadheader_twin.ros.recorder",
    "roadheader_twin.ros.player": "import roadheader_twin.ros.player",
    # the command line: its parser, with every subcommand registered (--help, up), loads none of them (rosbags:
    # only the bag commands' handlers)
    "roadheader_twin.cli": "import roadheader_twin.cli; roadheader_twin.cli.build_parser()",
    # `up` before its nodes start: the bring-up and the load generator's memory check (core.config.sizing, not
    # core.simulate, which loads the model, numba and the sensor)
    "roadheader_twin.commands.up": "import roadheader_twin.commands.up, roadheader_twin.ros.bringup\n"
    "from roadheader_twin.core.config import load_config\nfrom roadheader_twin.core.config.sizing import factor_bytes\n"
    "factor_bytes(load_config('fp6'), 20.0)",
}
ALLOWED = {
    "roadheader_twin.ros.rotor_simulator": {"numba", "scipy", "scipy.linalg", "rosbags", "rclpy"},
    "roadheader_twin.ros.load_generator": {"numba", "scipy", "scipy.linalg", "rosbags", "rclpy"},
    "roadheader_twin.ros.virtual_accelerometer": {"numba", "scipy", "scipy.linalg", "rosbags", "rclpy"},
    "roadheader_twin.ros.recorder": {"rosbags", "rclpy"},
    "roadheader_twin.ros.player": {"rosbags", "rclpy"},
    "roadheader_twin.cli": set(),
    "roadheader_twin.commands.up": set(),
}


def loaded_after(statement: str) -> set[str]:
    """The HEAVY libraries in sys.modules after running `statement` in a fresh interpreter of this venv."""
    probe = f"import json, sys\n{statement}\nprint(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, env=env, cwd=REPO, timeout=120, check=False
    )
    assert result.returncode == 0, result.stderr
    return set(json.loads(result.stdout.strip().splitlines()[-1]))


def test_the_probe_sees_what_a_module_loads() -> None:
    assert loaded_after("import roadheader_twin.core.model.loads") >= {"numba", "scipy"}
    assert "scipy.signal" in loaded_after("import roadheader_twin.analysis.spectra")
    assert "numba" not in loaded_after("import roadheader_twin.core.model.step_control")  # the model only when used


@pytest.mark.parametrize("module", sorted(STATEMENTS))
def test_a_node_imports_only_what_it_needs(module: str) -> None:
    assert loaded_after(STATEMENTS[module]) - ALLOWED[module] == set()
