"""Guarded YAML reading: YAML 1.2 floats, limits on size, aliases, nesting; errors as one ConfigError line."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from roadheader_twin.errors import ConfigError

MAX_YAML_BYTES = 1_000_000  # a configuration file is a few kB; anything larger is not one
MAX_ALIASES = 100  # YAML aliases (*name) allowed in one document: stops alias bombs before expansion
MAX_DEPTH = 16  # nesting of mappings and sequences (the schema is 3 levels deep)
MAX_LEAVES = 10_000  # keys after alias expansion


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads YAML 1.2 floats such as 6.14e8 (PyYAML's YAML 1.1 reads them as text).

    It also refuses documents that could not be a configuration: more than MAX_ALIASES aliases or a nesting
    deeper than MAX_DEPTH (both raise yaml.YAMLError with the line, never a RecursionError)."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                raise yaml.composer.ComposerError(None, None, f"more than {MAX_ALIASES} aliases", mark)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"),
    list("-+0123456789."),
)


def yaml_load(text: str) -> Any:
    """Parse YAML text with YAML 1.2 float syntax (6.14e8 is a number), within the limits of _Loader."""
    loader = _Loader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def _yaml_error_text(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    where = f" line {mark.line + 1}" if mark is not None else ""
    problem = getattr(exc, "problem", None)
    return f"{where} is not valid YAML" + (f" ({problem})" if problem else "")


def parse_config_text(text: str, source: str) -> dict[str, Any]:
    """YAML text of a configuration (or overlay) -> its mapping of sections; ConfigError names `source`."""
    if len(text) > MAX_YAML_BYTES:
        raise ConfigError(f"{source}: {len(text)} characters, more than a configuration ({MAX_YAML_BYTES})")
    try:
        data = yaml_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{source}:{_yaml_error_text(exc)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: top level must be a mapping of sections, got {type(data).__name__}")
    return data


def read_yaml(path: Path) -> dict[str, Any]:
    try:
        if not path.is_file():  # a FIFO or a device would block or never end
            what = "not found" if not path.exists() else "not a regular file"
            raise ConfigError(f"{path}: {what}")
        raw = path.read_bytes()[: MAX_YAML_BYTES + 1]
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ConfigError(f"{path}: line {line} is not UTF-8 text (byte {exc.start})") from None
    return parse_config_text(text, str(path))
