"""Reading and replacing values of a resolved configuration by dotted key (sweeps, calibration overlays)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from roadheader_twin.core.config.schema import TwinConfig


def config_value(config: TwinConfig, key: str) -> Any:
    """The value of dotted `key` in a resolved configuration."""
    value: Any = config
    for part in key.split("."):
        value = getattr(value, part)
    return value


def with_values(config: TwinConfig, values: Mapping[str, Any]) -> TwinConfig:
    """`config` with dotted keys replaced by already validated values (nested dataclasses.replace)."""

    def replace(node: Any, path: list[str], value: Any) -> Any:
        if len(path) == 1:
            return dataclasses.replace(node, **{path[0]: value})
        return dataclasses.replace(node, **{path[0]: replace(getattr(node, path[0]), path[1:], value)})

    for key, value in values.items():
        config = replace(config, key.split("."), value)
    return config
