"""Checking values against the schema: flatten YAML layers to dotted keys, check each leaf, build the dataclasses."""

from __future__ import annotations

import dataclasses
import math
import reprlib
import types
from collections.abc import Mapping
from typing import Any, Union, get_args, get_origin, get_type_hints

from roadheader_twin.core.config.schema import POINTS_SECTION, TwinConfig
from roadheader_twin.core.config.yaml_text import MAX_DEPTH, MAX_LEAVES
from roadheader_twin.errors import ConfigError

VALUE_REPR = reprlib.Repr()  # bounded, even for a value that aliases expand to billions of items
VALUE_REPR.maxlevel, VALUE_REPR.maxlist, VALUE_REPR.maxdict = 3, 4, 4
VALUE_REPR.maxstring = VALUE_REPR.maxother = 60


def flatten(data: Mapping[Any, Any], source: str, prefix: str = "", budget: list[int] | None = None
             ) -> dict[str, tuple[Any, str]]:
    """Dotted key -> (value, source) of every leaf; at most MAX_LEAVES leaves (aliases are expanded here)."""
    budget = [MAX_LEAVES] if budget is None else budget
    flat: dict[str, tuple[Any, str]] = {}
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        budget[0] -= 1
        if budget[0] < 0:
            raise ConfigError(f"{source}: more than {MAX_LEAVES} keys after expanding aliases")
        if isinstance(value, dict):
            if prefix.count(".") >= MAX_DEPTH:
                raise ConfigError(f"{source}: {dotted[:80]}...: nested deeper than {MAX_DEPTH} levels")
            flat.update(flatten(value, source, dotted + ".", budget))
        else:
            flat[dotted] = (value, source)
    return flat


def _schema(cls: type, prefix: str = "") -> dict[str, tuple[Any, dataclasses.Field[Any]]]:
    """Dotted key -> (annotated type, dataclass field) for every leaf of the schema."""
    leaves: dict[str, tuple[Any, dataclasses.Field[Any]]] = {}
    hints = get_type_hints(cls)
    for fld in dataclasses.fields(cls):
        kind = hints[fld.name]
        if fld.name == POINTS_SECTION:
            continue  # free-form, read by sensor_points_from
        if dataclasses.is_dataclass(kind):
            leaves.update(_schema(kind, f"{prefix}{fld.name}."))  # type: ignore[arg-type]
        else:
            leaves[f"{prefix}{fld.name}"] = (kind, fld)
    return leaves


SCHEMA = _schema(TwinConfig)
SECTIONS = {key.rsplit(".", 1)[0] for key in SCHEMA if "." in key}


def _describe_range(meta: Mapping[str, Any]) -> str:
    if meta["choices"]:
        return "one of " + ", ".join(meta["choices"])
    lo, hi = meta["lo"], meta["hi"]
    left = "(" if meta["lo_open"] else "["
    lo_text = "-inf" if lo is None else f"{lo:g}"
    hi_text = "inf" if hi is None else f"{hi:g}"
    unit = "" if meta["unit"] == "-" else f" {meta['unit']}"
    return f"{left}{lo_text}, {hi_text}]{unit}"


def check_value(key: str, value: Any, source: str) -> Any:
    kind, fld = SCHEMA[key]
    meta = fld.metadata
    where = f"{source}: {key} = {VALUE_REPR.repr(value)}"
    optional = get_origin(kind) in (Union, types.UnionType) and type(None) in get_args(kind)
    base = next(a for a in get_args(kind) if a is not type(None)) if optional else kind
    if optional and (value is None or value == "auto"):
        return None
    if get_origin(kind) is tuple:
        return _check_int_tuple(key, value, source)
    if base is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false")
        return value
    if base is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected text, {_describe_range(meta)}")
        if meta["choices"] and value not in meta["choices"]:
            raise ConfigError(f"{where}: expected {_describe_range(meta)}")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        auto = " or auto" if optional else ""
        raise ConfigError(f"{where}: expected a number{auto} in {_describe_range(meta)}")
    if base is int:
        if isinstance(value, float) and not value.is_integer():
            raise ConfigError(f"{where}: expected a whole number in {_describe_range(meta)}")
        value = int(value)
    else:
        value = float(value)
    _check_range(value, meta, where)
    return value


def _check_range(value: float, meta: Mapping[str, Any], where: str) -> None:
    """ConfigError `where: out of range` unless value lies in the field's range."""
    lo, hi = meta["lo"], meta["hi"]
    bad = not math.isfinite(value)
    bad = bad or (lo is not None and (value <= lo if meta["lo_open"] else value < lo))
    bad = bad or (hi is not None and value > hi)
    if bad:
        raise ConfigError(f"{where}: out of range, allowed {_describe_range(meta)}")


def _check_int_tuple(key: str, value: Any, source: str) -> tuple[int, ...]:
    """A list of whole numbers in the field's range (a single number is a list of one)."""
    items = value if isinstance(value, list | tuple) else [value]
    meta = SCHEMA[key][1].metadata
    checked = []
    for item in items:
        if isinstance(item, bool) or not isinstance(item, int | float) or not float(item).is_integer():
            raise ConfigError(f"{source}: {key} = {VALUE_REPR.repr(value)}: expected a list of whole numbers")
        _check_range(float(item), meta, f"{source}: {key} = {VALUE_REPR.repr(value)}: pick {item}")
        checked.append(int(item))
    return tuple(checked)


def build(cls: type, values: Mapping[str, Any], prefix: str = "") -> Any:
    hints = get_type_hints(cls)
    kwargs = {}
    for fld in dataclasses.fields(cls):
        kind = hints[fld.name]
        if dataclasses.is_dataclass(kind):
            kwargs[fld.name] = build(kind, values, f"{prefix}{fld.name}.")  # type: ignore[arg-type]
        else:
            kwargs[fld.name] = values[f"{prefix}{fld.name}"]
    return cls(**kwargs)
