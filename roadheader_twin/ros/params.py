"""The nodes' ROS parameters: declared, read and validated in one place, for every node alike.

Every node declares the common run parameters (`COMMON`), its own (`ParamSpec`s passed in by the node) and
every value of the twin's configuration as `config.<section>.<key>` (e.g. `config.sensor.sample_rate`),
defaulting to the value the chosen condition resolves to, so `ros2 param list/get` shows the effective
configuration. They are read-only (read once at start-up) and dynamically typed, so the type check is ours
and its message is one line naming the parameter:

    parameter seed = 'abc': expected an integer

A parameter that can change while the node runs (the rotor's `faults`, the monitor's) is *statically* typed
once its start value is checked (`pin_type`, with a range where one helps): rclpy then refuses a set of
another type and the descriptor keeps its type (a dynamically typed parameter takes the type of a refused
set). `widen_integers` turns an integer set on a double (`ros2 param set ... alert_mm_s 150`) into a double,
and an empty array (`"[]"` arrives as a bool array) into an empty array of the declared type.

Undeclared keys. A params file or `-p` is often shared by several nodes (`/**`): a key that another twin node
declares (registry.known_parameters(), the run parameters, config.*) is left alone; one that no twin node
knows (a typo such as `sede:=5`) is refused with one line, exit 2.

The configuration is `roadheader_twin.core.config.load_config(condition, overrides)`, where the overrides are
the `config.*` parameters that differ from the condition's value, then the `overrides` string array
(`KEY=VALUE`, as `roadheader-twin --set`). A bad value there raises the config module's one-line
ConfigError, re-raised as ParameterError naming the parameter. Both exit the node with code 2.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rcl_interfaces.msg import (  # type: ignore[import-untyped]
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from roadheader_twin.core.config import SCHEMA, TwinConfig, config_value, load_config, updated
from roadheader_twin.core.config.loading import resolve_condition
from roadheader_twin.core.model.scenario import Scenario, check_scenario, condition_scenario, read_scenario
from roadheader_twin.core.model.step_control import resolve_step
from roadheader_twin.errors import ConfigError, TwinError
from roadheader_twin.ros.registry import known_parameters

MODES = ("paced", "fast")
UNBOUNDED_FAST = "{where}: an unbounded run is paced only (fast mode needs a finite duration)"
CONFIG_PREFIX = "config."


class ParameterError(TwinError):
    """A node parameter has a wrong type or value (the node logs the one-line message and exits 2)."""

    exit_code = 2


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: name, default (its type is the expected type), description with unit, and an
    optional check returning an error text (None when the value is fine)."""

    name: str
    default: Any
    description: str
    check: Callable[[Any], str | None] | None = None
    read_only: bool = True  # False: can change while the node runs (statically typed once checked, pin_type)


def positive(value: Any) -> str | None:
    """Check: a finite number > 0."""
    return None if math.isfinite(value) and value > 0 else "expected a number > 0"


def positive_or_unbounded(value: Any) -> str | None:
    """Check: a finite number > 0, or inf (an unbounded run, paced mode only)."""
    return None if value == math.inf or (math.isfinite(value) and value > 0) else "expected a number > 0 or inf"


def non_negative(value: Any) -> str | None:
    """Check: a finite number >= 0."""
    return None if math.isfinite(value) and value >= 0 else "expected a number >= 0"


def one_of(*choices: str) -> Callable[[Any], str | None]:
    """Check: one of the given strings."""
    return lambda value: None if value in choices else "expected one of " + ", ".join(choices)


COMMON: tuple[ParamSpec, ...] = (
    ParamSpec("condition", "fp6", "fp6, fp10 or an overlay YAML file on config/xtr260.yaml"),
    ParamSpec("overrides", [], "configuration overrides KEY=VALUE, as roadheader-twin --set (string array)"),
    ParamSpec("seed", 1, "random seed of the pick loads and the sensor noise (A-N5)", non_negative),
    ParamSpec("scenario", "", "YAML file of timed operating points (docs/sync.md); '': the condition's, if any"),
    ParamSpec(
        "duration",
        20.0,
        "analysed sim time in s; the run is integrator.warmup + duration; inf: until SIGINT (paced mode only)",
        positive_or_unbounded,
    ),
    ParamSpec("random", True, "random pick loads (false: the mean loads)"),
    ParamSpec("mode", "paced", "paced: sim time at real_time_factor x wall clock; fast: lock-step", one_of(*MODES)),
    ParamSpec("real_time_factor", 1.0, "paced mode: sim s per wall s", positive),
    ParamSpec(
        "extra_subscribers",
        0,
        "readers each output topic needs beyond the pipeline's own before the first block, each confirming "
        "on the handshake topic (1 for the twin's recorder)",
        non_negative,
    ),
    ParamSpec("wait_timeout", 0.0, "s to wait for those subscribers; 0 waits for ever", non_negative),
    ParamSpec("ack_timeout", 10.0, "s to wait at the end for reliable subscribers to acknowledge", non_negative),
    ParamSpec(
        "linger", 0.3, "s to keep running after the acknowledgements (for best-effort subscribers)", non_negative
    ),
    ParamSpec(
        "summary_file", "", "JSON file rewritten every 0.5 s and at exit: messages per topic, sim time, lost samples"
    ),
)


