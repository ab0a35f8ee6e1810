"""What a sweep runs: seeds, --grid and --sample parsing, validation and the deterministic run table.

A design point is a mapping of configuration keys (the dotted keys of `--set`) to values; every point runs for
every seed. `--grid KEY=v1,v2` takes the full product of the listed values (in the order given); `--sample
KEY=LO:HI` draws `--samples N` points from a scrambled Sobol' sequence or a Latin hypercube (scipy.stats.qmc)
with a fixed generator seed, so the same command always gives the same points. With `--sensitivity` the
points are SALib's Saltelli design (N * (D + 2) points, first and total order indices).

Every run has a stable `run_key`: a digest of what determines its result (condition files, overrides,
parameters, seed, duration). Resuming matches stored rows by that key, so a re-run computes only the missing
runs, and extending `--seeds 1-8` to `--seeds 1-16` reuses the first eight. `run_id` is the run's place in the
table (point-major, then seed in the order given); the stored table is sorted by it.

Every value is validated here, before any run starts (ConfigError, exit 2).
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, get_args

import numpy as np
from scipy.stats import qmc

from roadheader_twin.core.channels import SensorChannel, sensor_channels
from roadheader_twin.core.config import (
    SCHEMA,
    TwinConfig,
    check_consistency,
    config_value,
    load_config,
    resolve_condition,
    updated,
    with_values,
    yaml_load,
)
from roadheader_twin.core.model.scenario import ScenarioStep
from roadheader_twin.errors import ConfigError

STEP_DEFAULT = "integrator.step_control=period_error"  # sweeps use the accuracy-controlled step unless --set
SAMPLE_SEED = 20220083  # generator seed of --sample designs (Actuators 2022, 11, 83): fixed for reproducibility
SEED_MAX = 2**31 - 1
MAX_RUNS = 100_000  # runs of one table: ~25 MB of run specs in the driver, weeks of computing at 20 s per run
DESIGNS = ("sobol", "lhs")
KEY_VERSION = "sweep-run-v1"  # bump when what a row means changes, so old rows are not reused


class DesignError(ConfigError):
    """A bad --seeds, --grid, --sample or --samples argument (one line, exit 2)."""


@dataclass(frozen=True)
class SweepSettings:
    """What every run of a sweep shares: condition, --set overrides, analysed duration in s, random loads."""

    condition: str = "fp6"
    overrides: tuple[str, ...] = ()
    duration: float = 20.0
    random: bool = True
    timeseries_dir: str | None = None  # where workers write each run's timeseries.npz (--keep-timeseries)
    config_digest: str = ""  # sha256 of the condition's YAML files, so edited files are not silently reused
    scenario: tuple[ScenarioStep, ...] = ()  # operating-point changes of every run (--scenario, docs/sync.md)

    def run_overrides(self, params: Mapping[str, Any]) -> list[str]:
        """The `--set` list of one run: the sweep's step default, the user's overrides, then the point."""
        return [STEP_DEFAULT, *self.overrides, *(f"{key}={format_value(value)}" for key, value in params.items())]


@dataclass(frozen=True)
class RunSpec:
    """One run of the table: its index, design point index, seed, parameter values and stable key."""

    run_id: int
    point: int
    seed: int
    params: tuple[tuple[str, Any], ...]
    run_key: str

    def param_dict(self) -> dict[str, Any]:
        """The design point's values by configuration key."""
        return dict(self.params)


@dataclass(frozen=True)
class SampledRange:
    """A --sample range: key and inclusive bounds in the key's unit."""

    key: str
    low: float
    high: float


