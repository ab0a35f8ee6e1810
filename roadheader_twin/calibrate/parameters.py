"""The fitted parameters: which keys, their search range and the coordinates the optimizer moves in.

`DEFAULT_FIT` is the default fitted set of issue 9, one line per key; a line with `when` is used only when that
configuration switch exists and is true (the cantilever shell, `shell.enabled`; the impacts,
`load.impacts.enabled`). `--fit KEY[=LO:HI]` replaces
the default set (repeat it for each key). A key's range is its search range from the table when it has one,
else the schema's range (config.py); `KEY=LO:HI` sets it, and must lie inside the schema's range.

The optimizer works in normalised coordinates u in [0, 1]: u = (x - lo)/(hi - lo) on a linear scale, or
u = ln(x/lo)/ln(hi/lo) on a log scale (damping ratios, powers, rates: what moves the response by factors).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, get_args

from roadheader_twin.calibrate.errors import CalibrationError
from roadheader_twin.core.config import SCHEMA, TwinConfig, config_value
from roadheader_twin.sweep.design import parse_bounds

LINEAR = "linear"
LOG = "log"
LOG_RANGE_RATIO = 20.0  # a key without a table line is fitted on a log scale when hi/lo is at least this


@dataclass(frozen=True)
class FitDefault:
    """A line of the default fitted set: key, scale, search range (relative: factors of the start value)."""

    key: str
    scale: str
    low: float | None = None  # None: the schema's bound
    high: float | None = None
    relative: bool = False  # low/high multiply the start value (alpha's A-L6 value)
    when: str | None = None  # a boolean configuration key that must be true for the line to apply
    also: str | None = None  # a second key that must be true (non-zero) too: a boom mode's frequency
    unless: str | None = None  # a boolean key that must be false: the lumped shell's keys with shell.boom on
    why: str = ""


# The default fitted set (issue 9 §3; MODEL.md §3: "the load spread V, the decay alpha, the head damping xi_h
# and the cutting power P_cut move the head RMS over a range of about 3x"). Add a key with one line.
DEFAULT_FIT: tuple[FitDefault, ...] = (
    FitDefault("load.V_Z", LINEAR, why="A-L4: spread of the cutting force; chi^2(2) needs V <= 1 (schema range)"),
    FitDefault("load.V_Y", LINEAR, why="A-L4: spread of the normal force (schema range)"),
    FitDefault("load.alpha", LOG, 0.1, 10.0, relative=True,
               why="A-L6: decay of the load correlation, 0.1x to 10x its chip-length value (0.2 to 20 depths of cut)"),
    FitDefault("rotor.xi_h", LOG, 0.003, 0.3,
               why="A-D2: head damping, 0.1x to 10x the spindle value 0.03 it reuses"),
    FitDefault("load.P_cut", LOG, 2.0e4, 1.0e6,
               why="A-L1: mean cutting power, 20 kW to 1 MW around the rated 200-260 kW"),
    # the cantilever shell (issue 9 §2, docs/model.md S-H1, S-H3): its mass, stiffness and damping
    FitDefault("shell.m_s", LOG, 1.0e3, 2.0e4, when="shell.enabled", unless="shell.boom.enabled",
               why="S-H1: lumped shell mass, 1 t to 20 t around the 4 t of a ~12 t arm's modal mass + gear case"),
    FitDefault("shell.k_s", LOG, 2.0e6, 2.0e8, when="shell.enabled", unless="shell.boom.enabled",
               why="S-H1: boom stiffness, a boom mode from ~3 Hz to ~30 Hz with the default masses"),
    FitDefault("shell.xi_s", LOG, 0.01, 0.3, when="shell.enabled", unless="shell.boom.enabled",
               why="S-H3: boom damping ratio, 1 % (welded steel) to 30 % (joints, hydraulics, rock contact)"),
    # the boom's modes (docs/model.md S-B1, S-B2): frequency and damping of each mode present (f > 0); the modal
    # masses stay at the beam model's values (Table 3 gives frequencies only, Table 2 cannot tell mass from load)
    *(line
      for name, why in (("slew", "the arm on the slew cylinders (x)"), ("bend_x", "first bending, x"),
                        ("lift", "the arm on the lift cylinders (y)"), ("bend_y", "first bending, y"))
      for line in (
          FitDefault(f"shell.boom.{name}_hz", LOG, 0.5, 30.0, when="shell.boom.enabled", also=f"shell.boom.{name}_hz",
                     why=f"S-B1: {why}, 0.5 to 30 Hz without the rotor (Table 3's points below 10 Hz inside)"),
          FitDefault(f"shell.boom.{name}_xi", LOG, 0.01, 0.3, when="shell.boom.enabled", also=f"shell.boom.{name}_hz",
                     why="S-B2: its damping ratio, 1 % to 30 % as S-H3"),
      )),
    # the impact loads (docs/model.md S-I1 to S-I4): how often, how large and how long
    FitDefault("load.impacts.rate_hz", LOG, 0.1, 20.0, when="load.impacts.enabled",
               why="S-I2: event rate, one per 10 s to ~20 per revolution (0.92 rev/s at fp6; schema max 40)"),
    FitDefault("load.impacts.amplitude", LOG, 0.02, 2.0, when="load.impacts.enabled",
               why="S-I3: mean event amplitude, 2 % to 2x the engaged picks' loads"),
    FitDefault("load.impacts.duration_s", LOG, 0.002, 0.2, when="load.impacts.enabled",
               why="S-I4: pulse length, a 5 mm to 0.5 m feature crossed at v_c = 2.65 m/s (fp6)"),
)


SHELL_LUMPED_KEYS = ("shell.m_s", "shell.k_s", "shell.xi_s")  # unused with shell.boom on (S-B1)


@dataclass(frozen=True)
class FitParameter:
    """One fitted key: start value and search range [lower, upper] in the key's unit, and the scale."""

    key: str
    start: float
    lower: float
    upper: float
    scale: str
    unit: str
    range_source: str  # "schema", "default table" or "--fit"

    def to_unit(self, value: float) -> float:
        """Normalised coordinate u in [0, 1] of a value."""
        if self.scale == LOG:
            return math.log(value / self.lower) / math.log(self.upper / self.lower)
        return (value - self.lower) / (self.upper - self.lower)

    def from_unit(self, u: float) -> float:
        """The value at normalised coordinate u (clipped to [0, 1])."""
        u = min(1.0, max(0.0, float(u)))
        if self.scale == LOG:
            return float(self.lower * math.exp(u * math.log(self.upper / self.lower)))
        return float(self.lower + u * (self.upper - self.lower))

    def dvalue_du(self, u: float) -> float:
        """Derivative of the value with respect to u (to carry a standard error into the key's unit)."""
        if self.scale == LOG:
            return self.from_unit(u) * math.log(self.upper / self.lower)
        return self.upper - self.lower