@dataclass(frozen=True)
class NodeSettings:
    """The validated parameters of one node."""

    condition: str
    overrides: tuple[str, ...]
    seed: int
    duration: float  # s, analysed (inf: unbounded)
    random: bool
    mode: str
    real_time_factor: float
    extra_subscribers: int
    wait_timeout: float  # s, 0 = for ever
    ack_timeout: float  # s
    linger: float  # s
    summary_file: str
    config: TwinConfig
    node: dict[str, Any] = field(default_factory=dict)  # the node's own parameters by name
    scenario: Scenario = ()  # operating-point changes of the run (S-O6)

    @property
    def fast(self) -> bool:
        """True in lock-step (fast) mode."""
        return self.mode == "fast"

    @property
    def total_time(self) -> float:
        """Simulated time of the run in s: warm-up (A-N5) + duration (inf: unbounded, until SIGINT)."""
        return self.config.integrator.warmup + self.duration

    @property
    def unbounded(self) -> bool:
        """True for duration = inf: the run goes on until SIGINT."""
        return self.duration == math.inf


def _type_name(kind: type) -> str:
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string", list: "a string array"}[kind]


def coerce(spec: ParamSpec, value: Any) -> Any:
    """`value` as the type of spec.default (int accepted for float, empty/unset array as []), checked."""
    kind = type(spec.default)
    where = f"parameter {spec.name} = {value!r}"
    if value is None:  # declared but not set (e.g. `overrides: []` in a params file)
        value = spec.default
    if kind is list:
        if isinstance(value, str) or not isinstance(value, Sequence | bytes):
            raise ParameterError(f"{where}: expected {_type_name(kind)}")
        value = list(value)
        if any(not isinstance(v, str) for v in value):
            raise ParameterError(f"{where}: expected {_type_name(kind)}")
    elif kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    elif kind is float and isinstance(value, str) and value.strip().lower() in ("inf", "+inf", "infinity"):
        value = math.inf  # a launch argument `duration:=inf` arrives as YAML text 'inf' (YAML 1.1 spells .inf)
    elif type(value) is not kind:
        raise ParameterError(f"{where}: expected {_type_name(kind)}")
    problem = spec.check(value) if spec.check is not None else None
    if problem is not None:
        raise ParameterError(f"{where}: {problem}")
    return value


def parameter_overrides(node: Node) -> dict[str, Any]:
    """The parameter values given to `node` (params files, -p), by name, as rclpy Parameters.

    rclpy keeps them in Node._parameter_overrides and has no public accessor."""
    overrides: dict[str, Any] = getattr(node, "_parameter_overrides", {})
    return overrides


def declare_value(node: Node, name: str, default: Any, description: str = "", read_only: bool = True) -> Any:
    """Declare a dynamically typed parameter (read-only unless told) and return its value.

    A list default is declared as the typed array of its items (`_typed_array`), an empty one as a *string
    array*: rclpy would type an empty Python list as a byte array,
    and a params file's `[]` arrives unset, which `ros2 param dump` writes as `null`, a value no params file
    can give back. So an unset or absent string array becomes a typed empty one (dumped as `[]`)."""
    descriptor = ParameterDescriptor(description=description, dynamic_typing=True, read_only=read_only)
    if isinstance(default, list | tuple):
        given = parameter_overrides(node).get(name)
        if given is None or given.type_ == Parameter.Type.NOT_SET:
            # rclpy declares no typed default from a ParameterValue: declare, set typed, then make read-only
            writable = ParameterDescriptor(description=description, dynamic_typing=True)
            node.declare_parameter(name, None, writable, ignore_override=True)
            node.set_parameters([Parameter(name, *_typed_array(default))])
            node.set_descriptor(name, descriptor)
            return list(node.get_parameter(name).value)
    return node.declare_parameter(name, default, descriptor).value


