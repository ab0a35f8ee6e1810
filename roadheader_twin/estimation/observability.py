"""What a channel set can see (docs/estimation.md, X-O1, X-O2): PBH tests of the continuous augmented system.

X-O1 The augmented system with a pure random-walk force (u' = 0) is [[A, B], [0, 0]], [C, D]; a mode lambda is
     unobservable when [lambda I - A_a; C_a] loses rank (Popov-Belevitch-Hautus). Acceleration outputs always
     leave lambda = 0 unobservable once per force component they respond to: a constant force with its static
     deflection gives no acceleration - the drift of acceleration-only input estimation.
X-O2 Which loads the channels respond to at all: the rank of the transfer from u to y, G(s) = C (sI - A)^-1 B + D,
     at a test frequency in the band; a load outside its range (the torque from lateral-only channels: the
     linearised lateral and torsional motions are uncoupled) is not estimable from those channels at any
     frequency, and its estimate stays at the prior (the mean load, with the prior's std).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.linalg

from roadheader_twin.estimation.statespace import INPUT_NAMES, LinearModel

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Observability:
    """The verdict of one channel set."""

    channels: tuple[str, ...]
    drift_modes: int  # dimension of the unobservable subspace at lambda = 0 of the random-walk system (X-O1)
    input_rank: int  # rank of G(j 2 pi f) at the test frequency (X-O2)
    estimable: tuple[str, ...]  # the loads the channels respond to (X-O2)
    test_hz: float

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {"channels": list(self.channels), "drift_modes": self.drift_modes, "input_rank": self.input_rank,
                "estimable": list(self.estimable), "test_hz": self.test_hz}


def transfer(model: LinearModel, frequency_hz: float) -> npt.NDArray[np.complex128]:
    """G(j w) (n_out, 3) from the loads to the channels' accelerations."""
    s = 2j * math.pi * frequency_hz
    n = model.n_states
    return np.asarray(model.c @ scipy.linalg.solve(s * np.eye(n) - model.a_c, model.b_c) + model.d)


def observability(model: LinearModel, test_hz: float = 20.0) -> Observability:
    """The PBH test at lambda = 0 of the augmented random-walk system and the input rank (X-O1, X-O2)."""
    n, m = model.b_c.shape
    a = np.zeros((n + m, n + m))
    a[:n, :n] = model.a_c
    a[:n, n:] = model.b_c
    c = np.hstack([model.c, model.d])
    test = np.vstack([-a, c])
    test = test / (np.linalg.norm(test, axis=0)[None, :] + 1e-300)  # columns of unit norm (units differ)
    test = test / (np.linalg.norm(test, axis=1)[:, None] + 1e-300)
    sv = scipy.linalg.svdvals(test)
    drift = int(np.sum(sv <= 1e-9 * sv[0]))
    g = transfer(model, test_hz)
    sv_g = scipy.linalg.svdvals(g)
    rank = int(np.sum(sv_g > 1e-6 * sv_g[0])) if sv_g.size and sv_g[0] > 0 else 0
    column_norm = np.linalg.norm(g, axis=0) * np.array([1.0, 1.0, 1.0 / model.mean_load_arm()])
    estimable = tuple(name for name, norm in zip(INPUT_NAMES, column_norm, strict=True)
                      if norm > 1e-6 * column_norm.max())
    return Observability(model.channel_names, drift, rank, estimable, test_hz)
