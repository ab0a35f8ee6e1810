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

import itertools
import math
from collections import deque
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.blocks import LoadBlock
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.faults import LostPicks
from roadheader_twin.core.model.impacts import PickImpacts
from roadheader_twin.core.model.jit import jit
from roadheader_twin.core.model.kernel_inputs import PickLaw
from roadheader_twin.core.model.layout import Kinematics, PickLayout, kinematics, pick_layout
from roadheader_twin.core.model.projection import PickArrays, head_load_series, head_load_series_varying
from roadheader_twin.core.model.schedule import REGIME_SAMPLES, OperatingSchedule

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


def pick_law(model: LoadModel) -> PickLaw:
    """The load scale of the compiled projection (kernel_inputs.PickLaw) of a load model."""
    c1, c2, c3 = model.chip
    return PickLaw(
        arc_from=float(model.layout.arc_from),
        arc_width=float(model.layout.arc_to - model.layout.arc_from),
        z_ref=float(model.z_ref),
        k_y=float(model.k_y),
        h_max=float(model.kin.h_max),
        c1=float(c1),
        c2=float(c2),
        c3=float(c3),
        line_spacing_cm=float(model.line_spacing_cm),
    )


def pick_arrays(layout: PickLayout) -> PickArrays:
    """cos beta_i0, sin beta_i0, beta_i0 and r_i: the pick arguments of the compiled projection."""
    return PickArrays(np.cos(layout.beta0), np.sin(layout.beta0), layout.beta0.copy(), layout.radius.copy())


@dataclass(frozen=True)
class FactorRegime:
    """The statistics of the random factors at an operating point (S-O5b): alpha (1/s), V_Z, V_Y."""

    alpha: float
    v_z: float
    v_y: float


@dataclass(frozen=True)
class PickFactors:
    """Random load factors of a whole run, shape (n_load, n_picks), float32 (A-N4)."""

    z: Float32Array = field(repr=False)
    y: Float32Array = field(repr=False)


@jit
def _chi2_factors_varying(
    e1: FloatArray,
    e2: FloatArray,
    e3: FloatArray,
    rho: FloatArray,
    eta3_ar1: bool,
    v_z: float,
    v_y: float,
    r_zy: float,
    state: FloatArray,
    started: bool,
    out_z: Float32Array,
    out_y: Float32Array,
) -> None:
    """E-L2's literal reading: the same recursions with rho[n, i] ~ U(0, 1) drawn per sample and pick.

    state (3, n_picks): xi1, xi2, eta3 of the sample before e1[0] (read if `started`, left at the last sample).
    """
    n_load, n_picks = e1.shape
    cross = math.sqrt(1.0 - r_zy * r_zy)
    for n in range(n_load):
        for i in range(n_picks):
            if n > 0 or started:
                r = rho[n, i]
                gain = math.sqrt(1.0 - r * r)
                r2 = r * r
                state[0, i] = gain * e1[n, i] + r * state[0, i]
                state[1, i] = gain * e2[n, i] + r * state[1, i]
                state[2, i] = math.sqrt(1.0 - r2 * r2) * e3[n, i] + r2 * state[2, i] if eta3_ar1 else e3[n, i]
            else:  # the run's first sample: xi[0] = eta[0] (E-L2)
                state[0, i], state[1, i], state[2, i] = e1[n, i], e2[n, i], e3[n, i]
            z_cp = state[0, i] * state[0, i] + state[1, i] * state[1, i] - 2.0
            out_z[n, i] = 1.0 + v_z * z_cp / 2.0
            y = 1.0 + v_y * (r_zy * z_cp / 2.0 + cross * state[2, i])
            out_y[n, i] = y if y > 0.0 else 0.0