def _typed_array(values: list[Any] | tuple[Any, ...]) -> tuple[Parameter.Type, list[Any]]:
    """A list default as the ROS array it is: whole numbers an integer array (lost_picks.picks = [9, 10]),
    numbers a double array, booleans a boolean array; empty or mixed, a string array."""
    items = list(values)
    if items and all(isinstance(v, bool) for v in items):
        return Parameter.Type.BOOL_ARRAY, items
    if items and all(isinstance(v, int) and not isinstance(v, bool) for v in items):
        return Parameter.Type.INTEGER_ARRAY, items
    if items and all(isinstance(v, int | float) and not isinstance(v, bool) for v in items):
        return Parameter.Type.DOUBLE_ARRAY, [float(v) for v in items]
    return Parameter.Type.STRING_ARRAY, [str(v) for v in items]


_SCALAR_TYPES = {bool: Parameter.Type.BOOL, int: Parameter.Type.INTEGER, float: Parameter.Type.DOUBLE,
                 str: Parameter.Type.STRING}  # fmt: skip
_ARRAY_TYPES = {bool: Parameter.Type.BOOL_ARRAY, int: Parameter.Type.INTEGER_ARRAY,
                float: Parameter.Type.DOUBLE_ARRAY, str: Parameter.Type.STRING_ARRAY}  # fmt: skip
_WIDENED = {  # set type -> declared type it is widened to (int -> double)
    (Parameter.Type.INTEGER, Parameter.Type.DOUBLE),
    (Parameter.Type.INTEGER_ARRAY, Parameter.Type.DOUBLE_ARRAY),
}
_ARRAYS = frozenset(_ARRAY_TYPES.values()) | {Parameter.Type.BYTE_ARRAY}


def static_type(default: Any) -> Parameter.Type:
    """The ROS type of a parameter whose default is `default`: its scalar type, or an array of the type of
    its first element (an empty list: a string array)."""
    if isinstance(default, list | tuple):
        return _ARRAY_TYPES[type(default[0]) if default else str]
    return _SCALAR_TYPES[type(default)]


def pin_type(
    node: Node,
    name: str,
    value: Any,
    kind: Parameter.Type,
    description: str,
    value_range: tuple[float, float] | None = None,
) -> None:
    """Store the checked `value` as type `kind` and make `name` statically typed (writable), with an
    inclusive FloatingPointRange / IntegerRange `value_range` (a double / integer parameter) if given."""
    descriptor = ParameterDescriptor(description=description, type=kind.value, dynamic_typing=False)
    if value_range is not None and kind == Parameter.Type.DOUBLE:
        descriptor.floating_point_range = [FloatingPointRange(from_value=value_range[0], to_value=value_range[1])]
    elif value_range is not None and kind == Parameter.Type.INTEGER:
        descriptor.integer_range = [IntegerRange(from_value=int(value_range[0]), to_value=int(value_range[1]))]
    node.set_descriptor(name, descriptor, Parameter(name, kind, value).get_parameter_value())


def widen_integers(node: Node) -> Callable[[list[Parameter[Any]]], list[Parameter[Any]]]:
    """A pre-set callback for `node`: an integer (array) set on a statically typed double (array) becomes a
    double (array), an empty array of any type an empty array of the declared type; the rest as given."""

    def widen(params: list[Parameter[Any]]) -> list[Parameter[Any]]:
        return [_widened(node, param) for param in params]

    return widen


def _widened(node: Node, param: Parameter[Any]) -> Parameter[Any]:
    declared = node.describe_parameter(param.name) if node.has_parameter(param.name) else None
    kind = Parameter.Type(declared.type) if declared is not None and not declared.dynamic_typing else None
    if kind is not None and (param.type_, kind) in _WIDENED:
        value = float(param.value) if kind == Parameter.Type.DOUBLE else [float(v) for v in param.value]
        return Parameter(param.name, kind, value)
    if kind in _ARRAYS and param.type_ in _ARRAYS and param.type_ != kind and len(param.value) == 0:
        return Parameter(param.name, kind, [])
    return param


def refuse_undeclared(node: Node) -> None:
    """ParameterError if a parameter given to `node` is neither one it declares nor one another twin node
    declares (a typo such as `sede:=5`); another node's key is left alone (a shared params file or -p)."""
    known = known_parameters() | {spec.name for spec in COMMON} | {CONFIG_PREFIX + key for key in SCHEMA}
    given = parameter_overrides(node)
    unknown = sorted(name for name in given if not node.has_parameter(name) and name not in known)
    if unknown:
        more = f" (and {', '.join(unknown[1:])})" if len(unknown) > 1 else ""
        raise ParameterError(
            f"parameter {unknown[0]} = {given[unknown[0]].value!r}{more}: not a parameter of {node.get_name()} "
            "nor of any other twin node (ros2 param list names them)"
        )