def _is_continuous(key: str) -> bool:
    kind = SCHEMA[key][0]
    return kind is float or float in get_args(kind)


def check_key(key: str, option: str) -> None:
    """A key of the schema holding a continuous number, else CalibrationError naming the option."""
    if key not in SCHEMA:
        close = difflib.get_close_matches(key, list(SCHEMA), n=1)
        hint = f" (did you mean {close[0]}?)" if close else " (keys are SECTION.NAME as in config/xtr260.yaml)"
        raise CalibrationError(f"{option}: unknown configuration key {key!r}{hint}")
    if not _is_continuous(key):
        raise CalibrationError(f"{option}: {key} is not a continuous number and cannot be fitted")


def schema_range(key: str) -> tuple[float | None, float | None, bool, str]:
    """(lo, hi, lo_open, unit) of a key in the schema."""
    meta = SCHEMA[key][1].metadata
    return meta["lo"], meta["hi"], bool(meta["lo_open"]), str(meta["unit"])


def _inside_schema(key: str, value: float) -> bool:
    lo, hi, lo_open, _ = schema_range(key)
    if not math.isfinite(value):
        return False
    if lo is not None and (value <= lo if lo_open else value < lo):
        return False
    return not (hi is not None and value > hi)


def _describe_schema(key: str) -> str:
    lo, hi, lo_open, unit = schema_range(key)
    left = "(" if lo_open else "["
    text = f"{left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
    return text if unit == "-" else f"{text} {unit}"


def start_value(config: TwinConfig, key: str) -> float:
    """The configured value of `key` as a number; alpha's `auto` is its A-L6 value."""
    value: Any = config_value(config, key)
    if value is None and key == "load.alpha":
        from roadheader_twin.core.model.loads import load_model

        return float(load_model(config).alpha)
    if value is None:
        raise CalibrationError(f"--fit {key}: the configuration holds no number to start from (set it with --set)")
    return float(value)


def switch_on(config: TwinConfig, key: str | None) -> bool:
    """Whether a default-table line applies: no switch, or the switch exists in the schema and is true."""
    if key is None:
        return True
    return key in SCHEMA and bool(config_value(config, key))


def applies(config: TwinConfig, line: FitDefault) -> bool:
    """Whether a default-table line applies to `config` (its when and also on, its unless off)."""
    return (switch_on(config, line.when) and switch_on(config, line.also)
            and not (line.unless is not None and switch_on(config, line.unless)))