@jit
def _chi2_factors_streamed(
    rng: np.random.Generator,
    rho: float,
    eta3_ar1: bool,
    v_z: float,
    v_y: float,
    r_zy: float,
    state: FloatArray,
    started: bool,
    square: FloatArray,
    out_z: Float32Array,
    out_y: Float32Array,
) -> None:
    """The chi-square factors (E-L2, eq 3, E-L3, E-L3b, A-L5), e1, e2, e3 drawn in turn straight from `rng`.

    Pass 1 draws e1 and keeps xi1^2 in `square`; pass 2 draws e2 and turns it into Z_cp (eq 3) and Z; pass 3
    draws e3 and gives Y. The draws are numpy's own stream in numpy's order (A-N5), without three arrays.
    state (3, n_picks): xi1, xi2, eta3 of the sample before this call's first one, read if `started` (the
    recursions continue across chunks, A-N5s), left at this call's last sample.
    """
    n_load, n_picks = square.shape
    gain = math.sqrt(1.0 - rho * rho)
    r2 = rho * rho
    gain2 = math.sqrt(1.0 - r2 * r2)
    cross = math.sqrt(1.0 - r_zy * r_zy)
    xi1, xi2, eta3 = state[0], state[1], state[2]
    for n in range(n_load):  # pass 1: e1 -> xi1 (E-L2)
        for i in range(n_picks):
            e = rng.standard_normal()
            xi1[i] = e if n == 0 and not started else gain * e + rho * xi1[i]
            square[n, i] = xi1[i] * xi1[i]
    for n in range(n_load):  # pass 2: e2 -> xi2 -> Z_cp = xi1^2 + xi2^2 - 2 and Z (E-L1, E-L3)
        for i in range(n_picks):
            e = rng.standard_normal()
            xi2[i] = e if n == 0 and not started else gain * e + rho * xi2[i]
            z_cp = square[n, i] + xi2[i] * xi2[i] - 2.0
            square[n, i] = z_cp
            out_z[n, i] = 1.0 + v_z * z_cp / 2.0
    for n in range(n_load):  # pass 3: e3 -> eta3 (A-L5) and Y (E-L3b)
        for i in range(n_picks):
            e = rng.standard_normal()
            if eta3_ar1:
                eta3[i] = e if n == 0 and not started else gain2 * e + r2 * eta3[i]
            else:
                eta3[i] = e
            y = 1.0 + v_y * (r_zy * square[n, i] / 2.0 + cross * eta3[i])
            out_y[n, i] = y if y > 0.0 else 0.0


class _FactorDraws:
    """Draws consecutive runs of pick factors from one generator, the recursions' state carried between calls.

    One call of `draw(n)` is A-N5's draw order for n samples: e1, e2, e3 of shape (n, n_picks) in that order
    (rho_mode 'uniform': then rho ~ U(0, 1) of the same shape), so a single call is the batch of a finite run.
    """

    def __init__(
        self, config: TwinConfig, model: LoadModel, seed: int | list[int], regime: FactorRegime | None = None
    ) -> None:
        """regime: the statistics of an operating point's draw (S-O5b); None: the condition's."""
        self.rng = np.random.default_rng(seed)
        self.load = config.load if regime is None else replace(config.load, V_Z=regime.v_z, V_Y=regime.v_y)
        self.n_picks = model.layout.n_picks
        alpha = model.alpha if regime is None else regime.alpha
        self.rho_ou = math.exp(-alpha * config.load.dt / 2.0)  # E-L2, A-N2
        self.state = np.zeros((3, self.n_picks))  # xi1, xi2, eta3 at the last sample drawn
        self.started = False
        self._square = np.empty((0, self.n_picks))

    def draw(self, count: int) -> PickFactors:
        """The factors of the next `count` samples."""
        shape = (count, self.n_picks)
        load = self.load
        z = np.empty(shape, dtype=np.float32)
        y = np.empty(shape, dtype=np.float32)
        ar1 = load.eta3_mode == "ar1"
        if load.rho_mode == "ou":
            if self._square.shape != shape:
                self._square = np.empty(shape)  # scratch, kept for the next chunk of the same length
            _chi2_factors_streamed(
                self.rng, self.rho_ou, ar1, load.V_Z, load.V_Y, load.R_ZY, self.state, self.started, self._square, z, y
            )
        else:  # rho_mode uniform: rho is drawn after e3, so all of them come first
            e1 = self.rng.standard_normal(shape)
            e2 = self.rng.standard_normal(shape)
            e3 = self.rng.standard_normal(shape)
            rho = self.rng.uniform(0.0, 1.0, shape)
            _chi2_factors_varying(e1, e2, e3, rho, ar1, load.V_Z, load.V_Y, load.R_ZY, self.state, self.started, z, y)
        self.started = True
        return PickFactors(z=z, y=y)


def generate_factors(config: TwinConfig, model: LoadModel, n_load: int, seed: int) -> PickFactors:
    """Draw e1, e2, e3 of shape (n_load, n_picks) in that order from default_rng(seed) (A-N5).

    rho = exp(-alpha dt_L / 2) (E-L2); rho_mode 'uniform' draws rho ~ U(0, 1) per sample and pick after e3
    (the literal reading). eta3 is AR(1) with rho^2 (A-L5) or white (eta3_mode 'white').
    """
    return _FactorDraws(config, model, seed).draw(n_load)


