"""rosbag2 metadata.yaml (version 9) of the twin's bags: written by the writer and the repair, and parsed.

Layout written (the one `ros2 bag record -s mcap` writes): rosbag2_bagfile_information with version 9,
storage_identifier "mcap", relative_file_paths, starting_time / duration in ns, message_count,
topics_with_message_count (name, type, serialization_format "cdr", offered_qos_profiles as a list of dicts,
type_description_hash RIHS01_...), compression_format / compression_mode "" (the zstd compression is inside
the MCAP chunks, invisible at this level, like ros2 bag's storage presets), files (per-file path, start,
duration, count), custom_data, ros_distro.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2.metadata import dump_qos_v9, parse_qos

from roadheader_twin.errors import BagError

METADATA_FILE = "metadata.yaml"
VERSION = 9
ROS_DISTRO = "kilted"
# custom_data key holding the resolved twin configuration (YAML text of TwinConfig.to_dict()) of the run
CONFIG_KEY = "roadheader_twin.config"  # a data key of every bag written so far (kept through the core/ move)
REPAIR_HINT = "`roadheader-twin bag repair DIR`"


@dataclass
class TopicRecord:
    """One topic of a bag: name, type, offered QoS profiles, RIHS01 type hash ('' if unknown), count."""

    name: str
    msgtype: str
    qos: list[Qos]
    type_hash: str = ""
    count: int = 0


@dataclass
class FileRecord:
    """One storage file: name relative to the bag directory, first / last message time in ns, count."""

    path: str
    start_ns: int = 2**63 - 1
    end_ns: int = 0
    count: int = 0

    def add(self, t_ns: int) -> None:
        """Count one message at `t_ns`."""
        self.start_ns = min(self.start_ns, t_ns)
        self.end_ns = max(self.end_ns, t_ns)
        self.count += 1


@dataclass
class BagMetadata:
    """What metadata.yaml says of a bag."""

    topics: list[TopicRecord]
    files: list[FileRecord]
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        """Messages in all files."""
        return sum(f.count for f in self.files)

    @property
    def start_ns(self) -> int:
        """Time of the first message in ns (0 for an empty bag)."""
        starts = [f.start_ns for f in self.files if f.count]
        return min(starts) if starts else 0

    @property
    def end_ns(self) -> int:
        """Time of the last message in ns (0 for an empty bag)."""
        ends = [f.end_ns for f in self.files if f.count]
        return max(ends) if ends else 0


def metadata_dict(meta: BagMetadata) -> dict[str, Any]:
    """The rosbag2_bagfile_information mapping of `meta`."""
    start, end = meta.start_ns, meta.end_ns
    return {
        "version": VERSION,
        "storage_identifier": "mcap",
        "relative_file_paths": [f.path for f in meta.files],
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": meta.message_count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": t.name,
                    "type": t.msgtype,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": dump_qos_v9(t.qos),
                    "type_description_hash": t.type_hash,
                },
                "message_count": t.count,
            }
            for t in meta.topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": [
            {
                "path": f.path,
                "starting_time": {"nanoseconds_since_epoch": f.start_ns if f.count else 0},
                "duration": {"nanoseconds": f.end_ns - f.start_ns if f.count else 0},
                "message_count": f.count,
            }
            for f in meta.files
        ],
        "custom_data": dict(meta.custom_data) or None,
        "ros_distro": ROS_DISTRO,
    }


def dump_yaml(data: object) -> str:
    """Block-style YAML text, keys in insertion order."""
    return yaml.safe_dump(data, default_flow_style=False, sort_keys=False)


def qos_yaml(qos: list[Qos]) -> str:
    """offered_qos_profiles as the YAML string stored in the MCAP channel metadata (v9 enums as names)."""
    return dump_yaml(dump_qos_v9(qos)).strip()


def write_metadata(bag_dir: Path, meta: BagMetadata) -> None:
    """Write `bag_dir/metadata.yaml` atomically (temporary file, fsync, rename)."""
    text = dump_yaml({"rosbag2_bagfile_information": metadata_dict(meta)})
    tmp = bag_dir / f".{METADATA_FILE}.tmp"
    with tmp.open("w", encoding="utf8") as out:
        out.write(text)
        out.flush()
        os.fsync(out.fileno())
    tmp.replace(bag_dir / METADATA_FILE)


def read_metadata(bag_dir: Path) -> BagMetadata:
    """Parse `bag_dir/metadata.yaml`; BagError naming the file if it is missing or malformed."""
    path = bag_dir / METADATA_FILE
    if bag_dir.is_file():
        raise BagError(bag_dir, "is a file, not a bag directory (give the folder holding metadata.yaml)")
    if not bag_dir.is_dir():
        raise BagError(bag_dir, "not a bag directory (missing or not a directory)")
    if not path.is_file():
        if not any(bag_dir.iterdir()):
            raise BagError(bag_dir, "empty folder: no metadata.yaml and no .mcap file (not a bag)")
        raise BagError(path, f"missing ({REPAIR_HINT} rebuilds it from the .mcap files)")
    try:
        text = path.read_text("utf8")
    except OSError as err:
        raise BagError(path, f"cannot read ({err.strerror})") from None
    except UnicodeDecodeError:
        raise BagError(path, "not text (garbage instead of rosbag2 metadata)") from None
    try:
        info = yaml.safe_load(text)["rosbag2_bagfile_information"]
        if info["storage_identifier"] != "mcap":
            raise BagError(path, f"storage {info['storage_identifier']!r} is not mcap")
        topics = [
            TopicRecord(
                name=t["topic_metadata"]["name"],
                msgtype=t["topic_metadata"]["type"],
                qos=parse_qos(t["topic_metadata"].get("offered_qos_profiles") or []),
                type_hash=t["topic_metadata"].get("type_description_hash", ""),
                count=int(t["message_count"]),
            )
            for t in info["topics_with_message_count"]
        ]
        files = [_file_record(f) for f in info.get("files") or []]
        if not files:  # version < 5: no per-file information
            files = [FileRecord(str(p), 0, 0, 0) for p in info["relative_file_paths"] or []]
        custom = {str(k): str(v) for k, v in (info.get("custom_data") or {}).items()}
    except BagError:
        raise
    except Exception as err:  # malformed YAML or a missing / mistyped key
        raise BagError(path, f"malformed rosbag2 metadata ({type(err).__name__}: {one_line(err)})") from None
    if not files:
        raise BagError(path, f"lists no .mcap file ({REPAIR_HINT} rebuilds it from the .mcap files)")
    return BagMetadata(topics, files, custom)


def find_bag_dir(path: Path) -> Path:
    """The bag directory `path` names: itself, or `path/bag` for a run folder (`up --record DIR`,
    `simulate --out DIR`) that holds neither metadata.yaml nor a .mcap file of its own."""
    own = path.is_dir() and ((path / METADATA_FILE).exists() or any(path.glob("*.mcap")))
    return path / "bag" if not own and (path / "bag").is_dir() else path


def _file_record(f: dict[str, Any]) -> FileRecord:
    start = int(f["starting_time"]["nanoseconds_since_epoch"])
    return FileRecord(
        str(f["path"]), start, start + int(f["duration"]["nanoseconds"]), int(f["message_count"])
    )


def one_line(err: object) -> str:
    """An exception text squeezed onto one line."""
    text = " ".join(str(err).split())
    return text or type(err).__name__
