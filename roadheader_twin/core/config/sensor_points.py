"""The free-form sensor_points section (S-P1): dotted keys sensor_points.<point>.<axis>.<term> -> points."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from roadheader_twin.core.config.schema import (
    POINT_BODIES,
    POINT_DIRECTIONS,
    POINT_DOF_NAMES,
    POINT_WEIGHT_RANGE,
    POINTS_SECTION,
    SensorPointConfig,
)
from roadheader_twin.core.config.validate import VALUE_REPR
from roadheader_twin.errors import ConfigError

NAME_PART = re.compile(r"[A-Za-z][A-Za-z0-9_]*")  # a point's and an axis's name: a ROS field and topic name part
MAX_POINTS = 64  # channels: the 10 shipped ones and room for a measurement campaign's own
MAX_NAME = 64  # characters of <point>.<axis>: channel names travel in every message, file and plot label


def _check_name(name: str, point: str, axis: str, source: str) -> None:
    """<point>.<axis> names the channel everywhere (bags, UFF records, ROS topics): letters, digits and _."""
    bad = next((part for part in (point, axis) if not NAME_PART.fullmatch(part)), None)
    if bad is not None:
        raise ConfigError(f"{source}: {POINTS_SECTION}.{VALUE_REPR.repr(name)}: {VALUE_REPR.repr(bad)} is not a "
                          "name (a letter, then letters, digits or _; e.g. sensor_points.arm_mid.ay)")
    if len(name) > MAX_NAME:
        raise ConfigError(f"{source}: {POINTS_SECTION}.{name[:24]}...: the channel name has {len(name)} "
                          f"characters, at most {MAX_NAME}")


def sensor_points_from(merged: Mapping[str, tuple[Any, str]]) -> tuple[SensorPointConfig, ...]:
    """The sensor_points.* keys of the merged layers as points, in the order they first appear (S-P1)."""
    fields: dict[str, dict[str, tuple[Any, str]]] = {}
    for key, (value, source) in merged.items():
        name, _, term = key[len(POINTS_SECTION) + 1 :].rpartition(".")
        point, _, axis = name.rpartition(".")
        if not point or not axis:
            raise ConfigError(f"{source}: {key}: expected {POINTS_SECTION}.<point>.<axis>.<term>, e.g. "
                              f"{POINTS_SECTION}.head.ax.xh: 1.0")
        _check_name(name, point, axis, source)
        fields.setdefault(name, {})[term] = (value, source)
    if len(fields) > MAX_POINTS:
        raise ConfigError(f"{POINTS_SECTION}: {len(fields)} points, at most {MAX_POINTS} (each is a channel of every "
                          "message, record and plot)")
    return tuple(_sensor_point(name, terms) for name, terms in fields.items())


def _sensor_point(name: str, items: Mapping[str, tuple[Any, str]]) -> SensorPointConfig:
    terms: list[tuple[str, float]] = []
    body, offset, direction = "", 0.0, ""
    for term, (value, source) in items.items():
        where = f"{source}: {POINTS_SECTION}.{name}.{term} = {VALUE_REPR.repr(value)}"
        if term == "body":
            if value not in POINT_BODIES:
                raise ConfigError(f"{where}: expected one of {', '.join(POINT_BODIES)}")
            body = str(value)
        elif term == "direction":
            if value not in POINT_DIRECTIONS:
                raise ConfigError(f"{where}: expected one of {', '.join(POINT_DIRECTIONS)}")
            direction = str(value)
        elif term in ("offset", *POINT_DOF_NAMES):
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ConfigError(f"{where}: expected a number")
            if term == "offset":
                if not 0.0 <= value <= 100.0:
                    raise ConfigError(f"{where}: out of range, allowed [0, 100] m")
                offset = float(value)
            elif abs(value) > POINT_WEIGHT_RANGE:
                raise ConfigError(f"{where}: out of range, allowed [-{POINT_WEIGHT_RANGE:g}, {POINT_WEIGHT_RANGE:g}]")
            elif value != 0.0:
                terms.append((term, float(value)))
        else:
            raise ConfigError(f"{where}: unknown term {term!r} (known: {', '.join(POINT_DOF_NAMES)}, body, "
                              "offset, direction)")
    source = next(iter(items.values()))[1]
    if bool(terms) == bool(body):
        raise ConfigError(f"{source}: {POINTS_SECTION}.{name}: give either DOF weights or a body with an offset")
    return SensorPointConfig(name, tuple(terms), body, offset, direction)
