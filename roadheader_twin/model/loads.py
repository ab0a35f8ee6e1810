"""Random pick loads and cutting-head loads, eqs 1-12 with E-L0 to E-L6 and A-L1 to A-L8.

Each pick carries its own chi-square(2) process (A-L8):
    xi_k[n] = sqrt(1 - rho^2) eta_k[n] + rho xi_k[n-1],  xi_k[0] = eta_k[0]           (E-L2)
    Z_cp[n] = xi_1^2 + xi_2^2 - 2                                                       (eq 3, E-L1)
    Z_i = Zbar_i (1 + V_Z Z_cp / 2)                                                     (E-L3)
    Y_i = Ybar_i max(0, 1 + V_Y (R_ZY Z_cp / 2 + sqrt(1 - R_ZY^2) eta_3))               (E-L3b, A-L5)
with rho = exp(-alpha dt_L / 2) (E-L2), so that Z has autocovariance sigma_Z^2 exp(-alpha |tau|) (E-L0).
The factors Z_i/Zbar_i and Y_i/Ybar_i are stored as float32 (A-N4). The mean loads depend on the pick's
position: Zbar_i = Z_ref cos(beta_rel) (A-L2, A-G6), Ybar_i = k_Y Zbar_i (A-L3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.signal import lfilter

from roadheader_twin.blocks import LoadBlock
from roadheader_twin.config import TwinConfig
from roadheader_twin.model.layout import Kinematics, PickLayout, kinematics, pick_layout

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]


@dataclass(frozen=True)
class LoadModel:
    """Everything the head-load projection needs: layout, kinematics and the load scale."""

    layout: PickLayout
    kin: Kinematics
    z_ref: float  # N, mean cutting force of a pick at h = h_max (A-L2)
    k_y: float  # -, Ybar / Zbar (A-L3)
    mean_torque: float  # N*m, Mbar = P_cut / w (A-L1)
    alpha: float  # 1/s, decay of the load autocorrelation (A-L6)
    chip: tuple[float, float, float]  # C1, C2 (cm), C3 of eq 8 (A-L7)
    line_spacing_cm: float  # s in cm (E-L4)


def mean_engaged_cosine_sum(layout: PickLayout, radius_weighted: bool) -> float:
    """Revolution average of sum_i cos(beta_rel,i) [* r_i] over the engaged picks (exact integral)."""
    per_pick = (math.sin(layout.arc_to) - math.sin(layout.arc_from)) / (2.0 * math.pi)
    weights = layout.radius if radius_weighted else np.ones_like(layout.radius)
    return float(per_pick * weights.sum())


def load_model(config: TwinConfig) -> LoadModel:
    """The load scale of A-L1/A-L2: Z_ref such that the revolution-averaged sum Zbar_i r_i equals Mbar."""
    layout = pick_layout(config)
    kin = kinematics(config)
    mean_torque = config.load.P_cut / kin.omega
    z_ref = mean_torque / mean_engaged_cosine_sum(layout, radius_weighted=True)
    alpha = config.load.alpha
    if alpha is None:
        alpha = kin.omega * layout.mean_radius / (2.0 * kin.h_max)  # A-L6
    return LoadModel(
        layout=layout,
        kin=kin,
        z_ref=z_ref,
        k_y=config.load.k_Y,
        mean_torque=mean_torque,
        alpha=alpha,
        chip=(config.load.C1, config.load.C2, config.load.C3),
        line_spacing_cm=config.head.line_spacing * 100.0,
    )


@dataclass(frozen=True)
class PickFactors:
    """Random load factors of a whole run, shape (n_load, n_picks), float32 (A-N4)."""

    z: Float32Array = field(repr=False)
    y: Float32Array = field(repr=False)


def ar1(innovations: FloatArray, rho: float) -> FloatArray:
    """x[n] = sqrt(1 - rho^2) e[n] + rho x[n-1], x[0] = e[0], along axis 0 (E-L2): unit variance."""
    gain = math.sqrt(1.0 - rho * rho)
    zi = ((1.0 - gain) * innovations[0])[None, :]
    out, _ = lfilter([gain], [1.0, -rho], innovations, axis=0, zi=zi)
    return np.asarray(out, dtype=np.float64)


def ar1_varying(innovations: FloatArray, rho: FloatArray) -> FloatArray:
    """The same recursion with a coefficient per sample (the literal reading rho ~ U(0, 1), E-L2)."""
    out = np.empty_like(innovations)
    out[0] = innovations[0]
    gain = np.sqrt(1.0 - rho * rho)
    for n in range(1, innovations.shape[0]):
        out[n] = gain[n] * innovations[n] + rho[n] * out[n - 1]
    return out


def generate_factors(config: TwinConfig, model: LoadModel, n_load: int, seed: int) -> PickFactors:
    """Draw e1, e2, e3 of shape (n_load, n_picks) in that order from default_rng(seed) (A-N5)."""
    rng = np.random.default_rng(seed)
    shape = (n_load, model.layout.n_picks)
    e1 = rng.standard_normal(shape)
    e2 = rng.standard_normal(shape)
    e3 = rng.standard_normal(shape)
    load = config.load
    if load.rho_mode == "ou":
        rho = math.exp(-model.alpha * load.dt / 2.0)  # E-L2, A-N2
        xi1, xi2 = ar1(e1, rho), ar1(e2, rho)
        eta3 = ar1(e3, rho * rho) if load.eta3_mode == "ar1" else e3  # A-L5
    else:
        rho_n = rng.uniform(0.0, 1.0, shape)
        xi1, xi2 = ar1_varying(e1, rho_n), ar1_varying(e2, rho_n)
        eta3 = ar1_varying(e3, rho_n * rho_n) if load.eta3_mode == "ar1" else e3
    z_cp = xi1 * xi1 + xi2 * xi2 - 2.0  # eq 3
    z = 1.0 + load.V_Z * z_cp / 2.0  # E-L3
    y = 1.0 + load.V_Y * (load.R_ZY * z_cp / 2.0 + math.sqrt(1.0 - load.R_ZY**2) * eta3)  # E-L3b
    return PickFactors(z=z.astype(np.float32), y=np.maximum(y, 0.0).astype(np.float32))


def head_loads(
    model: LoadModel, theta: FloatArray, z_factor: FloatArray, y_factor: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.uint16]]:
    """Ra, Rb, Rc (N), M (N*m) and the engaged count at head angles theta = w t + phi_h (eqs 9-12).

    Vector form of E-L5: F_i = -Z_i v_i - Y_i r_i with r = (cos b, sin b), v = (-sin b, cos b), so
    Rb = sum Z sin b - Y cos b and Ra = sum -Z cos b - Y sin b; M = sum Z_i r_i (eq 12, E-M8 sign);
    Rc = sum X_i with X_i = Z_i (C1/(C2 + h) + C3) h / s, h and s in cm (eq 8, E-L4).
    """
    layout = model.layout
    beta = layout.beta0[None, :] + theta[:, None]
    engaged = layout.engaged(theta)
    cos_b, sin_b = np.cos(beta), np.sin(beta)
    zbar = np.where(engaged, model.z_ref * cos_b, 0.0)  # A-L2, A-G6
    z = zbar * z_factor
    y = model.k_y * zbar * y_factor
    h_cm = model.kin.h_max * 100.0 * np.where(engaged, cos_b, 0.0)
    c1, c2, c3 = model.chip
    x = z * (c1 / (c2 + h_cm) + c3) * h_cm / model.line_spacing_cm
    rb = (z * sin_b - y * cos_b).sum(axis=1)
    ra = (-z * cos_b - y * sin_b).sum(axis=1)
    rc = x.sum(axis=1)
    m = (z * layout.radius[None, :]).sum(axis=1)
    return ra, rb, rc, m, engaged.sum(axis=1).astype(np.uint16)


class LoadGenerator:
    """Cuts a run's random pick loads into LoadBlocks: the same object offline and in the load_generator node."""

    def __init__(self, config: TwinConfig, seed: int, duration: float) -> None:
        """duration: total simulated time in s (warm-up included); loads cover [0, duration] at load.dt."""
        self.config = config
        self.model = load_model(config)
        self.period = config.load.dt
        self.n_load = round(duration / self.period) + 2
        self.factors = generate_factors(config, self.model, self.n_load, seed)
        self.next_index = 0

    @property
    def finished(self) -> bool:
        """True when every load sample has been handed out."""
        return self.next_index >= self.n_load

    def block(self, first: int, count: int) -> LoadBlock:
        """Samples first .. first+count-1 as a LoadBlock, head loads at nominal angles (phi_h = 0)."""
        stop = min(first + count, self.n_load)
        idx = np.arange(first, stop)
        theta = self.model.kin.omega * idx * self.period
        z = self.factors.z[first:stop]
        y = self.factors.y[first:stop]
        ra, rb, rc, m, engaged = head_loads(self.model, theta, z.astype(np.float64), y.astype(np.float64))
        return LoadBlock(first, self.period, ra, rb, rc, m, engaged, z, y)

    def next_block(self, count: int) -> LoadBlock:
        """The next `count` samples (fewer at the end of the run)."""
        block = self.block(self.next_index, count)
        self.next_index += len(block)
        return block