@dataclass(frozen=True)
class Design:
    """The design points, and how they were made (for summary.json, the report and sensitivity)."""

    keys: tuple[str, ...]
    points: tuple[tuple[tuple[str, Any], ...], ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    sampled: tuple[SampledRange, ...] = ()
    method: str = "none"  # none | sobol | lhs | saltelli
    samples: int = 0
    sensitivity: bool = False
    channels: tuple[SensorChannel, ...] = ()  # every point's sensor channels, in configuration order (S-P1)

    @property
    def channel_names(self) -> tuple[str, ...]:
        """The channels measured by the sweep's runs: the columns of runs.parquet and summary.json."""
        return tuple(c.name for c in self.channels)

    def describe(self) -> dict[str, Any]:
        """Plain data for summary.json."""
        return {
            "keys": list(self.keys),
            "points": len(self.points),
            "grid": {key: list(values) for key, values in self.grid},
            "sample": {r.key: [r.low, r.high] for r in self.sampled},
            "method": self.method,
            "samples": self.samples,
            "sample_seed": SAMPLE_SEED if self.sampled else None,
            "sensitivity": self.sensitivity,
            "channels": list(self.channel_names),
        }


@dataclass(frozen=True)
class RunTable:
    """Every run of a sweep in table order."""

    settings: SweepSettings
    design: Design
    seeds: tuple[int, ...]
    runs: tuple[RunSpec, ...] = field(repr=False)

    def __len__(self) -> int:
        return len(self.runs)


def format_value(value: Any) -> str:
    """A value as `--set` text that reads back exactly (repr of a float round-trips)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "auto"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def parse_seeds(text: str) -> tuple[int, ...]:
    """`1-1000`, `1,2,7` or `1-8,20-23` -> seeds in the order given, duplicates removed."""
    seeds: list[int] = []
    for part in text.split(","):
        match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if match is None:
            raise DesignError(f"--seeds {text!r}: expected seeds like 1-1000 or 1,2,7 or 1-8,20")
        first = int(match.group(1))
        last = int(match.group(2)) if match.group(2) is not None else first
        if last < first:
            raise DesignError(f"--seeds {text!r}: range {part.strip()} runs backwards")
        if last > SEED_MAX:
            raise DesignError(f"--seeds {text!r}: seeds must lie in [0, {SEED_MAX}]")
        if len(seeds) + last - first + 1 > MAX_RUNS:
            raise DesignError(f"--seeds {text!r}: more than {MAX_RUNS} seeds, the most one sweep runs")
        seeds.extend(range(first, last + 1))
    return tuple(dict.fromkeys(seeds))


def _check_key(key: str, option: str) -> None:
    if key in SCHEMA:
        return
    close = difflib.get_close_matches(key, list(SCHEMA), n=1)
    hint = f" (did you mean {close[0]}?)" if close else " (keys are SECTION.NAME as in config/xtr260.yaml)"
    raise DesignError(f"{option}: unknown configuration key {key!r}{hint}")


def _strip_source(error: ConfigError, override: str) -> str:
    text = str(error)
    prefix = f"--set {override}: "
    return text[len(prefix) :] if text.startswith(prefix) else text


def _typed(base: TwinConfig, key: str, raw: Any, option: str) -> Any:
    """Validate one value of `key` on the sweep's base configuration as `--set` would (config.updated: no
    reload of the condition per value); returns it as the configuration holds it."""
    override = f"{key}={format_value(raw)}"
    try:
        config = updated(base, [override])
    except ConfigError as error:
        raise DesignError(f"{option}: {_strip_source(error, override)}") from None
    return config_value(config, key)


def _split_key(text: str, option: str, example: str) -> tuple[str, str]:
    key, sep, rest = text.partition("=")
    if not sep or not key.strip() or not rest.strip():
        raise DesignError(f"{option} {text!r}: expected {example}")
    return key.strip(), rest.strip()


def parse_grid(text: str, base: TwinConfig) -> tuple[str, tuple[Any, ...]]:
    """`KEY=v1,v2,...` -> (key, validated values in the order given)."""
    option = f"--grid {text}"
    key, rest = _split_key(text, "--grid", "KEY=v1,v2,..., e.g. rotor.xi_h=0.03,0.05")
    _check_key(key, option)
    raws = [v.strip() for v in rest.split(",")]
    if any(not v for v in raws):
        raise DesignError(f"{option}: empty value in the list")
    values = tuple(_typed(base, key, yaml_load(raw), option) for raw in raws)
    if len(set(map(repr, values))) != len(values):
        raise DesignError(f"{option}: a value is listed twice")
    return key, values


def _is_float_key(key: str) -> bool:
    kind = SCHEMA[key][0]
    return kind is float or float in get_args(kind)


def parse_bounds(text: str) -> tuple[float, float] | None:
    """`LO:HI` -> (lo, hi), two finite numbers in either order; None for anything else (--sample, --fit)."""
    lo_text, sep, hi_text = text.partition(":")
    try:
        low, high = float(lo_text), float(hi_text)
    except ValueError:
        return None
    if not sep or not (math.isfinite(low) and math.isfinite(high)):
        return None
    return low, high


def parse_sample(text: str, base: TwinConfig) -> SampledRange:
    """`KEY=LO:HI` -> the validated range of a continuous key (both bounds must be allowed values)."""
    option = f"--sample {text}"
    key, rest = _split_key(text, "--sample", "KEY=LO:HI, e.g. rotor.xi_h=0.02:0.08")
    _check_key(key, option)
    if not _is_float_key(key):
        raise DesignError(f"{option}: {key} is not a continuous number; list its values with --grid")
    bounds = parse_bounds(rest)
    if bounds is None:
        raise DesignError(f"{option}: expected LO:HI with two numbers, e.g. {key}=0.02:0.08")
    low, high = bounds
    if not low < high:
        raise DesignError(f"{option}: LO = {low:g} must be smaller than HI = {high:g}")
    for bound in (low, high):
        _typed(base, key, bound, option)
    return SampledRange(key, low, high)


def _unit_points(method: str, dims: int, samples: int, sensitivity: bool) -> tuple[np.ndarray[Any, Any], str]:
    """Points in the unit cube [0, 1)^dims of the chosen design and the method's name."""
    if sensitivity:
        from SALib.sample import sobol as saltelli  # type: ignore[import-untyped]

        problem = {"num_vars": dims, "names": [f"x{i}" for i in range(dims)], "bounds": [[0.0, 1.0]] * dims}
        points = saltelli.sample(problem, samples, calc_second_order=False, seed=SAMPLE_SEED)
        return np.asarray(points, dtype=np.float64), "saltelli"
    generator = np.random.default_rng(SAMPLE_SEED)
    if method == "lhs":
        return qmc.LatinHypercube(dims, rng=generator).random(samples), "lhs"
    sobol = qmc.Sobol(dims, rng=generator)
    if samples & (samples - 1) == 0:
        return sobol.random_base2(int(math.log2(samples))), "sobol"
    with warnings.catch_warnings():  # balance needs a power of 2; the user asked for another count
        warnings.simplefilter("ignore", UserWarning)
        return sobol.random(samples), "sobol"


