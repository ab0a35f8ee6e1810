"""Reading the twin's rosbag2 MCAP bags (rosbags): info, time-ordered messages with QoS, whole-run blocks.

Every problem with a bag - missing directory, metadata.yaml or .mcap file, truncated file (no footer: the
writer was killed; `repair_bag` fixes that), garbage inside a chunk (zstd checksum), undecodable message - is
raised as one `BagError` whose text is one line naming the file and what is wrong.
"""

from __future__ import annotations

import heapq
from collections.abc import Collection, Iterator, Sequence
from contextlib import suppress
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from rosbags.interfaces import Connection, ConnectionExtRosbag2, Qos
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_types_from_msg
from rosbags.typesys.store import Typestore

from roadheader_twin import topics as twin_topics
from roadheader_twin.core.blocks import LoadBlock, SensorBlock, StateBlock
from roadheader_twin.errors import BagError
from roadheader_twin.io.bag.metadata import REPAIR_HINT, BagMetadata, one_line, read_metadata
from roadheader_twin.io.wire.messages import load_block_from_msg, sensor_block_from_msg, state_block_from_msg
from roadheader_twin.io.wire.typestore import build_typestore, twin_typestore


@dataclass(frozen=True)
class TopicInfo:
    """A recorded topic: name, type, message count, offered QoS profiles, RIHS01 type hash."""

    name: str
    msgtype: str
    count: int
    qos: tuple[Qos, ...]
    type_hash: str


@dataclass(frozen=True)
class BagInfo:
    """What `bag_info` reports: times in ns, size in bytes (all storage files)."""

    path: Path
    topics: tuple[TopicInfo, ...]
    files: tuple[str, ...]
    message_count: int
    start_ns: int
    end_ns: int
    size_bytes: int

    @property
    def duration_s(self) -> float:
        """Time from the first to the last message in s."""
        return (self.end_ns - self.start_ns) * 1e-9

    def topic(self, name: str) -> TopicInfo:
        """The TopicInfo of `name` (KeyError if not recorded)."""
        for t in self.topics:
            if t.name == name:
                return t
        raise KeyError(name)


@dataclass(frozen=True)
class RawMessage:
    """One recorded message, CDR-serialized as on the wire: topic, type, log time in ns, bytes."""

    topic: str
    msgtype: str
    t_ns: int
    data: bytes | memoryview


def _storage_paths(bag_dir: Path, meta: BagMetadata) -> list[Path]:
    paths = [bag_dir / Path(f.path).name for f in meta.files]
    for path in paths:
        if not path.is_file():
            raise BagError(path, "missing (listed in metadata.yaml)")
    return paths


def _explain(err: BaseException, path: Path | None = None) -> str:
    if isinstance(err, OSError) and err.strerror:
        return f"cannot read ({err.strerror})"
    with suppress(OSError):
        if path is not None and path.stat().st_size == 0:
            return "empty file (0 bytes): nothing was recorded in it"
    text = one_line(err)
    if "end magic" in text or "footer" in text.lower():
        return f"truncated or not closed (no MCAP footer; was the writer killed? run {REPAIR_HINT})"
    if "magic" in text.lower():
        return f"not an MCAP file ({text})"
    return f"corrupt or truncated MCAP ({type(err).__name__}: {text})"


def file_messages(path: Path, wanted: Collection[str] | None) -> Iterator[tuple[int, str, str, bytes]]:
    """(t_ns, topic, type, data) of one storage file in time order; BagError naming the file on any fault."""
    try:
        reader = Reader(path)
        reader.open()
    except Exception as err:
        raise BagError(path, _explain(err, path)) from None
    try:
        conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
        if not conns:
            return
        try:
            for conn, t_ns, data in reader.messages(connections=conns):
                yield t_ns, conn.topic, conn.msgtype, data
        except BagError:
            raise
        except Exception as err:
            raise BagError(path, _explain(err, path)) from None
    finally:
        reader.close()


def _file_connections(path: Path) -> list[Connection]:
    try:
        with Reader(path) as reader:
            return list(reader.connections)
    except Exception as err:
        raise BagError(path, _explain(err, path)) from None


def read_bag_raw(bag_dir: Path | str, topics: Collection[str] | None = None) -> Iterator[RawMessage]:
    """Every message (of `topics`, default all) of all files, in log-time order, still serialized."""
    bag_dir = Path(bag_dir)
    paths = _storage_paths(bag_dir, read_metadata(bag_dir))
    wanted = None if topics is None else set(topics)
    merged = heapq.merge(*(file_messages(p, wanted) for p in paths), key=lambda m: m[0])
    for t_ns, topic, msgtype, data in merged:
        yield RawMessage(topic, msgtype, t_ns, data)


def bag_typestore(bag_dir: Path | str) -> Typestore:
    """The twin's typestore, extended by the schemas of any type it does not know (foreign topics)."""
    bag_dir = Path(bag_dir)
    store = twin_typestore()
    extra: dict[str, Any] = {}
    for path in _storage_paths(bag_dir, read_metadata(bag_dir)):
        for conn in _file_connections(path):
            if conn.msgtype not in store.types and conn.msgtype not in extra and conn.msgdef.data:
                try:
                    extra.update(get_types_from_msg(conn.msgdef.data, conn.msgtype))
                except Exception as err:
                    raise BagError(path, f"schema of {conn.msgtype} unreadable: {one_line(err)}") from None
    if not extra:
        return store
    store = build_typestore()
    store.register(extra)
    return store