def _declare(node: Node, name: str, default: Any, description: str) -> Any:
    return declare_value(node, name, default, description)


def _declare_spec(node: Node, spec: ParamSpec) -> Any:
    """Declare, read and check one ParamSpec. The checked value is stored with the spec's type (`-p
    clock_rate:=50` is the double 50.0, `duration:=inf` the double inf, as `ros2 param get` then shows);
    then a read-only parameter is made read-only, a writable one statically typed (pin_type)."""
    value = coerce(spec, declare_value(node, spec.name, spec.default, spec.description, read_only=False))
    kind = static_type(spec.default)
    if spec.read_only:
        if node.get_parameter(spec.name).type_ != kind:
            node.set_parameters([Parameter(spec.name, kind, value)])
        node.set_descriptor(
            spec.name, ParameterDescriptor(description=spec.description, dynamic_typing=True, read_only=True)
        )
    else:
        pin_type(node, spec.name, value, kind, spec.description)
    return value


def declare_settings(node: Node, own: Sequence[ParamSpec] = ()) -> NodeSettings:
    """Declare and validate every parameter of `node`; raises ParameterError with one line."""
    node.add_pre_set_parameters_callback(widen_integers(node))
    values = {spec.name: _declare_spec(node, spec) for spec in COMMON}
    mine = {spec.name: _declare_spec(node, spec) for spec in own}
    if values["duration"] == math.inf and values["mode"] == "fast":
        raise ParameterError(UNBOUNDED_FAST.format(where="parameter duration = inf"))
    overrides = tuple(values["overrides"])
    try:
        base = load_config(values["condition"], overrides)
    except ConfigError as error:
        raise ParameterError(f"parameter condition/overrides: {error}") from None
    flat = _flat_config(base)
    changed = []
    for key, default in flat.items():
        value = _declare(
            node, CONFIG_PREFIX + key, default, f"configuration value {key} in {SCHEMA[key][1].metadata['unit']}"
        )
        if value is not None and value != default:
            changed.append(f"{key}={_yaml_scalar(value)}")
    config = base
    if changed:  # the changed config.* values, then the overrides again (they win, as in load_config's order)
        try:
            config = updated(updated(base, changed), overrides)
        except ConfigError as error:
            raise ParameterError(_config_param_message(str(error), changed)) from None
    config = resolve_step(config)  # integrator.step_control: every node runs the step simulate would run
    scenario = _scenario(values["scenario"], values["condition"], config)
    refuse_undeclared(node)
    return NodeSettings(
        condition=values["condition"],
        overrides=overrides,
        seed=values["seed"],
        duration=values["duration"],
        random=values["random"],
        mode=values["mode"],
        real_time_factor=values["real_time_factor"],
        extra_subscribers=values["extra_subscribers"],
        wait_timeout=values["wait_timeout"],
        ack_timeout=values["ack_timeout"],
        linger=values["linger"],
        summary_file=values["summary_file"],
        config=config,
        node=mine,
        scenario=scenario,
    )


def _scenario(path: str, condition: str, config: TwinConfig) -> Scenario:
    """The run's scenario: the `scenario` file, else the condition's `scenario:` section; checked."""
    try:
        if path:
            scenario = read_scenario(Path(path))
        else:
            scenario = condition_scenario(resolve_condition(condition)[1:])
        check_scenario(config, scenario, f"parameter scenario = {path!r}" if path else f"condition {condition}")
    except ConfigError as error:
        raise ParameterError(str(error) if not path else f"parameter scenario: {error}") from None
    return scenario


def _flat_config(config: TwinConfig) -> dict[str, Any]:
    """Dotted key -> value of every configuration leaf as a parameter holds it ('auto' for an automatic value,
    a list for a tuple)."""
    flat: dict[str, Any] = {}
    for key in SCHEMA:
        value = config_value(config, key)
        flat[key] = "auto" if value is None else list(value) if isinstance(value, tuple) else value
    return flat


def _yaml_scalar(value: Any) -> str:
    """A parameter value as the YAML text of a KEY=VALUE override (repr keeps floats exact)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _config_param_message(message: str, changed: Sequence[str]) -> str:
    """A ConfigError about a `config.*` parameter, reworded to name the parameter."""
    for text in changed:
        prefix = f"--set {text}: "
        if message.startswith(prefix):
            return f"parameter {CONFIG_PREFIX}{message.removeprefix(prefix)}"
    return f"parameters {CONFIG_PREFIX}* / overrides: {message}"
