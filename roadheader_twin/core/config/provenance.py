"""How a condition file was made: its top-level `provenance:` mapping (config/fp6_paper.yaml).

A condition overlay may carry a `provenance:` mapping — the command that made its values, the commit, the
objective, the tolerance its values were checked against and the caveat (docs/calibration.md). It is no model
value: the loader drops it (`without_provenance`), so a condition with provenance loads exactly as one
without. `config.loading.condition_provenance(config)` finds it again for a run whose `condition` names a
shipped condition (config/<name>.yaml) and says which of the run's values differ from the file's (a `--set`
on top of it): `compare` puts it into stats.json and the report, so a report says which condition ran and
how it was made.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from roadheader_twin.core.config.yaml_text import read_yaml
from roadheader_twin.errors import ConfigError

PROVENANCE_KEY = "provenance"


def without_provenance(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """`data` without its top-level provenance mapping (ConfigError naming `source` if it is not a mapping)."""
    block = data.get(PROVENANCE_KEY)
    if block is not None and not isinstance(block, Mapping):
        raise ConfigError(f"{source}: {PROVENANCE_KEY} must be a mapping (how the condition was made), "
                          f"not {type(block).__name__}")
    return {k: v for k, v in data.items() if k != PROVENANCE_KEY}


def read_provenance(path: Path) -> dict[str, Any] | None:
    """The provenance mapping of a condition file, or None when it has none."""
    block = read_yaml(path).get(PROVENANCE_KEY)
    if block is None:
        return None
    if not isinstance(block, Mapping):
        raise ConfigError(f"{path}: {PROVENANCE_KEY} must be a mapping, not {type(block).__name__}")
    return dict(block)