def read_bag(
    bag_dir: Path | str, topics: Collection[str] | None = None, store: Typestore | None = None
) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time in ns, rosbags message) of every message of `topics` (default all), in time order."""
    store = store if store is not None else bag_typestore(bag_dir)
    for raw in read_bag_raw(bag_dir, topics):
        try:
            msg = store.deserialize_cdr(raw.data, raw.msgtype)
        except Exception as err:
            what = f"cannot decode {raw.msgtype} on {raw.topic} at {raw.t_ns} ns: {one_line(err)}"
            raise BagError(Path(bag_dir), what) from None
        yield raw.topic, raw.t_ns, msg


def bag_info(bag_dir: Path | str) -> BagInfo:
    """Topics (type, count, QoS, hash), files, message count, times and size, from the files' summaries."""
    bag_dir = Path(bag_dir)
    meta = read_metadata(bag_dir)
    paths = _storage_paths(bag_dir, meta)
    counts: dict[str, int] = {}
    start, end = 2**63 - 1, 0
    found: dict[str, Connection] = {}
    for path in paths:
        try:
            with Reader(path) as reader:
                for conn in reader.connections:
                    counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
                    found.setdefault(conn.topic, conn)
                if reader.message_count:
                    start, end = min(start, reader.start_time), max(end, reader.end_time - 1)
        except Exception as err:
            raise BagError(path, _explain(err, path)) from None
    hashes = {t.name: t.type_hash for t in meta.topics}
    infos = []
    for name, conn in found.items():
        ext = conn.ext
        qos = tuple(ext.offered_qos_profiles) if isinstance(ext, ConnectionExtRosbag2) else ()
        infos.append(TopicInfo(name, conn.msgtype, counts[name], qos, hashes.get(name, conn.digest)))
    total = sum(counts.values())
    return BagInfo(
        path=bag_dir,
        topics=tuple(infos),
        files=tuple(p.name for p in paths),
        message_count=total,
        start_ns=start if total else 0,
        end_ns=end if total else 0,
        size_bytes=sum(p.stat().st_size for p in paths),
    )


# ---------------------------------------------------------------------------------------- whole-run blocks

B = TypeVar("B", LoadBlock, StateBlock, SensorBlock)


def concat_blocks(blocks: Sequence[B], where: Path | str = "blocks") -> B:
    """Blocks of one run -> one block; BagError on a gap, overlap or change of rate / channels."""
    if not blocks:
        raise BagError(where, "no blocks to concatenate")
    first = blocks[0]
    axis = 1 if isinstance(first, SensorBlock) else 0
    expected = first.first_index
    for b in blocks:
        if b.first_index != expected:
            raise BagError(where, f"blocks not contiguous: expected index {expected}, got {b.first_index}")
        for f in fields(b):
            value = getattr(b, f.name)
            if (
                f.name != "first_index"
                and not isinstance(value, np.ndarray)
                and value != getattr(first, f.name)
            ):
                raise BagError(where, f"{f.name} changes at sample {b.first_index}")
        expected += len(b)
    arrays: dict[str, Any] = {
        f.name: np.concatenate([getattr(b, f.name) for b in blocks], axis=axis)
        for f in fields(first)
        if isinstance(getattr(first, f.name), np.ndarray)
    }
    return replace(first, **arrays)


def longest_contiguous(blocks: Sequence[B]) -> tuple[list[B], int]:
    """The longest run of blocks without a gap in the sample index, and how many gaps the others have."""
    runs: list[list[B]] = []
    for block in blocks:
        if runs and block.first_index == runs[-1][-1].first_index + len(runs[-1][-1]):
            runs[-1].append(block)
        else:
            runs.append([block])
    best = max(runs, key=lambda run: sum(len(b) for b in run))
    return best, len(runs) - 1


def _read_blocks(bag_dir: Path | str, topic: str, convert: Any, longest: bool = False) -> Any:
    blocks = [convert(msg) for _, _, msg in read_bag(bag_dir, [topic])]
    blocks = [b for b in blocks if len(b)] or blocks  # the end-of-run marker carries no samples
    if not blocks:
        raise BagError(bag_dir, f"no messages on {topic}")
    if longest:
        blocks, _ = longest_contiguous(blocks)
    return concat_blocks(blocks, f"{bag_dir} {topic}")


def count_gaps(bag_dir: Path | str, topic: str, convert: Any) -> int:
    """How many gaps (lost blocks) a block topic of a bag has."""
    blocks = [b for b in (convert(msg) for _, _, msg in read_bag(bag_dir, [topic])) if len(b)]
    return longest_contiguous(blocks)[1] if blocks else 0


def read_load_blocks(bag_dir: Path | str, topic: str = twin_topics.CUTTING_LOAD) -> LoadBlock:
    """All CuttingLoad messages of a bag as one LoadBlock."""
    block: LoadBlock = _read_blocks(bag_dir, topic, load_block_from_msg)
    return block


def read_state_blocks(bag_dir: Path | str, topic: str = twin_topics.ROTOR_STATE) -> StateBlock:
    """All RotorState messages of a bag as one StateBlock."""
    block: StateBlock = _read_blocks(bag_dir, topic, state_block_from_msg)
    return block


def read_sensor_blocks(
    bag_dir: Path | str, topic: str = twin_topics.ACCELERATION, longest: bool = False
) -> SensorBlock:
    """All AccelerationBlock messages of a bag as one SensorBlock; BagError on a lost block, unless
    longest=True, which keeps the longest stretch without one (a best-effort recording of a paced run)."""
    block: SensorBlock = _read_blocks(bag_dir, topic, sensor_block_from_msg, longest)
    return block