def _base_config(condition: str, overrides: Sequence[str]) -> TwinConfig:
    """The configuration every run starts from: the condition with the sweep's step default, then --set."""
    try:
        return load_config(condition, [STEP_DEFAULT, *overrides])
    except ConfigError as error:
        raise DesignError(str(error)) from None


def build_design(
    condition: str,
    overrides: Sequence[str] = (),
    grid: Sequence[str] = (),
    sample: Sequence[str] = (),
    samples: int | None = None,
    method: str = "sobol",
    sensitivity: bool = False,
) -> Design:
    """Parse and validate the design options; every point is checked for consistency before any run."""
    base_config = _base_config(condition, overrides)
    grid_axes = [parse_grid(text, base_config) for text in grid]
    ranges = [parse_sample(text, base_config) for text in sample]
    keys = [key for key, _ in grid_axes] + [r.key for r in ranges]
    repeated = sorted({k for k in keys if keys.count(k) > 1})
    if repeated:
        raise DesignError(f"--grid/--sample: {', '.join(repeated)} is given more than once")
    if method not in DESIGNS:
        raise DesignError(f"--design {method!r}: expected one of {', '.join(DESIGNS)}")
    if ranges and (samples is None or samples < 1):
        raise DesignError("--sample needs --samples N (N >= 1 points)")
    if samples is not None and not ranges:
        raise DesignError("--samples needs at least one --sample KEY=LO:HI")
    if sensitivity:
        if not ranges or grid_axes:
            raise DesignError("--sensitivity needs --sample ranges (and no --grid): Sobol indices are over ranges")
        assert samples is not None
        if samples < 2 or samples & (samples - 1):
            raise DesignError(f"--samples {samples}: --sensitivity needs a power of 2 >= 2 (Saltelli design)")
    _check_points(grid_axes, ranges, samples, sensitivity)
    sampled_points: list[tuple[tuple[str, Any], ...]] = [()]
    name = "none"
    if ranges:
        assert samples is not None
        unit, name = _unit_points(method, len(ranges), samples, sensitivity)
        lows = np.array([r.low for r in ranges])
        highs = np.array([r.high for r in ranges])
        scaled = lows + unit * (highs - lows)
        sampled_points = [tuple((r.key, float(v)) for r, v in zip(ranges, row, strict=True)) for row in scaled]
    grid_points = [tuple(zip([k for k, _ in grid_axes], combo, strict=True)) for combo in
                   itertools.product(*(values for _, values in grid_axes))]
    points = tuple(g + s for g in grid_points for s in sampled_points)
    configs = []
    for index, point in enumerate(points):
        try:
            configs.append(with_values(base_config, dict(point)))
            check_consistency(configs[-1])
        except ConfigError as error:
            where = ", ".join(f"{k}={format_value(v)}" for k, v in point)
            raise DesignError(f"design point {index} ({where}): {error}") from None
    return Design(
        keys=tuple(keys),
        points=points,
        grid=tuple(grid_axes),
        sampled=tuple(ranges),
        method=name,
        samples=samples or 0,
        sensitivity=sensitivity,
        channels=design_channels(configs),
    )


