"""DIR/calibrated.yaml: a condition overlay on config/xtr260.yaml, accepted as `--condition DIR/calibrated.yaml`.

It holds every value that differs from the base file: the condition's own overlay (fp6.yaml), the --set
overrides of the calibration, and the fitted values (each with its 95 % interval in a comment). The
calibration's pinned accelerated step is not written: the overlay runs with the step its user configured.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from roadheader_twin.calibrate.uncertainty import ParameterEstimate
from roadheader_twin.core.config import config_value, load_config, with_values
from roadheader_twin.errors import PathError
from roadheader_twin.sweep.design import format_value

FILE = "calibrated.yaml"


def _flat(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(_flat(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def overlay_values(condition: str, overrides: Sequence[str], fitted: Mapping[str, float]) -> dict[str, Any]:
    """Dotted key -> value of everything the calibrated condition changes against the base file."""
    base = _flat(load_config("base").to_dict())
    calibrated = with_values(load_config(condition, list(overrides)), dict(fitted))
    values = _flat(calibrated.to_dict())
    return {k: v for k, v in values.items() if k == "condition" or v != base.get(k) or k in fitted}


def _text(value: Any) -> str:
    return "auto" if value == "auto" else format_value(value)


def _nest(values: Mapping[str, Any]) -> dict[str, Any]:
    tree: dict[str, Any] = {}
    for key in sorted(values):
        node = tree
        *path, leaf = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[leaf] = values[key]
    return tree


def _emit(tree: Mapping[str, Any], comments: Mapping[str, str], prefix: str = "", depth: int = 0) -> list[str]:
    lines = []
    for name, value in tree.items():
        key = f"{prefix}{name}"
        if isinstance(value, dict):
            lines.append(f"{'  ' * depth}{name}:")
            lines += _emit(value, comments, key + ".", depth + 1)
        else:
            lines.append(f"{'  ' * depth}{name}: {_text(value)}{comments.get(key, '')}")
    return lines


def write_overlay(out_dir: Path, condition: str, overrides: Sequence[str], found: Sequence[ParameterEstimate],
                  header: Sequence[str]) -> Path:
    """Write DIR/calibrated.yaml and read it back through the configuration loader (it must load)."""
    fitted = {e.key: e.value for e in found}
    values = overlay_values(condition, overrides, fitted)
    notes = {e.key: e for e in found}
    stamp = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    lines = [f"# {line}" for line in header] + [f"# written {stamp}; use as --condition {FILE}", ""]
    lines.append(f"condition: {_text(values.pop('condition'))}")
    comments = {}
    for key, e in notes.items():
        se = f" +- {e.std_error:.3g}" if math.isfinite(e.std_error) else ""
        verdict = "identifiable" if e.identifiable else "NOT identifiable"
        comments[key] = f"  # fitted{se}, 95 % [{e.ci95[0]:.4g}, {e.ci95[1]:.4g}], {verdict}"
    lines += _emit(_nest(values), comments)
    path = out_dir / FILE
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    loaded = load_config(str(path))
    for key, value in fitted.items():
        got = config_value(loaded, key)
        if got is None or not math.isclose(float(got), value, rel_tol=1e-12):
            raise PathError(path, f"reads back {key} = {got!r}, expected {value!r}")
    return path
