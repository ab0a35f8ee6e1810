"""The `roadheader-twin` command for a process started by the launch file (the dashboard), found without the
venv on PATH.

`ros2 launch` runs with whatever PATH the shell has; a bare `roadheader-twin` is found only when the venv
is active. The package's own executables know better: lib/roadheader_twin/<node> starts with the
interpreter that installed the package (`#!<python>`, setup.py), so `<python> -m roadheader_twin.cli` is the
twin's command whatever PATH says. In order: that interpreter; a `roadheader-twin` console script in
lib/roadheader_twin/ (colcon puts console scripts there); one on PATH. None: `twin_command` raises
ExecutableNotFoundError with one line naming where it looked.

Standard library only: the launch file imports it in the launch process.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from roadheader_twin.ros.registry import NODES, PACKAGE

CLI = "roadheader-twin"


class ExecutableNotFoundError(RuntimeError):
    """No way to run `roadheader-twin` was found (the message says where it looked)."""


def installed_interpreter(prefix: Path) -> Path | None:
    """The interpreter named in the shebang of the package's first node executable under `prefix`."""
    for node in NODES:
        exe = prefix / "lib" / PACKAGE / node.name
        try:
            with exe.open("rb") as handle:
                first = handle.readline(4096).decode("utf-8", errors="replace").strip()
        except OSError:
            continue
        if first.startswith("#!") and " " not in first[2:].strip():
            python = Path(first[2:].strip())
            if python.is_file() and os.access(python, os.X_OK):
                return python
    return None


def twin_command(prefix: Path | None, path: str | None = None) -> list[str]:
    """argv of `roadheader-twin` for a package installed in `prefix` (None: not found by ament); `path` is
    the PATH to search last (default: the environment's)."""
    looked = []
    if prefix is not None:
        python = installed_interpreter(prefix)
        if python is not None:
            return [str(python), "-m", "roadheader_twin.cli"]
        script = prefix / "lib" / PACKAGE / CLI
        if script.is_file() and os.access(script, os.X_OK):
            return [str(script)]
        looked.append(f"{prefix}/lib/{PACKAGE}/ (no node executable with a usable interpreter, no {CLI})")
    found = shutil.which(CLI, path=path)
    if found is not None:
        return [found]
    looked.append(f"{CLI} on PATH")
    raise ExecutableNotFoundError(f"cannot run {CLI}: looked in " + ", ".join(looked) + " (install the package)")
