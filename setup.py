"""ament_python package roadheader_twin: a ROS 2 digital twin of the XTR260 cutting-head rotor.

The nodes are listed once, in roadheader_twin/ros/registry.py (loaded here by path: the package is not
importable while it is being built). Each becomes an executable <prefix>/lib/roadheader_twin/<node> for
`ros2 run` (the node's name), generated at build time into build/ament_executables/ and shipped as a data
file, and a console script with the package's prefix (`roadheader-twin-monitor`, ...: a bare `monitor` on
PATH would shadow other tools; colcon puts the console scripts into lib/roadheader_twin/ too, setup.cfg).
The executables start with the interpreter that builds the package (`#!<sys.executable>`, never
`#!/usr/bin/env python3`): `ros2 run` from a shell whose venv is not activated still runs the venv that has
the package. Nothing with an interpreter path is committed: each install writes its own.
"""

import runpy
import sys
from glob import glob
from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).resolve().parent
REGISTRY = runpy.run_path(str(HERE / "roadheader_twin" / "ros" / "registry.py"), run_name="roadheader_twin_registry")
PACKAGE = REGISTRY["PACKAGE"]
NODES = tuple(node.name for node in REGISTRY["NODES"])
EXECUTABLES = "build/ament_executables"  # relative to this file, as data_files wants


def node_executable(name: str, python: str = sys.executable) -> str:
    """The text of lib/roadheader_twin/<name>: run the node's main() with `python`."""
    module = REGISTRY["entry"](name).module
    return (
        f"#!{python}\n"
        f'"""`ros2 run {PACKAGE} {name}`: the {name} node ({module}), by the interpreter installed with."""\n'
        "import sys\n\n"
        f"from {PACKAGE}.ros.run import run\n\n"
        f"run([{name!r}, *sys.argv[1:]])\n"
    )


def write_executables(directory: Path, python: str = sys.executable) -> list[Path]:
    """Write one executable per node into `directory` (mode 755); their paths."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in NODES:
        path = directory / name
        path.write_text(node_executable(name, python), encoding="utf-8")
        path.chmod(0o755)
        paths.append(path)
    return paths


def data_files() -> list[tuple[str, list[str]]]:
    """The ament layout: index marker, package.xml, config, launch files and the node executables."""
    executables = write_executables(HERE / EXECUTABLES)
    return [
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", sorted(glob("config/*.yaml") + glob("config/*.xml") + glob("config/*.json"))),
        (f"share/{PACKAGE}/launch", sorted(glob("launch/*.py"))),
        (f"lib/{PACKAGE}", [f"{EXECUTABLES}/{path.name}" for path in executables]),
    ]


def setup_kwargs() -> dict[str, object]:
    """setup() arguments (data_files() writes the executables, so only when building)."""
    return {
        "name": PACKAGE,
        "version": "0.1.0",
        "packages": find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
        "package_data": {
            PACKAGE: ["py.typed", "data/*.yaml", "data/*.json", "dashboard/web/*", "dashboard/web/vendor/uplot/*"],
        },
        "data_files": data_files(),
        "install_requires": ["setuptools"],
        "zip_safe": False,
        "maintainer": "roadheader_twin developers",
        "maintainer_email": "twin@roadheader.invalid",
        "description": "Digital twin of the XTR260 roadheader cutting-head rotor (Zhang et al., Actuators 2022).",
        "license": "Apache-2.0",
        "python_requires": ">=3.11",
        "entry_points": {
            "console_scripts": [
                "roadheader-twin = roadheader_twin.cli:main",
                *(f"{node.console_script} = {node.module}:main" for node in REGISTRY["NODES"]),
            ],
        },
    }


# setuptools' build backend and colcon both run this file as __main__; tools/link_ament_layout.py imports
# data_files() under another name to lay the same files into an editable venv install.
if __name__ == "__main__":
    setup(**setup_kwargs())
