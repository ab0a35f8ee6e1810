"""The package's import graph: no cycles, and a core that imports no ROS (nor the applications).

Read with ast from the source, so a lazy import inside a function counts as much as one at module level (and an
`if TYPE_CHECKING:` one too): a cycle kept alive by a lazy import is still a layering cycle, and the core must not
need ROS even on a rare path. The core is every top-level module and package of roadheader_twin except the
applications listed in APPLICATIONS (derived from the tree, so a new or renamed core file is checked).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "roadheader_twin"
APPLICATIONS = ("ros", "commands", "dashboard", "sweep", "calibrate", "cli.py", "__init__.py")  # may use ROS / apps
# ROS client libraries and message packages; the package's ROS layer and its applications
FORBIDDEN = re.compile(
    r"(rclpy|rosidl\w*|\w+_msgs|builtin_interfaces|std_srvs|roadheader_twin\.(ros|commands|dashboard|sweep|calibrate))"
    r"(\.|$)"
)


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(path): path for path in PACKAGE.rglob("*.py")}


def _import_nodes(body: list[ast.stmt], import_time_only: bool) -> Iterator[ast.Import | ast.ImportFrom]:
    """The import statements of a body: every one, or only those run when the module is imported."""
    if not import_time_only:
        for stmt in body:
            yield from (n for n in ast.walk(stmt) if isinstance(n, ast.Import | ast.ImportFrom))
        return
    for stmt in body:
        if isinstance(stmt, ast.Import | ast.ImportFrom):
            yield stmt
        elif isinstance(stmt, ast.If) and "TYPE_CHECKING" not in ast.unparse(stmt.test):
            yield from _import_nodes(stmt.body + stmt.orelse, True)
        elif isinstance(stmt, ast.Try):
            handlers = [s for h in stmt.handlers for s in h.body]
            yield from _import_nodes(stmt.body + handlers + stmt.orelse + stmt.finalbody, True)


def _imported(module: str, import_time_only: bool) -> set[str]:
    """Dotted names a module imports (`from a import b` gives a and a.b; relative imports made absolute)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names: set[str] = set()
    for node in _import_nodes(ast.parse(path.read_text("utf8")).body, import_time_only):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
            continue
        base = node.module or ""
        if node.level:
            parent = package.split(".")[: len(package.split(".")) - node.level + 1]
            base = ".".join([*parent, *([node.module] if node.module else [])])
        names.add(base)
        names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def _own_module(name: str) -> str | None:
    """The package module a dotted name lives in (None outside the package)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root, root_edges in graph.items():
        if root in index:
            continue
        work = [(root, iter(sorted(root_edges)))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, edges = work[-1]
            step = next(edges, None)
            if step is not None:
                if step not in index:
                    index[step] = low[step] = len(index)
                    stack.append(step)
                    on_stack.add(step)
                    work.append((step, iter(sorted(graph[step]))))
                elif step in on_stack:
                    low[node] = min(low[node], index[step])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_the_checks_find_what_they_look_for() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a", "e"}, "e": {"f"}, "f": {"e"}, "g": set()}
    assert sorted(_cycles(graph)) == [["a", "b", "c"], ["e", "f"]]
    hits = ["rclpy.node", "sensor_msgs.msg", "rosidl_runtime_py", "roadheader_twin.ros.qos", "roadheader_twin.sweep"]
    misses = ["rosbags.typesys", "roadheader_twin.io.wire.messages", "roadheader_twin.rosx", "numpy"]
    assert [bool(FORBIDDEN.match(n)) for n in hits + misses] == [True] * len(hits) + [False] * len(misses)


def _graph(import_time_only: bool) -> dict[str, set[str]]:
    return {
        module: {own for name in _imported(module, import_time_only)
                 if (own := _own_module(name)) not in (None, module)}
        for module in MODULES
    }


def _top_level(path: Path) -> str:
    return path.relative_to(PACKAGE).parts[0]


def test_no_import_cycles_lazy_imports_included() -> None:
    graph = _graph(import_time_only=False)
    assert len(graph) >= 100
    assert sum(len(edges) for edges in graph.values()) >= 300
    assert _cycles(graph) == []


def test_the_lazy_graph_is_the_import_time_graph_plus_the_lazy_edges() -> None:
    """Guard the guard: the lazy graph holds every import-time edge and more (the function-level imports)."""
    eager, lazy = _graph(import_time_only=True), _graph(import_time_only=False)
    assert all(eager[m] <= lazy[m] for m in MODULES)
    assert sum(map(len, lazy.values())) > sum(map(len, eager.values()))


def test_the_core_is_derived_from_the_tree() -> None:
    tops = {_top_level(path) for path in MODULES.values()}
    assert set(APPLICATIONS) <= tops, sorted(set(APPLICATIONS) - tops)  # no application listed that is gone
    assert {"core", "analysis", "monitor", "io"} <= tops - set(APPLICATIONS)


def test_the_core_imports_no_ros_and_no_application() -> None:
    core = [path for path in MODULES.values() if _top_level(path) not in APPLICATIONS]
    offending = sorted(
        (_module_name(path), name)
        for path in core
        for name in _imported(_module_name(path), False)
        if FORBIDDEN.match(name)
    )
    assert len(core) >= 30
    assert offending == [], offending


# roadheader_twin.core's layers, bottom up (roadheader_twin/core/__init__.py): a module imports its own layer
# and those below it, and outside the core only roadheader_twin.errors
CORE_LAYERS = {
    "dofs": 1, "config": 2, "blocks": 2, "model": 3, "channels": 4, "antialias": 4, "sensor": 4, "records": 4,
    "simulate": 5,
}


def _core_layer(module: str) -> int | None:
    parts = module.split(".")
    return CORE_LAYERS.get(parts[2]) if len(parts) > 2 and parts[1] == "core" else None


def test_the_core_keeps_its_layers() -> None:
    core = [name for name in MODULES if name.startswith("roadheader_twin.core.")]
    assert {name.split(".")[2] for name in core} == set(CORE_LAYERS)
    upward, outside = [], []
    for module in core:
        for name in _imported(module, False):
            own = _own_module(name)
            if own is None or own == module:
                continue
            if not own.startswith("roadheader_twin.core") and own != "roadheader_twin.errors":
                outside.append((module, own))
            elif (low := _core_layer(module)) is not None and (high := _core_layer(own)) is not None and high > low:
                upward.append((module, own))
    assert len(core) >= 40
    assert outside == []
    assert upward == []
    assert _core_layer("roadheader_twin.core.model.loads") == 3 and _core_layer("roadheader_twin.io.lms") is None
