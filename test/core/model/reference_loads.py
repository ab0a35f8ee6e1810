"""The random pick factors written the way A-N2 words them (scipy.signal.lfilter and numpy), for tests."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy.signal import lfilter

from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.loads import LoadModel, PickFactors

FloatArray = npt.NDArray[np.float64]


def ar1_lfilter(innovations: FloatArray, rho: float) -> FloatArray:
    """xi[n] = sqrt(1 - rho^2) e[n] + rho xi[n-1], xi[0] = e[0] (E-L2) through lfilter along axis 0."""
    gain = math.sqrt(1.0 - rho * rho)
    zi = ((1.0 - gain) * innovations[0])[None, :]
    out, _ = lfilter([gain], [1.0, -rho], innovations, axis=0, zi=zi)
    return np.asarray(out, dtype=np.float64)


def generate_factors_reference(config: TwinConfig, model: LoadModel, n_load: int, seed: int) -> PickFactors:
    """The draws of loads.generate_factors through lfilter and numpy (the A-N2 wording); ou mode only."""
    rng = np.random.default_rng(seed)
    shape = (n_load, model.layout.n_picks)
    e1, e2, e3 = rng.standard_normal(shape), rng.standard_normal(shape), rng.standard_normal(shape)
    load = config.load
    rho = math.exp(-model.alpha * load.dt / 2.0)
    xi1, xi2 = ar1_lfilter(e1, rho), ar1_lfilter(e2, rho)
    eta3 = ar1_lfilter(e3, rho * rho) if load.eta3_mode == "ar1" else e3
    z_cp = xi1 * xi1 + xi2 * xi2 - 2.0  # eq 3
    z = 1.0 + load.V_Z * z_cp / 2.0  # E-L3
    y = 1.0 + load.V_Y * (load.R_ZY * z_cp / 2.0 + math.sqrt(1.0 - load.R_ZY**2) * eta3)  # E-L3b
    return PickFactors(z=z.astype(np.float32), y=np.maximum(y, 0.0).astype(np.float32))
