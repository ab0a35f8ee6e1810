"""OperatingPoint messages (requests on `operating_point`, events on `operating_point/applied`, docs/sync.md)
as field values and back; no ROS import (rclpy objects and rosbags messages read alike)."""

from __future__ import annotations

import math
from typing import Any

from roadheader_twin.core.model.operating import OperatingPoint
from roadheader_twin.core.model.schedule import Change, OperatingRequest
from roadheader_twin.io.wire.messages import header_fields

Fields = dict[str, Any]


def request_fields(request: OperatingRequest, stamp_ns: int = 0) -> Fields:
    """OperatingPoint fields of a request (NaN: keep)."""
    return {
        "header": header_fields(stamp_ns, ""),
        "request_id": int(request.request_id),
        "speed_rpm": float(request.speed_rpm),
        "swing_m_per_min": float(request.swing_m_per_min),
        "rock_f": float(request.rock_f),
        "ramp_s": float(request.ramp_s),
        "source": request.source,
        "accepted": False,
        "reason": "",
        "first_load_index": 0,
    }


def request_from_msg(msg: Any) -> OperatingRequest:
    """An OperatingPoint request message -> OperatingRequest."""
    return OperatingRequest(
        float(msg.speed_rpm), float(msg.swing_m_per_min), float(msg.rock_f), float(msg.ramp_s),
        str(msg.source) or "topic", int(msg.request_id),
    )


def event_fields(
    first_index: int, period: float, point: OperatingPoint, ramp_s: float, source: str, request_id: int,
    reason: str | None,
) -> Fields:
    """OperatingPoint fields of an event: stamped at the sim time of load sample first_index; the point in
    force (the target when accepted), accepted unless a reason is given."""
    return {
        "header": header_fields(round(first_index * period * 1e9), ""),
        "request_id": int(request_id),
        "speed_rpm": point.speed_rpm,
        "swing_m_per_min": point.swing_m_per_min,
        "rock_f": point.rock_f,
        "ramp_s": float(ramp_s),
        "source": source,
        "accepted": reason is None,
        "reason": reason or "",
        "first_load_index": int(first_index),
    }


def change_event_fields(change: Change, period: float) -> Fields:
    """The event of an accepted change (ramp_s exactly ramp_samples load steps)."""
    return event_fields(change.first_index, period, change.target, change.ramp_samples * period, change.source,
                        change.request_id, None)


def event_from_msg(msg: Any) -> tuple[int, OperatingPoint, float, str, int, bool]:
    """(first load index, point, ramp_s, source, request id, accepted) of an event message."""
    point = OperatingPoint(float(msg.speed_rpm), float(msg.swing_m_per_min), float(msg.rock_f))
    ramp = float(msg.ramp_s)
    return (int(msg.first_load_index), point, 0.0 if math.isnan(ramp) else ramp, str(msg.source),
            int(msg.request_id), bool(msg.accepted))


LIVE_MARK = ";op="  # CuttingLoad header.frame_id suffix: the number of live changes the block was made with


def frame_with_changes(frame_id: str, live_changes: int) -> str:
    """A CuttingLoad frame id carrying the count of live operating-point changes so far (none: unchanged)."""
    return frame_id if live_changes == 0 else f"{frame_id}{LIVE_MARK}{live_changes}"


def live_changes_of(frame_id: str) -> int:
    """The count of live changes a CuttingLoad was made with (0 for a frame id without the mark)."""
    _, mark, count = frame_id.partition(LIVE_MARK)
    return int(count) if mark and count.isdigit() else 0
