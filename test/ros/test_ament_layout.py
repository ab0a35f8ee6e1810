"""The ament layout without a reinstall: tools/link_ament_layout.py lays setup.py's data files into a fresh
prefix, setup.py's console scripts carry the package's prefix, and the launch file's `roadheader-twin` is
found from that layout (no DDS, no pip)."""

from __future__ import annotations

import os
import runpy
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from roadheader_twin.ros.executables import ExecutableNotFoundError, twin_command
from roadheader_twin.ros.registry import CONSOLE_PREFIX, NODES

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def prefix(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A prefix laid by the link script, run as tools/setup_env.sh runs it."""
    root = tmp_path_factory.mktemp("ament") / "prefix"
    done = subprocess.run(
        [sys.executable, str(REPO / "tools" / "link_ament_layout.py"), str(root)],
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return root


@pytest.mark.parametrize("node", [n.name for n in NODES])
def test_each_node_has_its_ros2_run_executable_for_this_interpreter(prefix: Path, node: str) -> None:
    """lib/roadheader_twin/<node>: the `ros2 run` name unchanged, executable, `#!<this interpreter>`."""
    exe = prefix / "lib" / "roadheader_twin" / node
    assert exe.is_file() and not exe.is_symlink(), exe
    assert os.access(exe, os.X_OK), exe
    text = exe.read_text(encoding="utf-8")
    assert text.splitlines()[0] == f"#!{sys.executable}"
    assert f"run([{node!r}, *sys.argv[1:]])" in text
    compile(text, str(exe), "exec")


def test_the_layout_has_nothing_else_in_lib(prefix: Path) -> None:
    """Exactly the registry's nodes in lib/roadheader_twin/ (a removed node leaves no stale executable)."""
    assert sorted(p.name for p in (prefix / "lib" / "roadheader_twin").iterdir()) == sorted(n.name for n in NODES)


def _setup_kwargs() -> dict[str, Any]:
    cwd = Path.cwd()
    try:
        os.chdir(REPO)  # data_files() globs relative to the repository
        namespace = runpy.run_path(str(REPO / "setup.py"), run_name="ament_layout_test")
        kwargs: dict[str, Any] = namespace["setup_kwargs"]()
    finally:
        os.chdir(cwd)
    return kwargs


def test_console_scripts_carry_the_package_prefix() -> None:
    """No generic `monitor`, `player`, `recorder` ... on PATH: roadheader-twin-<node with dashes> each."""
    scripts = {
        name.strip(): target.strip()
        for name, target in (line.split("=") for line in _setup_kwargs()["entry_points"]["console_scripts"])
    }
    expected = {f"{CONSOLE_PREFIX}{n.name.replace('_', '-')}": f"{n.module}:main" for n in NODES}
    assert scripts == {"roadheader-twin": "roadheader_twin.cli:main", **expected}
    assert scripts["roadheader-twin-rotor-simulator"] == "roadheader_twin.ros.rotor_simulator:main"
    assert not {n.name for n in NODES} & set(scripts)


def test_no_committed_file_names_a_machine_interpreter() -> None:
    """A tracked file with a shebang uses `#!/usr/bin/env ...`: a committed `#!/some/venv/bin/python` runs
    nowhere else (the node executables are generated at install time instead)."""
    tracked = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, capture_output=True, check=True).stdout
    bad = []
    for name in filter(None, tracked.decode().split("\0")):
        path = REPO / name
        if not path.is_file():
            continue
        with path.open("rb") as handle:
            first = handle.readline(200)
        if first.startswith(b"#!") and not first.startswith(b"#!/usr/bin/env "):
            bad.append(f"{name}: {first.decode(errors='replace').strip()}")
    assert not bad, bad


def test_the_launch_file_finds_the_twin_command_without_the_venv_on_path(prefix: Path, tmp_path: Path) -> None:
    """`ros2 launch ... dashboard:=true` from a shell without the venv: the command is the interpreter the
    package was installed with, and it runs with a PATH that has no venv."""
    command = twin_command(prefix, path="/usr/bin:/bin")
    assert command == [sys.executable, "-m", "roadheader_twin.cli"]
    env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    env["PATH"] = "/usr/bin:/bin"
    env["PYTHONPATH"] = str(REPO)
    done = subprocess.run([*command, "dashboard", "--help"], env=env, cwd=tmp_path, capture_output=True, text=True,
                          timeout=120, check=False)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "dashboard" in done.stdout


def test_the_twin_command_falls_back_and_says_where_it_looked(tmp_path: Path) -> None:
    """A node executable whose interpreter is gone: the console script in lib/, then PATH; none: one line."""
    lib = tmp_path / "prefix" / "lib" / "roadheader_twin"
    lib.mkdir(parents=True)
    for node in NODES:
        (lib / node.name).write_text("#!/nonexistent/python\n")
    with pytest.raises(ExecutableNotFoundError) as missing:
        twin_command(tmp_path / "prefix", path=str(tmp_path / "empty"))
    text = str(missing.value)
    assert "\n" not in text and "cannot run roadheader-twin: looked in" in text and "on PATH" in text
    script = lib / "roadheader-twin"
    script.write_text("#!/bin/sh\n")
    script.chmod(0o755)
    assert twin_command(tmp_path / "prefix", path="") == [str(script)]
    on_path = tmp_path / "bin"
    on_path.mkdir()
    (on_path / "roadheader-twin").write_text("#!/bin/sh\n")
    (on_path / "roadheader-twin").chmod(0o755)
    assert twin_command(None, path=str(on_path)) == [str(on_path / "roadheader-twin")]
    with pytest.raises(ExecutableNotFoundError):
        twin_command(None, path=str(tmp_path / "empty"))
