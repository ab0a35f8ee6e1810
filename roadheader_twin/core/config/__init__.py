"""Configuration: load, validate, override and resolve. The only package that knows YAML.

The schema is frozen dataclasses (schema.py): each field's metadata holds its unit, allowed range or choices
and MODEL.md tag. A run's configuration is `config/xtr260.yaml`, then a condition overlay
(`config/fp6.yaml`, `config/fp10.yaml`), then `--set KEY=VALUE` overrides (loading.py). Every value is
checked (validate.py, sensor_points.py, consistency.py): an unknown key, a wrong type or a value out of range
raises ConfigError with one line naming the file, the key, the value and what is allowed.
"""

from __future__ import annotations

from roadheader_twin.core.config.consistency import check_consistency, output_period
from roadheader_twin.core.config.loading import (
    condition_provenance,
    config_dir,
    config_from_file,
    config_from_text,
    load_config,
    parse_override,
    resolve_condition,
    updated,
)
from roadheader_twin.core.config.resolved_channels import SensorChannel, sensor_channels
from roadheader_twin.core.config.schema import (
    BASE_FILE,
    CONDITIONS,
    FAULT_BEARINGS,
    POINTS_SECTION,
    BearingConfig,
    BearingsConfig,
    BearingWearFault,
    BoomConfig,
    DriveConfig,
    FaultsConfig,
    HeadConfig,
    HfPathConfig,
    ImpactsConfig,
    IntegratorConfig,
    LoadConfig,
    LostPicksFault,
    RaceDefectFault,
    RotorConfig,
    SensorConfig,
    SensorPointConfig,
    ShellConfig,
    SplineWearFault,
    TwinConfig,
    UnbalanceFault,
    sensor_point_dict,
    spec,
)
from roadheader_twin.core.config.validate import SCHEMA, SECTIONS
from roadheader_twin.core.config.values import config_value, with_values
from roadheader_twin.core.config.yaml_text import MAX_YAML_BYTES, parse_config_text, yaml_load

__all__ = [
    "BASE_FILE", "CONDITIONS", "FAULT_BEARINGS", "MAX_YAML_BYTES", "POINTS_SECTION", "SCHEMA", "SECTIONS",
    "BearingConfig", "BearingWearFault", "BearingsConfig", "BoomConfig", "DriveConfig", "FaultsConfig", "HeadConfig",
    "HfPathConfig", "ImpactsConfig", "IntegratorConfig", "LoadConfig", "LostPicksFault", "RaceDefectFault",
    "RotorConfig",
    "SensorChannel", "SensorConfig", "SensorPointConfig", "ShellConfig", "SplineWearFault", "TwinConfig",
    "UnbalanceFault",
    "check_consistency", "condition_provenance", "config_dir", "config_from_file", "config_from_text",
    "config_value", "load_config",
    "output_period", "parse_config_text", "parse_override", "resolve_condition", "sensor_channels",
    "sensor_point_dict", "spec", "updated",
    "with_values", "yaml_load",
]
