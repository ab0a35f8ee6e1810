"""The closed loop for tests and benchmarks (tests only): a paced twin (`up --follow`), the OPC UA bridge to a
real asyncua controller, and a listener hearing the requests, the applied events and the load blocks.

`block_at(listener, t)` is the first load index of the block being published at monotonic time t (the block
in which something arrived), from the sim-time stamps of the load generator's wrench mirror (50 Hz, small
messages published with each block; the 135 kB CuttingLoad blocks themselves reach a Python listener
late); `applied_for(listener, request_id)` waits for the event of one request.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from opcua_controller import node_id
from roadheader_twin_msgs.msg import OperatingPoint
from ros_listener import Listener, dds_helpers
from std_msgs.msg import String

from roadheader_twin import topics
from roadheader_twin.ros import handshake, qos

CLI = [sys.executable, "-m", "roadheader_twin.cli"]
HANDSHAKE = f"{topics.NAMESPACE}/{topics.HANDSHAKE}"  # the twin's handshake topic, resolved
BLOCK_SAMPLES = 400  # load samples per CuttingLoad block (0.1 s at dt_L = 0.25 ms, A-N2)
DT_L = 0.25e-3  # s, load time step (A-N2)
BRIDGE_NODES = [f"head_speed_rpm={node_id('HeadSpeed')}", f"motor_power_kw={node_id('MotorPower')}:W"]


def loop_listener(domain: int) -> Listener:
    """A listener on the loop's topics: requests, applied events (transient local: the load generator's
    history, so none is missed however late this matches), the load mirror, diagnostics, the handshake."""
    return Listener(domain, {topics.OPERATING_POINT: OperatingPoint, topics.OPERATING_POINT_APPLIED: OperatingPoint,
                             topics.CUTTING_LOAD_WRENCH: WrenchStamped, topics.DIAGNOSTICS: DiagnosticArray,
                             HANDSHAKE: String},
                    name="loop_listener", best_effort=(topics.CUTTING_LOAD_WRENCH,),
                    profiles={topics.OPERATING_POINT_APPLIED: qos.latched_events(), HANDSHAKE: handshake.QOS})


def wait_until_requests_are_heard(listener: Listener, timeout: float) -> None:
    """Until the load generator has confirmed (ros/handshake.py) that its reader matches every writer on
    operating_point - the follower's - and this listener's reader matches one too: from then on no request
    of the follower is lost to either."""
    reader = f"{topics.NAMESPACE}/load_generator"

    def confirms(msg: String) -> bool:
        data = json.loads(msg.data)
        return data["reader"] == reader and data["topic"] == topics.OPERATING_POINT and len(data["writers"]) >= 1

    listener.wait(HANDSHAKE, confirms, timeout)
    dds_helpers.wait_until(lambda: listener.publishers(topics.OPERATING_POINT) >= 1, timeout,
                           "the listener matching the follower's request writer")


def load_index(msg: WrenchStamped) -> int:
    """The load sample index of a wrench mirror sample (its sim-time stamp / dt_L)."""
    return round((msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec) / DT_L)


def start_twin(domain: int, log_dir: Path, *extra: str) -> subprocess.Popen[str]:
    """`up --follow --duration inf` (paced), its output to up.log beside log_dir (a pipe could fill over a long
    run; `up` clears its log dir)."""
    log_dir.parent.mkdir(parents=True, exist_ok=True)
    with (log_dir.parent / "up.log").open("w") as log:
        return subprocess.Popen(
            [*CLI, "up", "--follow", "--duration", "inf", "--log-dir", str(log_dir), *extra],
            env=dds_helpers.dds_env(domain), cwd=log_dir.parent, stdin=subprocess.DEVNULL, stdout=log,
            stderr=subprocess.STDOUT, text=True, start_new_session=True,
        )


def start_bridge(domain: int, endpoint: str) -> subprocess.Popen[str]:
    """`roadheader-twin telemetry opcua` reading the head speed and the motor power from the controller."""
    nodes = [word for item in BRIDGE_NODES for word in ("--node", item)]
    return dds_helpers.spawn_node_process([*CLI, "telemetry", "opcua", "--endpoint", endpoint, *nodes],
                                          dds_helpers.dds_env(domain))


def block_at(listener: Listener, t: float) -> int:
    """First load index of the block of the last wrench mirror sample heard at or before monotonic time t."""
    heard = [load_index(m) for arrived, m in listener.messages(topics.CUTTING_LOAD_WRENCH) if arrived <= t]
    assert heard, "no load block heard before the request"
    return heard[-1] // BLOCK_SAMPLES * BLOCK_SAMPLES


def applied_for(listener: Listener, request_id: int, timeout: float, after: float = 0.0) -> tuple[float, Any]:
    """(arrival, event) of the applied event of one request."""
    return listener.wait(topics.OPERATING_POINT_APPLIED, lambda m: m.request_id == request_id, timeout, after)
