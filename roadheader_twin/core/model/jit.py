"""numba's njit with cache=True, typed for mypy. NUMBA_DISABLE_JIT=1 runs the same code as plain Python.

The compiled kernels read module constants of other files (the parameter slots of slots.py, the DOF tables of
dofs.py, the fault slots of faults.py, the packed inputs of kernel_data.py) as compile-time values, and numba's
cache sees only the compiled function's own source file and bytecode. So every function compiled here has the
digest of those layout files in its cache key (LAYOUT_DIGEST): a layout change recompiles by itself, no cache
to delete by hand.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
from numba.core.caching import FunctionCache
from numba.core.dispatcher import Dispatcher

F = TypeVar("F", bound=Callable[..., Any])

CORE = Path(__file__).resolve().parents[1]  # roadheader_twin/core
# the kernels' compile-time layout, relative to the core
LAYOUT_FILES = ("model/slots.py", "dofs.py", "model/faults.py", "model/kernel_data.py")


def layout_digest(paths: Iterable[Path]) -> str:
    """sha256 (16 hex digits) of the files' bytes, in the order given."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


LAYOUT_DIGEST = layout_digest(CORE / name for name in LAYOUT_FILES)


_FunctionCache: Any = FunctionCache  # numba's own cache (untyped)


class LayoutCache(_FunctionCache):  # type: ignore[misc]
    """numba's on-disk cache of one function, its index key extended by LAYOUT_DIGEST."""

    def _index_key(self, sig: Any, codegen: Any) -> tuple[Any, ...]:
        key: tuple[Any, ...] = super()._index_key(sig, codegen)
        return (*key, LAYOUT_DIGEST)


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