UNBOUNDED_SAMPLES = 2**62  # LoadGenerator.n_load of an unbounded run: never reached (3.7e7 years at 0.25 ms)
STREAM_CHUNK_SAMPLES = 4000  # load samples per chunk of an unbounded run (A-N5s): 1 s at dt_L = 0.25 ms


class FactorStream:
    """The pick factors of an unbounded run, drawn chunk by chunk (A-N5s, docs/model.md).

    A-N5s: chunk k covers load samples k*C .. (k+1)*C - 1 (C = `chunk`, 4000 by default) and draws e1, e2, e3
    of shape (C, n_picks) in that order (rho_mode 'uniform': then rho) from the one default_rng(seed); the
    AR(1) recursions of E-L2 and A-L5 continue from the last sample of chunk k - 1 (only sample 0 of the run
    starts them, xi[0] = eta[0]). The factors depend on the seed and C only, never on the block sizes asked
    for. Chunk 0 equals the finite batch of C samples (A-N5). Reading is forward only: chunks that end before
    the first sample asked for are dropped, so at most ceil(count / C) + 1 chunks are held.
    """

    def __init__(
        self,
        config: TwinConfig,
        model: LoadModel,
        seed: int | list[int],
        chunk: int = STREAM_CHUNK_SAMPLES,
        regime: FactorRegime | None = None,
    ) -> None:
        if chunk < 1:
            raise ValueError(f"chunk = {chunk}: expected at least 1 load sample")
        self.chunk = chunk
        self._draws = _FactorDraws(config, model, seed, regime)
        self._held: deque[tuple[int, PickFactors]] = deque()  # (first sample, factors) of each chunk held
        self._next_first = 0  # first sample of the next chunk to draw

    @property
    def held_samples(self) -> int:
        """Load samples currently held in memory (whole chunks)."""
        return len(self._held) * self.chunk

    @property
    def oldest(self) -> int:
        """The first sample still held (or the next one to draw): earlier ones cannot be read any more."""
        return self._held[0][0] if self._held else self._next_first

    def window(self, first: int, stop: int) -> PickFactors:
        """The factors of samples first .. stop-1 (ValueError for samples already dropped)."""
        if first < self.oldest:
            raise ValueError(f"load samples from {first} were dropped (the stream keeps samples from {self.oldest} on)")
        while self._next_first < stop:  # the recursions run in order: every chunk up to `stop` is drawn
            self._held.append((self._next_first, self._draws.draw(self.chunk)))
            self._next_first += self.chunk
        while self._held and self._held[0][0] + self.chunk <= first:
            self._held.popleft()
        parts = [
            (f.z[max(first - start, 0) : stop - start], f.y[max(first - start, 0) : stop - start])
            for start, f in self._held
            if start < stop and start + self.chunk > first
        ]
        if len(parts) == 1:
            return PickFactors(z=parts[0][0], y=parts[0][1])
        if not parts:
            empty = np.empty((0, self._draws.n_picks), dtype=np.float32)
            return PickFactors(z=empty, y=empty.copy())
        return PickFactors(z=np.concatenate([p[0] for p in parts]), y=np.concatenate([p[1] for p in parts]))


