"""Small helpers for tests that talk over a real DDS graph (rclpy + rmw_fastrtps_cpp from the venv).

Each test process gets a private ROS domain on this host only (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so
concurrent runs (other pytest processes, pytest-xdist workers) and any other ROS graph on the machine do not
see each other: the domain is claimed with an exclusive lock file (private_domain_id), not guessed from the
pid. Node processes are started in their own process group and stopped by group, so nothing outlives a test.

Import as `import dds_helpers` from test files in this directory (pytest puts test/ros on sys.path).
"""

from __future__ import annotations

import array
import fcntl
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

REPO = Path(__file__).resolve().parents[2]
BUILD_INTERFACES = REPO / "tools" / "build_interfaces.sh"
DOMAIN_ID_ENV = "ROADHEADER_TEST_DOMAIN_ID"
# Reset in every child: an inherited value would widen or redirect discovery.
_CLEARED = ("ROS_LOCALHOST_ONLY", "ROS_STATIC_PEERS", "ROS_DISCOVERY_SERVER", "FASTDDS_DEFAULT_PROFILES_FILE")


DOMAIN_IDS = range(1, 102)  # the ids that are safe on Linux (higher ones map to ports in the ephemeral range)
DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / "roadheader_twin_test_domains"
_claimed: dict[str, tuple[int, int]] = {}  # purpose -> (domain id, the open lock file's descriptor)


def private_domain_id(purpose: str = "") -> int:
    """A ROS domain for this test process: $ROADHEADER_TEST_DOMAIN_ID, else one no other live process holds.

    The id is claimed once per process and `purpose` with an exclusive flock on DOMAIN_LOCK_DIR/<id>.lock,
    held until the process exits (the kernel drops it even on SIGKILL), so two concurrent pytest processes
    or xdist workers never share a domain (the old `1 + pid % 101` collided for pids 101 apart, and a test's
    "other" domain `1 + (own + k) % 101` could be another process's own). A separate `purpose` (e.g. a
    module's live dashboard that should not see the test's own graph) gets a domain of its own. The search
    starts at the pid's slot, so concurrent processes rarely contend. 0, the default domain, is left to
    interactive use. With the override every purpose shares the one given domain.
    """
    override = os.environ.get(DOMAIN_ID_ENV)
    if override:
        return int(override)
    if purpose not in _claimed:
        _claimed[purpose] = claim_domain(os.getpid() + len(_claimed))
    return _claimed[purpose][0]


