"""The kernels' numba cache follows the layout files by itself (model/jit.py): a change of slots.py, dofs.py,
faults.py or kernel_data.py changes every cache key, so no stale compiled constant survives it."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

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
    copies[0].write_text(copies[0].read_text().replace("P_OMEGA, P_MBAR", "P_MBAR, P_OMEGA", 1))
    assert jit.layout_digest(copies) != jit.LAYOUT_DIGEST
