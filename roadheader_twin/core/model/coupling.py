"""The stamp of a two-DOF coupling into a stiffness (or damping) matrix: the one place it is written.

A spring of stiffness k between DOFs a and b adds k to K[a, a] and K[b, b] and -k to K[a, b] and K[b, a]
(eqs 23-31); to ground (b < 0) only K[a, a]. `a` and `b` may be index pairs with a 2 x 2 value (a bearing's
tangent between a journal and its outer ring, S-H2).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
Index = int | tuple[int, ...]

__all__ = ["add_coupling"]


def _cell(a: Index, b: Index) -> Any:
    return np.ix_(a, b) if isinstance(a, tuple) and isinstance(b, tuple) else (a, b)


def add_coupling(matrix: FloatArray, a: Index, b: Index, value: float | FloatArray) -> None:
    """Add the coupling `value` between DOFs a and b to `matrix` in place; b < 0 (or b[0] < 0): to ground."""
    grounded = (b[0] if isinstance(b, tuple) else b) < 0
    matrix[_cell(a, a)] += value
    if grounded:
        return
    matrix[_cell(b, b)] += value
    matrix[_cell(a, b)] -= value
    matrix[_cell(b, a)] -= value