def claim_domain(start: int) -> tuple[int, int]:
    """(domain id, lock descriptor): the first id of DOMAIN_IDS from slot `start` whose lock is free."""
    DOMAIN_LOCK_DIR.mkdir(mode=0o777, exist_ok=True)
    for offset in range(len(DOMAIN_IDS)):
        domain = DOMAIN_IDS[(start + offset) % len(DOMAIN_IDS)]
        descriptor = os.open(DOMAIN_LOCK_DIR / f"{domain}.lock", os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(descriptor)
            continue
        return domain, descriptor
    raise RuntimeError(f"every test ROS domain {DOMAIN_IDS.start}..{DOMAIN_IDS.stop - 1} is held by a live "
                       f"process (locks in {DOMAIN_LOCK_DIR})")


def dds_overrides(domain_id: int) -> dict[str, str]:
    """The environment variables that put a process on `domain_id`, discovering on localhost only."""
    return {
        "ROS_DOMAIN_ID": str(domain_id),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "AMENT_PREFIX_PATH": sys.prefix,
        "PYTHONUNBUFFERED": "1",
    }


def dds_env(domain_id: int, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """A full environment for a node process on `domain_id` (`base` defaults to os.environ)."""
    env = {k: v for k, v in (os.environ if base is None else base).items() if k not in _CLEARED}
    env.update(dds_overrides(domain_id))
    return env


@contextmanager
def environ_set(overrides: Mapping[str, str]) -> Iterator[None]:
    """Set variables in this process (for an in-test rclpy.init) and restore them afterwards."""
    saved = {k: os.environ.get(k) for k in (*overrides, *_CLEARED)}
    try:
        for key in _CLEARED:
            os.environ.pop(key, None)
        os.environ.update(overrides)
        yield
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def ensure_interfaces_built(timeout: float = 600.0) -> None:
    """Run tools/build_interfaces.sh (a ~10 ms no-op when roadheader_twin_msgs is up to date)."""
    result = subprocess.run(
        [str(BUILD_INTERFACES)], capture_output=True, text=True, timeout=timeout, check=False
    )
    if result.returncode != 0:
        raise RuntimeError(f"{BUILD_INTERFACES} failed:\n{result.stdout}{result.stderr}")


def wait_until(condition: Callable[[], bool], timeout: float, what: str, poll: float = 0.05) -> None:
    """Poll `condition` until it is true; raise TimeoutError naming `what` after `timeout` s."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f"timed out after {timeout:.1f} s waiting for {what}")
        time.sleep(poll)


def message_to_plain(value: Any) -> Any:
    """A ROS message as nested dicts/lists of Python scalars, for == comparison and readable diffs."""
    if hasattr(value, "get_fields_and_field_types"):
        return {name: message_to_plain(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if isinstance(value, array.array):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [message_to_plain(item) for item in value]
    if hasattr(value, "tolist"):  # numpy arrays (fixed-size array fields)
        return value.tolist()
    return value


def reliable_qos(depth: int = 10) -> QoSProfile:
    """Reliable, volatile, keep-last QoS: what both ends of the block topics use."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def wait_for_subscribers(publisher: Publisher[Any], timeout: float = 20.0, count: int = 1) -> None:
    """Block until `publisher` has matched `count` subscriptions (DDS discovery runs on its own threads)."""
    wait_until(
        lambda: publisher.get_subscription_count() >= count,
        timeout,
        f"{count} subscriber(s) on {publisher.topic_name}",
    )


def wait_for_publishers(node: Node, topic: str, timeout: float = 20.0, count: int = 1) -> None:
    """Block until the graph seen by `node` has `count` publishers on `topic`."""
    wait_until(lambda: node.count_publishers(topic) >= count, timeout, f"{count} publisher(s) on {topic}")


def publishers_info(node: Node, topic: str, node_name: str, timeout: float = 10.0) -> list[Any]:
    """The TopicEndpointInfo of the publishers on `topic`, once the one of node `node_name` is among them.

    A remote endpoint can be discovered before its participant's node list (ros_discovery_info) arrives;
    meanwhile its node_name reads "_NODE_NAME_UNKNOWN_". This waits that gap out.
    """
    infos: list[Any] = []

    def named() -> bool:
        infos[:] = node.get_publishers_info_by_topic(topic)
        return any(info.node_name == node_name for info in infos)

    wait_until(named, timeout, f"publisher node {node_name} on {topic} in the graph")
    return infos


def spawn_node_process(
    args: Sequence[str], env: Mapping[str, str], cwd: Path = REPO
) -> subprocess.Popen[str]:
    """Start `args` (e.g. [sys.executable, script, ...]) in a new process group, stdout+stderr piped."""
    return subprocess.Popen(
        list(args),
        env=dict(env),
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )


def stop_process_group(proc: subprocess.Popen[str], timeout: float = 5.0) -> str:
    """Stop the process group of `proc`: SIGINT, then SIGTERM, then SIGKILL. Returns its output."""
    output = ""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        with suppress(ProcessLookupError):  # the whole group is gone already
            os.killpg(proc.pid, sig)
        try:
            output, _ = proc.communicate(timeout=timeout)
            break
        except subprocess.TimeoutExpired:
            continue
    with suppress(ProcessLookupError):  # the leader may be gone while children of it linger in the group
        os.killpg(proc.pid, signal.SIGKILL)
    return output or ""
