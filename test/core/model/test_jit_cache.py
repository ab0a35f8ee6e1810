"""The kernels' numba cache follows their inputs by itself (model/jit.py): a change of the files the time loop
compiles in (dofs.py's tables, the inlined helpers' modules) changes every cache key, and so does a change of a
named tuple's fields (kernel_inputs.py), reordered ones of the same type included, so no stale compiled code
survives either."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from roadheader_twin.core.model import jit

PROBE = '''
import sys
from roadheader_twin.core.model import jit
if len(sys.argv) > 1:
    jit.LAYOUT_DIGEST = sys.argv[1]  # as if a layout file had changed
from probe_kernel import triple
triple(2.0)
print(triple.stats.cache_hits.get(triple.signatures[0], 0), triple.stats.cache_misses.get(triple.signatures[0], 0))
'''

KERNEL = '''
from roadheader_twin.core.model.jit import jit

@jit
def triple(x: float) -> float:
    return 3.0 * x
'''


def probe(tmp: Path, *args: str) -> tuple[int, int]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / "cache"), "PYTHONPATH": f"{tmp}{os.pathsep}{Path.cwd()}"}
    env.pop("NUMBA_DISABLE_JIT", None)
    done = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True, env=env, check=True,
                          cwd=tmp, timeout=300)
    hits, misses = done.stdout.split()
    return int(hits), int(misses)


def test_a_layout_change_misses_the_cache(tmp_path: Path) -> None:
    """Same layout: the second process loads the kernel from the cache; another digest: compiled afresh."""
    (tmp_path / "probe_kernel.py").write_text(KERNEL)
    assert probe(tmp_path) == (0, 1)
    assert probe(tmp_path) == (1, 0)
    assert probe(tmp_path, "0123456789abcdef") == (0, 1)
    assert probe(tmp_path) == (1, 0)  # the present layout's entry is still there


def test_the_digest_covers_the_layout_files(tmp_path: Path) -> None:
    """The digest is of the four layout files; one changed byte changes it."""
    files = [jit.CORE / name for name in jit.LAYOUT_FILES]
    assert all(path.is_file() for path in files)
    assert jit.layout_digest(files) == jit.LAYOUT_DIGEST
    copies = []
    for path in files:
        copy = tmp_path / path.name
        copy.write_bytes(path.read_bytes())
        copies.append(copy)
    assert jit.layout_digest(copies) == jit.LAYOUT_DIGEST
    copies[0].write_bytes(copies[0].read_bytes() + b"\n")
    assert jit.layout_digest(copies) != jit.LAYOUT_DIGEST


TUPLE_PROBE = """
import sys
from roadheader_twin.core.model import jit
if sys.argv[1:] == ["plain"]:
    jit.tuple_layouts = lambda signature: ()  # numba's own key: class and field types only
from probe_inputs import Pair
from probe_reader import first
print(first(Pair(a=1.0, b=2.0)), first.stats.cache_hits.get(first.signatures[0], 0))
"""

READER = """
from roadheader_twin.core.model.jit import jit

@jit
def first(pair):
    return pair.a
"""


def tuple_probe(tmp: Path, fields: str, *args: str) -> tuple[float, int]:
    """Run first(Pair(a=1, b=2)) in a fresh process with Pair's fields in this order: (value, cache hits)."""
    (tmp / "probe_inputs.py").write_text(f"from typing import NamedTuple\n\nclass Pair(NamedTuple):\n{fields}")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / "cache"), "PYTHONPATH": f"{tmp}{os.pathsep}{Path.cwd()}"}
    env.pop("NUMBA_DISABLE_JIT", None)
    done = subprocess.run([sys.executable, "-c", TUPLE_PROBE, *args], capture_output=True, text=True, env=env,
                          check=True, cwd=tmp, timeout=300)
    value, hits = done.stdout.split()
    return float(value), int(hits)


@pytest.mark.parametrize("key", ["layout", "plain"])
def test_reordered_named_tuple_fields_miss_the_cache(tmp_path: Path, key: str) -> None:
    """Pair(a, b) -> Pair(b, a), both float: numba's own key takes the old code (reads the old slot of a: 2.0);
    with the field names in the key the reader is compiled afresh and reads a = 1.0."""
    (tmp_path / "probe_reader.py").write_text(READER)
    args = ("plain",) if key == "plain" else ()
    assert tuple_probe(tmp_path, "    a: float\n    b: float\n", *args) == (1.0, 0)
    assert tuple_probe(tmp_path, "    a: float\n    b: float\n", *args) == (1.0, 1)
    swapped = tuple_probe(tmp_path, "    b: float\n    a: float\n", *args)
    assert swapped == ((2.0, 1) if key == "plain" else (1.0, 0))
