"""Scenarios: a timed sequence of operating points with ramps, as YAML (docs/sync.md, S-O6). No ROS here.

A scenario is a list of steps, in a file of its own (the list, or a mapping with a `scenario:` list) or as
the `scenario:` section of a condition:

    scenario:
      - {t: 10.0, ramp_s: 1.0, speed_rpm: 27, rock_f: 10, swing_m_per_min: 1.0}

t: analysed sim time in s (after the warm-up), rounded to the load step; ramp_s: the ramp from the point in
force to this one (0 or left out: a step); speed_rpm, swing_m_per_min, rock_f (or sigma_c_mpa, S-O2): a key
left out keeps the value of the step before (the condition gives the start). Steps are in time order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.config.schema import SCENARIO_SECTION
from roadheader_twin.core.config.yaml_text import MAX_YAML_BYTES, yaml_load
from roadheader_twin.core.model.operating import OperatingPoint
from roadheader_twin.core.model.schedule import (
    Change,
    OperatingRequest,
    OperatingSchedule,
    ScheduleError,
    sample_of_time,
)
from roadheader_twin.errors import ConfigError

STEP_KEYS = ("t", "ramp_s", "speed_rpm", "swing_m_per_min", "rock_f", "sigma_c_mpa")
MAX_STEPS = 10_000


@dataclass(frozen=True)
class ScenarioStep:
    """One step: at analysed time t (s), ramp over ramp_s (s) to the values given (None: keep)."""

    t: float
    ramp_s: float = 0.0
    speed_rpm: float | None = None
    swing_m_per_min: float | None = None
    rock_f: float | None = None

    def as_dict(self) -> dict[str, float]:
        """The step as YAML data (the values given only)."""
        data = {"t": self.t, "ramp_s": self.ramp_s}
        for key in ("speed_rpm", "swing_m_per_min", "rock_f"):
            value = getattr(self, key)
            if value is not None:
                data[key] = value
        return data


Scenario = tuple[ScenarioStep, ...]


def _number(value: Any, where: str, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{where} = {value!r}: expected a number")
    number = float(value)
    if not (math.isfinite(number) and lo <= number <= hi):
        raise ConfigError(f"{where} = {value!r}: expected a number from {lo:g} to {hi:g}")
    return number


def parse_scenario(data: Any, source: str) -> Scenario:
    """Scenario steps from YAML data: a list, or a mapping whose `scenario` is one; ConfigError names source."""
    if isinstance(data, Mapping):
        unknown = [str(k) for k in data if k != SCENARIO_SECTION]
        if SCENARIO_SECTION not in data:
            raise ConfigError(f"{source}: expected a list of steps or a `scenario:` list, found keys "
                              f"{', '.join(unknown[:5]) or 'none'}")
        data = data[SCENARIO_SECTION]
    if data is None:
        return ()
    if not isinstance(data, list):
        raise ConfigError(f"{source}: scenario must be a list of steps, got {type(data).__name__}")
    if len(data) > MAX_STEPS:
        raise ConfigError(f"{source}: {len(data)} scenario steps, at most {MAX_STEPS}")
    steps: list[ScenarioStep] = []
    for k, item in enumerate(data):
        where = f"{source}: scenario[{k}]"
        if not isinstance(item, Mapping):
            raise ConfigError(f"{where}: expected a mapping like {{t: 10.0, speed_rpm: 27}}, got {item!r:.60}")
        unknown = [str(key) for key in item if key not in STEP_KEYS]
        if unknown:
            raise ConfigError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(STEP_KEYS)})")
        if "t" not in item:
            raise ConfigError(f"{where}: t (analysed sim time in s) is missing")
        if "rock_f" in item and "sigma_c_mpa" in item:
            raise ConfigError(f"{where}: rock_f and sigma_c_mpa both given: give one")
        t = _number(item["t"], f"{where}.t", 0.0, 1e9)
        if steps and t < steps[-1].t:
            raise ConfigError(f"{where}.t = {t:g}: before the step above (t = {steps[-1].t:g}); steps go in time order")
        rock = item.get("rock_f")
        if "sigma_c_mpa" in item:
            rock = OperatingPoint.rock_f_of_sigma_c(_number(item["sigma_c_mpa"], f"{where}.sigma_c_mpa", 0.0, 1e4))
        values = {
            key: None if item.get(key) is None else _number(item[key], f"{where}.{key}", -math.inf, math.inf)
            for key in ("speed_rpm", "swing_m_per_min")
        }
        steps.append(
            ScenarioStep(
                t=t,
                ramp_s=0.0 if item.get("ramp_s") is None else _number(item["ramp_s"], f"{where}.ramp_s", 0.0, 3600.0),
                speed_rpm=values["speed_rpm"],
                swing_m_per_min=values["swing_m_per_min"],
                rock_f=None if rock is None else _number(rock, f"{where}.rock_f", -math.inf, math.inf),
            )
        )
    return tuple(steps)


def read_scenario(path: Path) -> Scenario:
    """The scenario of a YAML file (its own, or a condition's `scenario:` section)."""
    try:
        if not path.is_file():
            raise ConfigError(f"--scenario {path}: {'not found' if not path.exists() else 'not a regular file'}")
        raw = path.read_bytes()[: MAX_YAML_BYTES + 1]
    except OSError as exc:
        raise ConfigError(f"--scenario {path}: cannot read ({exc.strerror})") from None
    if len(raw) > MAX_YAML_BYTES:
        raise ConfigError(f"--scenario {path}: larger than {MAX_YAML_BYTES} bytes")
    try:
        data = yaml_load(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise ConfigError(f"--scenario {path}: not UTF-8 text") from None
    except Exception as exc:  # yaml.YAMLError and the loader's limits
        raise ConfigError(f"--scenario {path}: not valid YAML ({str(exc).splitlines()[0][:80]})") from None
    return parse_scenario(data, str(path))


def condition_scenario(files: Iterable[Path]) -> Scenario:
    """The `scenario:` section of the last condition file that has one (none: an empty scenario)."""
    found: Scenario = ()
    for path in files:
        try:
            data = yaml_load(path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError):
            continue  # the configuration loader has reported it
        if isinstance(data, Mapping) and SCENARIO_SECTION in data:
            found = parse_scenario({SCENARIO_SECTION: data[SCENARIO_SECTION]}, str(path))
    return found


def apply_scenario(schedule: OperatingSchedule, scenario: Sequence[ScenarioStep], source: str = "scenario"
                   ) -> list[Change]:
    """Add the scenario's steps to a schedule; ConfigError (one line, naming the step) if the model cannot run
    one."""
    changes: list[Change] = []
    held = schedule.changes[-1].target if schedule.changes else schedule.start
    for k, step in enumerate(scenario):
        target = held.with_values(step.speed_rpm, step.swing_m_per_min, step.rock_f)
        try:
            changes.append(schedule.add(sample_of_time(schedule.config, step.t), target, step.ramp_s, source))
        except ScheduleError as error:
            raise ConfigError(f"{source}: scenario[{k}] (t = {step.t:g} s): {error}") from None
        held = target
    return changes


def check_scenario(config: TwinConfig, scenario: Sequence[ScenarioStep], source: str) -> None:
    """Refuse a scenario the model cannot run, before any work (ConfigError, one line)."""
    from roadheader_twin.core.model.loads import operating_schedule  # numba: only when a scenario is checked

    apply_scenario(operating_schedule(config), scenario, source)


def scenario_of_changes(config: TwinConfig, changes: Iterable[Change]) -> Scenario:
    """The scenario that reproduces a run's changes (e.g. the events of a bag): t in analysed time."""
    dt, warmup = config.load.dt, config.integrator.warmup
    return tuple(
        ScenarioStep(c.first_index * dt - warmup, c.ramp_samples * dt, c.target.speed_rpm,
                     c.target.swing_m_per_min, c.target.rock_f)
        for c in changes
    )


def scenario_yaml(scenario: Sequence[ScenarioStep]) -> str:
    """The scenario as YAML text (`scenario:` list; read_scenario reads it back)."""
    import yaml

    return str(yaml.safe_dump({SCENARIO_SECTION: [s.as_dict() for s in scenario]}, sort_keys=False))


def parse_request(text: str, source: str = "parameter") -> OperatingRequest:
    """A live request as YAML text, e.g. `{speed_rpm: 27, rock_f: 10, ramp_s: 1}` (the keys of a scenario step
    but t: it applies at the next block boundary); ConfigError (one line) if malformed."""
    try:
        data = yaml_load(text) if text.strip() else None
    except Exception as exc:
        raise ConfigError(f"operating_point {text!r:.80}: not valid YAML ({str(exc).splitlines()[0][:60]})") from None
    if not isinstance(data, Mapping) or not data:
        raise ConfigError(f"operating_point {text!r:.80}: expected a mapping like {{speed_rpm: 27, ramp_s: 1}}")
    if "t" in data:
        raise ConfigError("operating_point: t is not taken live (a request applies at the next block boundary)")
    step = parse_scenario([{"t": 0.0, **data}], "operating_point")[0]
    nan = math.nan
    return OperatingRequest(
        nan if step.speed_rpm is None else step.speed_rpm,
        nan if step.swing_m_per_min is None else step.swing_m_per_min,
        nan if step.rock_f is None else step.rock_f,
        step.ramp_s,
        source,
    )
