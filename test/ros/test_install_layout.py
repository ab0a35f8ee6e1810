"""The installed ament layout: `pip install --prefix` gives what `ros2 run roadheader_twin <node>` needs.

The package is installed from a copy of the tracked files (so the work tree gets no build/ or egg-info),
then an executable of lib/roadheader_twin/ is run directly, as ros2 run does, with the prefix's
site-packages on PYTHONPATH and the venv *not* on PATH: the executables name the interpreter that
installed them (`#!<sys.executable>`), so a shell without the venv activated still runs them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import dds_helpers
import pytest

from roadheader_twin.ros.registry import NODES as REGISTRY

pytestmark = pytest.mark.dds

# --ignore-installed: without it pip *uninstalls* the venv's editable roadheader_twin before installing into
# the other prefix.
PIP_INSTALL = [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation", "--ignore-installed"]
NODES = tuple(node.name for node in REGISTRY)


@pytest.fixture(scope="module")
def prefix(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The package installed with pip into a fresh prefix."""
    dds_helpers.ensure_interfaces_built()
    root = tmp_path_factory.mktemp("install")
    src, prefix = root / "src", root / "prefix"
    tracked = subprocess.run(
        ["git", "ls-files", "-z"], cwd=dds_helpers.REPO, capture_output=True, check=True
    ).stdout.split(b"\0")
    for name in filter(None, (t.decode() for t in tracked)):
        source = dds_helpers.REPO / name
        if source.is_file():
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, src / name)
    for node in NODES:  # node modules not committed yet
        rel = f"roadheader_twin/ros/{node}.py"
        if not (src / rel).exists() and (dds_helpers.REPO / rel).exists():
            shutil.copy2(dds_helpers.REPO / rel, src / rel)
    subprocess.run([*PIP_INSTALL, "--prefix", str(prefix), "."], cwd=src, check=True, capture_output=True, timeout=300)
    venv = subprocess.run(
        [sys.executable, "-m", "pip", "show", "-q", "roadheader_twin"], capture_output=True, check=False
    )
    assert venv.returncode == 0, "the venv's own roadheader_twin install must survive"
    return prefix


def test_ament_index_and_package_xml(prefix: Path) -> None:
    """The ament resource index marker, package.xml, params file and launch file are in share/."""
    assert (prefix / "share/ament_index/resource_index/packages/roadheader_twin").is_file()
    assert "<name>roadheader_twin</name>" in (prefix / "share/roadheader_twin/package.xml").read_text()
    assert (prefix / "share/roadheader_twin/config/twin_params.yaml").is_file()
    assert (prefix / "share/roadheader_twin/config/fastdds_twin.xml").is_file()
    assert (prefix / "share/roadheader_twin/launch/twin.launch.py").is_file()


@pytest.mark.parametrize("node", NODES)
def test_node_executables(prefix: Path, node: str) -> None:
    """lib/roadheader_twin/<node> exists and is executable (what ros2 run looks for)."""
    exe = prefix / "lib" / "roadheader_twin" / node
    assert exe.is_file(), exe
    assert os.access(exe, os.X_OK), f"{exe} is not executable"
    assert exe.read_text().splitlines()[0] == f"#!{sys.executable}"


def test_console_scripts_carry_the_package_prefix(prefix: Path) -> None:
    """bin/ has roadheader-twin-<node> for each node and no bare node name (it would shadow other tools)."""
    scripts = {path.name for path in (prefix / "bin").iterdir()}
    assert {node.console_script for node in REGISTRY} <= scripts, sorted(scripts)
    assert not set(NODES) & scripts, sorted(scripts)


def test_run_installed_node_like_ros2_run(prefix: Path, tmp_path: Path) -> None:
    """lib/roadheader_twin/load_generator --ros-args -p seed:=abc: the installed node exits 2 with one line."""
    site = next(prefix.glob("lib/python3*/site-packages"))
    env = dds_helpers.dds_env(dds_helpers.private_domain_id())
    venv_bin = str(Path(sys.executable).parent)
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep) if p != venv_bin)
    env.pop("VIRTUAL_ENV", None)
    env["PYTHONPATH"] = str(site)
    env["AMENT_PREFIX_PATH"] = f"{prefix}{os.pathsep}{sys.prefix}"
    exe = prefix / "lib" / "roadheader_twin" / "load_generator"
    result = subprocess.run(
        [str(exe), "--ros-args", "-p", "seed:=abc"], env=env, cwd=tmp_path, capture_output=True, text=True,
        timeout=60, check=False,
    )  # fmt: skip
    lines = [line for line in (result.stdout + result.stderr).splitlines() if line.strip()]
    assert result.returncode == 2, lines
    assert len(lines) == 1 and "parameter seed = 'abc': expected an integer" in lines[0], lines
    where = subprocess.run(
        [sys.executable, "-c", "import roadheader_twin.ros.load_generator as m; print(m.__file__)"],
        env=env, cwd=tmp_path, capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    assert where.startswith(str(site)), where
