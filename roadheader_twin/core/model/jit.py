"""numba's njit with cache=True, typed for mypy. NUMBA_DISABLE_JIT=1 runs the same code as plain Python.

Two things numba's cache does not see, both added to every cache key here, so that no stale compiled code
survives a change and no cache is deleted by hand:
* named-tuple layouts: numba keys a NamedTuple argument by its class and field types, not by its field names,
  so a renamed or reordered field of the same type (kernel_inputs.Drive, Mesh, PickLaw, FaultInputs,
  kernel_data.Settings, ...) would load code compiled for the old order; the key holds every named tuple's
  field names (tuple_layouts);
* other files: the time loop compiles in dofs.py's tables and inlines helpers of other modules, while numba
  checks only the compiled function's own source file; the key holds the digest of those files
  (LAYOUT_DIGEST over LAYOUT_FILES).
The kernels' scalar inputs are typed (kernel_inputs.py), so their layout needs no file digest of its own.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
from numba.core import types
from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

F = TypeVar("F", bound=Callable[..., Any])

CORE = Path(__file__).resolve().parents[1]  # roadheader_twin/core
# relative to the core: the DOF tables compiled in as constants, and the modules whose helpers the time loop
# (model/newmark.py) inlines or calls
LAYOUT_FILES = (
    "dofs.py",
    "model/bearing.py",
    "model/coupling.py",
    "model/faults.py",
    "model/linsolve.py",
    "model/projection.py",
    "model/system.py",
)


def layout_digest(paths: Iterable[Path]) -> str:
    """sha256 (16 hex digits) of the files' bytes, in the order given."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


LAYOUT_DIGEST = layout_digest(CORE / name for name in LAYOUT_FILES)


def tuple_layouts(signature: Iterable[Any]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """(qualified class name, field names) of every named tuple in a signature's argument types, nested ones
    included, in the order met."""
    found: list[tuple[str, tuple[str, ...]]] = []

    def visit(numba_type: Any) -> None:
        described: Any = numba_type  # numba's types are untyped for mypy (isinstance would narrow to stubs)
        if isinstance(numba_type, types.BaseNamedTuple):
            cls = described.instance_class
            found.append((f"{cls.__module__}.{cls.__qualname__}", tuple(described.fields)))
        if isinstance(numba_type, types.BaseTuple):
            for member in described.types:
                visit(member)

    for argument in signature:
        visit(argument)
    return tuple(found)


_FunctionCache: Any = FunctionCache  # numba's own cache (untyped)


class LayoutCache(_FunctionCache):  # type: ignore[misc]
    """numba's on-disk cache of one function, its index key extended by the named tuples' field names and by
    LAYOUT_DIGEST."""

    def _index_key(self, sig: Any, codegen: Any) -> tuple[Any, ...]:
        key: tuple[Any, ...] = super()._index_key(sig, codegen)
        return (*key, tuple_layouts(getattr(sig, "args", sig)), LAYOUT_DIGEST)  # sig: types or a Signature


def _layout_cached(dispatcher: Any) -> Any:
    """The dispatcher with LayoutCache for numba's cache (set before its first compilation)."""
    if isinstance(dispatcher, Dispatcher):  # not under NUMBA_DISABLE_JIT=1 (a plain function then)
        cast(Any, dispatcher)._cache = LayoutCache(dispatcher.py_func)
    return dispatcher


def jit(function: F) -> F:
    """Compile `function` in nopython mode, cached on disk next to the module (key: + LAYOUT_DIGEST)."""
    return cast(F, _layout_cached(numba.njit(cache=True, fastmath=False)(function)))


def jit_inline(function: F) -> F:
    """`jit`, inlined into compiled callers at numba IR level: the helpers the time loop calls at every step or
    Newton iteration (LLVM leaves most of them as calls: 910 instead of ~530 ns/step, docs/BENCHMARKS.md).

    Each array argument of an inlined helper is reference-counted per call unless LLVM's pruner can pair the
    increment with the decrement: give such a helper no early exit and no nested inlined callee taking arrays
    (leaves stay `jit`), or the loop pays atomic operations at every call. Every inlined call site also adds
    to the caller's compile time."""
    return cast(F, _layout_cached(numba.njit(cache=True, fastmath=False, inline="always")(function)))