def parse_fit(text: str) -> tuple[str, tuple[float, float] | None]:
    """`KEY` or `KEY=LO:HI` -> (key, (lo, hi) or None)."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not key:
        raise CalibrationError(f"--fit {text!r}: expected KEY or KEY=LO:HI, e.g. rotor.xi_h=0.01:0.1")
    if not sep:
        return key, None
    bounds = parse_bounds(rest)
    if bounds is None:
        raise CalibrationError(f"--fit {text}: expected KEY=LO:HI with two numbers, e.g. {key}=0.01:0.1")
    low, high = bounds
    if not low < high:
        raise CalibrationError(f"--fit {text}: LO = {low:g} must be smaller than HI = {high:g}")
    return key, (low, high)


def _default_range(line: FitDefault, start: float) -> tuple[float | None, float | None]:
    lo_s, hi_s, _, _ = schema_range(line.key)
    factor = start if line.relative else 1.0
    low = line.low * factor if line.low is not None else lo_s
    high = line.high * factor if line.high is not None else hi_s
    return low, high


def _build(config: TwinConfig, key: str, bounds: tuple[float, float] | None, line: FitDefault | None,
           option: str) -> FitParameter:
    check_key(key, option)
    switch = f"{key.rsplit('.', 1)[0]}.enabled"
    if switch in SCHEMA and not switch_on(config, switch):  # an option that is off: its keys have no effect
        raise CalibrationError(f"{option}: {key} has no effect while {switch} is false "
                               f"(add --set {switch}=true)")
    if key in SHELL_LUMPED_KEYS and switch_on(config, "shell.boom.enabled"):
        raise CalibrationError(f"{option}: {key} has no effect while shell.boom.enabled is true (the boom's "
                               "modes replace the lumped shell: fit shell.boom.* keys)")
    start = start_value(config, key)
    _, _, _, unit = schema_range(key)
    if bounds is not None:
        low, high = bounds
        for bound in bounds:
            if not _inside_schema(key, bound):
                raise CalibrationError(f"{option}: bound {bound:g} lies outside the schema's range "
                                       f"{_describe_schema(key)} of {key}")
        source = "--fit"
    elif line is not None:
        maybe_low, maybe_high = _default_range(line, start)
        if maybe_low is None or maybe_high is None:
            raise CalibrationError(f"{option}: the schema gives {key} no finite range {_describe_schema(key)}; "
                                   f"give one as {key}=LO:HI")
        low, high = maybe_low, maybe_high
        source = "default table" if (line.low is not None or line.high is not None) else "schema"
    else:
        lo_s, hi_s, lo_open, _ = schema_range(key)
        if lo_s is None or hi_s is None or lo_open:
            raise CalibrationError(f"{option}: the schema's range of {key} is {_describe_schema(key)}; give a "
                                   f"finite search range inside it as {key}=LO:HI")
        low, high = float(lo_s), float(hi_s)
        source = "schema"
    scale = line.scale if line is not None else (LOG if low > 0 and high / low >= LOG_RANGE_RATIO else LINEAR)
    if scale == LOG and low <= 0:
        scale = LINEAR
    if not low <= start <= high:
        raise CalibrationError(f"{option}: the start value {key} = {start:g} (the configured value) lies outside "
                               f"[{low:g}, {high:g}]; widen the range or --set a start inside it")
    return FitParameter(key, start, float(low), float(high), scale, unit, source)


def fit_parameters(config: TwinConfig, fits: Sequence[str]) -> tuple[FitParameter, ...]:
    """The fitted parameters of a calibration: `--fit` texts, or the default table (its lines that apply)."""
    table = {line.key: line for line in DEFAULT_FIT}
    if not fits:
        lines = [line for line in DEFAULT_FIT if applies(config, line)]
        return tuple(_build(config, line.key, None, line, f"default fitted key {line.key}") for line in lines)
    parsed = [parse_fit(text) for text in fits]
    keys = [key for key, _ in parsed]
    repeated = sorted({k for k in keys if keys.count(k) > 1})
    if repeated:
        raise CalibrationError(f"--fit: {', '.join(repeated)} is given more than once")
    return tuple(
        _build(config, key, bounds, table.get(key), f"--fit {text}")
        for (key, bounds), text in zip(parsed, fits, strict=True)
    )


def shell_hook_status() -> str:
    """Whether the shell option's keys exist yet (for the docs and the report)."""
    if "shell.enabled" not in SCHEMA:
        return "shell.enabled is not in the configuration schema yet: the shell lines of the default set are idle"
    missing = [line.key for line in DEFAULT_FIT if line.when == "shell.enabled" and line.key not in SCHEMA]
    if missing:
        return f"shell.enabled exists but {', '.join(missing)} do not: fix their lines in DEFAULT_FIT"
    return "shell keys present"
