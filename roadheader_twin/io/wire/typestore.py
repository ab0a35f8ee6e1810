"""The rosbags typestore of the twin: Kilted std/geometry/sensor/rosgraph msgs plus roadheader_twin_msgs.

The twin's .msg files are read as text (never compiled here) from the first directory that has them:

1. `<repo>/msg_defs/msg`, found relative to this package (a source checkout or an editable install);
2. `share/roadheader_twin_msgs/msg` under each prefix of `AMENT_PREFIX_PATH`, then under `sys.prefix`
   (the compiled interface package of a colcon workspace or of the venv).

`ROADHEADER_TWIN_MSG_DIR` overrides both (a directory holding the .msg files). No ROS import.
"""

from __future__ import annotations

import os
import sys
from functools import cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from roadheader_twin.errors import TwinError
from roadheader_twin.topics import MSG_PACKAGE

STORE = Stores.ROS2_KILTED
MSG_NAMES = (
    "ChannelInfo",
    "AccelerationBlock",
    "CuttingLoad",
    "RotorState",
    "ConditionIndicators",
    "Spectrum",
    "OperatingPoint",
    "MachineState",
    "LoadEstimate",
    "BearingLoadEstimate",
    "RockEstimate",
    "BearingLife",
)
MSG_DIR_ENV = "ROADHEADER_TWIN_MSG_DIR"


class MsgDefinitionError(TwinError):
    """The twin's .msg files are in none of the searched directories."""

    def __init__(self, searched: list[Path]) -> None:
        where = ", ".join(str(p) for p in searched) or "(no candidate directory)"
        super().__init__(f"{MSG_PACKAGE} .msg files not found; searched: {where}")
        self.searched = searched


def msg_search_path() -> list[Path]:
    """Candidate directories for the twin's .msg files, in the order they are tried."""
    if override := os.environ.get(MSG_DIR_ENV):
        return [Path(override)]
    repo_root = Path(__file__).resolve().parents[3]
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [repo_root / "msg_defs" / "msg", *(Path(p) / "share" / MSG_PACKAGE / "msg" for p in prefixes)]


def find_msg_dir() -> Path:
    """The first directory of `msg_search_path()` holding every one of the twin's .msg files."""
    searched = msg_search_path()
    for candidate in searched:
        if all((candidate / f"{name}.msg").is_file() for name in MSG_NAMES):
            return candidate
    raise MsgDefinitionError(searched)


def twin_msg_texts(msg_dir: Path | None = None) -> dict[str, str]:
    """Full type name ("roadheader_twin_msgs/msg/CuttingLoad") -> .msg text."""
    directory = find_msg_dir() if msg_dir is None else msg_dir
    return {f"{MSG_PACKAGE}/msg/{name}": (directory / f"{name}.msg").read_text("utf8") for name in MSG_NAMES}


def build_typestore(msg_dir: Path | None = None) -> Typestore:
    """A new typestore: the Kilted store with the twin's messages registered from their .msg text."""
    store = get_typestore(STORE)
    types = {}
    for name, text in twin_msg_texts(msg_dir).items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


@cache
def twin_typestore() -> Typestore:
    """The process-wide typestore (built once; treat as read-only)."""
    return build_typestore()