def operating_schedule(config: TwinConfig, model: LoadModel | None = None) -> OperatingSchedule:
    """A run's OperatingSchedule at the condition's point, with the load model's geometry (S-O4, S-O5)."""
    model = load_model(config) if model is None else model
    return OperatingSchedule(config, mean_engaged_cosine_sum(model.layout, radius_weighted=True),
                             model.layout.mean_radius)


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

    def __init__(
        self,
        config: TwinConfig,
        seed: int,
        duration: float,
        random: bool = True,
        schedule: OperatingSchedule | None = None,
    ) -> None:
        """duration: total simulated time in s (warm-up included); loads cover [0, duration] at load.dt.

        duration = inf: an unbounded run, its factors streamed chunk by chunk (FactorStream, A-N5s); a finite
        one draws them all at once (A-N5). random=False drives the model with the mean pick loads (all 1).
        schedule: the run's operating points (S-O5; a scenario, or changes added while it runs); None: the
        condition's point, changes may be added to `self.schedule` before the blocks they concern.
        """
        self.config = config
        self.seed = seed
        self.model = load_model(config)
        self.schedule = schedule if schedule is not None else operating_schedule(config, self.model)
        self._regimes: dict[int, FactorStream] = {}  # factor streams of the regimes after the first change
        self.period = config.load.dt
        self.unbounded = math.isinf(duration)
        self.n_load = UNBOUNDED_SAMPLES if self.unbounded else round(duration / self.period) + 1
        self.factors: PickFactors | None = None  # the whole run's factors (finite random runs)
        self.stream: FactorStream | None = None  # unbounded random runs
        if random and self.unbounded:
            self.stream = FactorStream(config, self.model, seed)
        elif random:
            self.factors = generate_factors(config, self.model, self.n_load, seed)
        self.next_index = 0
        self._law = pick_law(self.model)
        self._picks = pick_arrays(self.model.layout)
        self.lost_picks = LostPicks.from_config(config)  # F-P1, F-P2 (off: the factors pass untouched)
        self.impacts = PickImpacts(config, seed, random)  # S-I1..S-I5, random runs only (off: untouched)

    def _factors(self, first: int, stop: int) -> tuple[Float32Array, Float32Array]:
        """Z/Zbar and Y/Ybar of samples first .. stop-1."""
        if self.factors is not None:
            return self.factors.z[first:stop], self.factors.y[first:stop]
        if self.stream is not None:
            window = self.stream.window(first, stop)
            return window.z, window.y
        ones = np.ones((stop - first, self.model.layout.n_picks), dtype=np.float32)  # the mean loads
        return ones, ones.copy()

    @property
    def finished(self) -> bool:
        """True when every load sample has been handed out."""
        return self.next_index >= self.n_load

    def _regime_factors(self, first: int, stop: int) -> tuple[Float32Array, Float32Array]:
        """The factors of samples first .. stop-1 by regime (S-O5b): the condition's before the first change,
        then each regime's own draw (default_rng([seed, regime start]), REGIME_SAMPLES per chunk)."""
        starts = self.schedule.regime_starts()
        cuts = sorted({first, stop, *(r for r in starts if first < r < stop)})
        parts: list[tuple[Float32Array, Float32Array]] = []
        for a, b in itertools.pairwise(cuts):
            owner = max((r for r in starts if r <= a), default=None)
            if owner is None or (self.factors is None and self.stream is None):
                parts.append(self._factors(a, b))
                continue
            stream = self._regimes.get(owner)
            if stream is None:
                point = self.schedule.loads(owner, owner + 1)
                regime = FactorRegime(float(point.alpha[0]), float(point.v_z[0]), float(point.v_y[0]))
                stream = FactorStream(self.config, self.model, [self.seed, owner], REGIME_SAMPLES, regime)
                self._regimes = {r: s for r, s in self._regimes.items() if r > owner - 4 * REGIME_SAMPLES}
                self._regimes[owner] = stream
            window = stream.window(a - owner, b - owner)
            parts.append((window.z, window.y))
        if len(parts) == 1:
            return parts[0]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def block(self, first: int, count: int) -> LoadBlock:
        """Samples first .. first+count-1 as a LoadBlock, head loads at nominal angles (phi_h = 0)."""
        stop = min(first + count, self.n_load)
        varying = self.schedule.varies_by(stop - 1)
        if varying:
            z, y = self._regime_factors(first, stop)
        else:
            z, y = self._factors(first, stop)
        z, y = self.lost_picks.apply(first, z, y)
        z, y = self.impacts.apply(first, z, y)  # S-I1, after the lost picks (which stay at zero)
        out = np.empty((stop - first, 4))
        engaged = np.empty(stop - first, dtype=np.uint16)
        if varying:  # S-O5: the point of each sample, at the angles Theta(t)
            window = self.schedule.window(first, stop)
            point = window.loads
            head_load_series_varying(
                window.theta, z, y, self._picks, self._law, point.z_ref, point.k_y, point.h_max, out, engaged
            )
        else:
            theta = np.asarray(self.model.kin.omega * (np.arange(first, stop) * self.period), dtype=np.float64)
            head_load_series(theta, z, y, self._picks, self._law, out, engaged)
        return LoadBlock(
            first,
            self.period,
            out[:, 0].copy(),
            out[:, 1].copy(),
            out[:, 2].copy(),
            out[:, 3].copy(),
            engaged,
            z,
            y,
        )

    def next_block(self, count: int) -> LoadBlock:
        """The next `count` samples (fewer at the end of the run)."""
        block = self.block(self.next_index, count)
        self.next_index += len(block)
        return block
