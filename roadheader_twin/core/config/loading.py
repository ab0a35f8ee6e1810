"""Resolving a run's configuration: the base file, a condition overlay, stored mappings, then --set overrides."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from roadheader_twin.core.config.consistency import check_consistency
from roadheader_twin.core.config.provenance import read_provenance, without_provenance
from roadheader_twin.core.config.schema import (
    BASE_FILE,
    CONDITIONS,
    OPTIONAL_DEFAULTS,
    POINTS_SECTION,
    SCENARIO_SECTION,
    TwinConfig,
)
from roadheader_twin.core.config.sensor_points import sensor_points_from
from roadheader_twin.core.config.validate import SCHEMA, SECTIONS, build, check_value, flatten
from roadheader_twin.core.config.values import with_values
from roadheader_twin.core.config.yaml_text import parse_config_text, read_yaml, yaml_load
from roadheader_twin.errors import ConfigError


def config_dir() -> Path:
    """Where the shipped YAML files are: $ROADHEADER_TWIN_CONFIG_DIR, the source tree, or share/."""
    env = os.environ.get("ROADHEADER_TWIN_CONFIG_DIR")
    candidates = [Path(env)] if env else []
    candidates.append(Path(__file__).resolve().parents[3] / "config")
    prefixes = [sys.prefix, *os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)]
    candidates += [Path(p) / "share" / "roadheader_twin" / "config" for p in prefixes if p]
    for candidate in candidates:
        if (candidate / BASE_FILE).is_file():
            return candidate
    raise ConfigError(f"{BASE_FILE}: not found in any of {', '.join(str(c) for c in candidates)}")



def parse_override(text: str) -> tuple[str, Any]:
    """`KEY=VALUE` of --set; VALUE is read as YAML (0.4 -> float, fp6 -> text)."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE, e.g. load.V_Z=0.4")
    try:
        value = yaml_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key.strip(), value


def resolve_condition(condition: str) -> list[Path]:
    """The files of a run: the base file, then the condition's overlay (a name or a YAML path)."""
    directory = config_dir()
    files = [directory / BASE_FILE]
    if condition in CONDITIONS:
        files.append(directory / f"{condition}.yaml")
    elif condition.endswith((".yaml", ".yml")):
        files.append(Path(condition))
    elif condition not in ("", "base"):
        raise ConfigError(
            f"--condition {condition!r}: expected one of {', '.join(CONDITIONS)} or a YAML file"
        )
    return files


def condition_provenance(config: TwinConfig) -> dict[str, Any] | None:
    """For a run of a shipped condition whose file has a provenance block (config/fp6_paper.yaml): that block
    plus `file` and `differs_from_file` (the dotted keys whose run value differs from the file's, e.g. a --set
    on top of it; empty for the condition as shipped). None for any other run (provenance.py)."""
    if config.condition not in CONDITIONS:
        return None
    path = resolve_condition(config.condition)[-1]
    block = read_provenance(path)
    if block is None:
        return None
    shipped, ran = _dotted(load_config(config.condition).to_dict()), _dotted(config.to_dict())
    differs = sorted(k for k in set(shipped) | set(ran) if shipped.get(k) != ran.get(k))
    return {**block, "file": f"config/{path.name}", "differs_from_file": differs}


def _dotted(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, Mapping):
            out.update(_dotted(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def load_config(
    condition: str = "fp6",
    overrides: Iterable[str] = (),
    files: Iterable[Path] | None = None,
    mappings: Iterable[tuple[Mapping[str, Any], str]] = (),
) -> TwinConfig:
    """Resolve a run's configuration, validated: the base file and the condition's overlay (or `files`), then
    each (mapping, source name) of `mappings` (e.g. a bag's stored configuration), then `--set` overrides."""
    layers: list[dict[str, tuple[Any, str]]] = []
    for path in files if files is not None else resolve_condition(condition):
        layers.append(flatten(without_provenance(read_yaml(path), str(path)), str(path)))
    for data, source in mappings:
        layers.append(flatten(data, source))
    override_layer: dict[str, tuple[Any, str]] = {}
    for text in overrides:
        key, value = parse_override(text)
        override_layer[key] = (value, f"--set {text}")
    layers.append(override_layer)

    merged: dict[str, tuple[Any, str]] = {}
    points: dict[str, tuple[Any, str]] = {}
    for layer in layers:
        for key, (value, source) in layer.items():
            if key == SCENARIO_SECTION or key.startswith(SCENARIO_SECTION + "."):
                continue  # a condition's scenario: not a configuration value (model.scenario reads it)
            if key.startswith(POINTS_SECTION + "."):
                points[key] = (value, source)
                continue
            if key not in SCHEMA:
                raise _unknown_key(key, source)
            merged[key] = (value, source)
    values: dict[str, Any] = {}
    for key in SCHEMA:
        if key not in merged:
            if key in OPTIONAL_DEFAULTS:
                values[key] = OPTIONAL_DEFAULTS[key]
                continue
            raise ConfigError(f"configuration: required key {key} is missing (set it in {BASE_FILE})")
        values[key] = check_value(key, *merged[key])
    values[POINTS_SECTION] = sensor_points_from(points)
    config: TwinConfig = build(TwinConfig, values)
    check_consistency(config)
    return config


def _unknown_key(key: str, source: str) -> ConfigError:
    """The one-line error of a key that is not a configuration value (a section, a typo)."""
    section = key.rsplit(".", 1)[0] if "." in key else ""
    if key in SECTIONS:
        return ConfigError(f"{source}: {key} is a section, not a value")
    hint = [k for k in SCHEMA if k.startswith(section + ".")] if section in SECTIONS else []
    known = ", ".join(k.rsplit(".", 1)[1] for k in hint) if hint else ", ".join(sorted(SECTIONS))
    return ConfigError(f"{source}: unknown key {key!r} (known here: {known})")


def updated(config: TwinConfig, overrides: Iterable[str]) -> TwinConfig:
    """`config` with `--set KEY=VALUE` overrides, validated as load_config validates them (each value by
    check_value, then check_consistency) and applied directly (dataclasses.replace): no round trip through a
    dict and the YAML files. The result equals load_config(its condition, [..., *overrides]) field for field.
    A sensor_points.* key is refused here (points change only through load_config); ConfigError, one line."""
    values: dict[str, Any] = {}
    for text in overrides:
        key, value = parse_override(text)
        source = f"--set {text}"
        if key.startswith(POINTS_SECTION + "."):
            raise ConfigError(f"{source}: sensor points cannot change here (only in the configuration's files)")
        if key not in SCHEMA:
            raise _unknown_key(key, source)
        values[key] = check_value(key, value, source)
    if not values:
        return config
    changed = with_values(config, values)
    check_consistency(changed)
    return changed


def config_from_text(text: str, source: str) -> TwinConfig:
    """A run's resolved configuration stored as YAML text (config.yaml, a bag's custom_data), laid over the
    base file so that keys added to the schema since the run get their defaults. Errors name `source`."""
    return load_config(files=[config_dir() / BASE_FILE], mappings=[(parse_config_text(text, source), source)])


def config_from_file(path: Path) -> TwinConfig:
    """config_from_text of a file (a simulate folder's config.yaml)."""
    return load_config(files=[config_dir() / BASE_FILE, path])