def _check_points(grid_axes: Sequence[tuple[str, tuple[Any, ...]]], ranges: Sequence[SampledRange],
                  samples: int | None, sensitivity: bool) -> None:
    """The design has at most MAX_RUNS points, counted before any is made (Saltelli: N * (D + 2))."""
    sampled = (samples or 1) * (len(ranges) + 2 if sensitivity else 1) if ranges else 1
    count = math.prod(len(values) for _, values in grid_axes) * sampled
    if count > MAX_RUNS:
        raise DesignError(f"--grid/--sample/--samples: {count} design points, more than the {MAX_RUNS} runs one "
                          "sweep holds")


def design_channels(configs: Sequence[TwinConfig]) -> tuple[SensorChannel, ...]:
    """The union of the points' sensor channels (sensor_channels of each point's configuration), first seen
    first: a point added to sensor_points, or the shell's channels, become the sweep's columns."""
    out: dict[str, SensorChannel] = {}
    for config in configs:
        for channel in sensor_channels(config):
            out.setdefault(channel.name, channel)
    return tuple(out.values())


def config_digest(condition: str) -> str:
    """sha256 of the YAML files a condition resolves to."""
    digest = hashlib.sha256()
    for path in resolve_condition(condition):
        try:
            digest.update(path.read_bytes())
        except OSError as exc:
            raise DesignError(f"{path}: cannot read ({exc.strerror})") from None
    return digest.hexdigest()


def run_key(settings: SweepSettings, params: Sequence[tuple[str, Any]], seed: int) -> str:
    """A digest of everything that determines a run's row (16 hex digits)."""
    payload = json.dumps(
        [
            KEY_VERSION,
            STEP_DEFAULT,
            settings.condition,
            settings.config_digest,
            list(settings.overrides),
            repr(float(settings.duration)),
            settings.random,
            sorted((k, format_value(v)) for k, v in params),
            seed,
            *([[s.as_dict() for s in settings.scenario]] if settings.scenario else []),  # none: the keys as before
        ]
    )
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()[:16]


def build_table(settings: SweepSettings, design: Design, seeds: Sequence[int]) -> RunTable:
    """Every (point, seed) in point-major order with its run id and key."""
    if not seeds:
        raise DesignError("--seeds: no seed given")
    if len(design.points) * len(seeds) > MAX_RUNS:
        raise DesignError(f"{len(design.points)} design points x {len(seeds)} seeds = "
                          f"{len(design.points) * len(seeds)} runs, more than the {MAX_RUNS} one sweep holds")
    runs = tuple(
        RunSpec(p * len(seeds) + s, p, seed, point, run_key(settings, point, seed))
        for p, point in enumerate(design.points)
        for s, seed in enumerate(seeds)
    )
    return RunTable(settings, design, tuple(seeds), runs)


def design_from_points(
    condition: str, overrides: Sequence[str], points: Sequence[Mapping[str, Any]]
) -> Design:
    """A design of explicit parameter sets (calibration candidates), validated like --grid values."""
    base_config = _base_config(condition, overrides)
    keys = tuple(dict.fromkeys(key for point in points for key in point))
    typed: list[tuple[tuple[str, Any], ...]] = []
    configs = []
    for index, point in enumerate(points):
        if set(point) != set(keys):
            raise DesignError(f"parameter set {index}: has keys {sorted(point)}, expected {sorted(keys)}")
        values = []
        for key in keys:
            option = f"parameter set {index}: {key}={format_value(point[key])}"
            _check_key(key, option)
            values.append((key, _typed(base_config, key, point[key], option)))
        try:
            configs.append(with_values(base_config, dict(values)))
            check_consistency(configs[-1])
        except ConfigError as error:
            raise DesignError(f"parameter set {index}: {error}") from None
        typed.append(tuple(values))
    return Design(keys=keys, points=tuple(typed), method="explicit",
                  channels=design_channels(configs or [base_config]))
