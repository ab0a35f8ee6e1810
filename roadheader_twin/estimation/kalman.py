"""Joint input-state estimation: the augmented Kalman filter of Lourens et al. (MSSP 27, 2012) with a leaky
random-walk force model, in its steady state, and its Rauch-Tung-Striebel smoother (docs/estimation.md, X-K1..X-K5).

Augmented state s = [x, u]: x the linear model's states (statespace.LinearModel), u the head-load deviation
[Fx, Fy, M] from the mean. Transition (X-K1):
    x_{k+1} = A_d x_k + B_d u_k + w_k,    u_{k+1} = phi u_k + eta_k,   phi = exp(-2 pi f_leak dt)
Measurement y_k = C x_k + D u_k + v_k (the accelerations of the measured channels). A pure random walk
(phi = 1) is not detectable from accelerations: a constant force with its static deflection gives no
acceleration (X-K2, observability.py); the leak makes the pair detectable, so the Riccati equation has its
stabilising solution, and bounds the low-frequency drift below f_leak. The model is time-invariant and the
noises stationary, so the filter runs with its steady-state gain (X-K3) - the limit the time-varying filter
reaches after a few time constants - and every estimate's covariance is the steady-state (filtered or smoothed)
covariance. Offline the whole record is smoothed (X-K4); online a fixed lag (X-K5) is smoothed per block.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import scipy.linalg

from roadheader_twin.core.model.jit import jit
from roadheader_twin.estimation.statespace import LinearModel

FloatArray = npt.NDArray[np.float64]

REGULARISATION = 1e-9  # process noise added to every scaled state (1 = its open-loop stationary variance)


@dataclass(frozen=True)
class Tuning:
    """The force model and noise covariances of the filter (docs/estimation.md, X-K1, X-K6).

    Per load component (Fx, Fy in N, M in N*m) the deviation from the mean is a broadband leaky random walk
    (stationary std broadband_std, corner leak_hz) plus a narrow-band process at harmonic_hz (the pick
    pattern's line, helices x f_r; std harmonic_std, damping ratio harmonic_damping; harmonic_hz 0: none).
    noise_std: (n_out,) measurement noise std per channel; state_std: process noise on the states as the
    state response to force increments of state_std times their size (model error)."""

    broadband_std: FloatArray = field(repr=False)
    noise_std: FloatArray = field(repr=False)
    leak_hz: float = 20.0
    harmonic_hz: float = 0.0
    harmonic_std: FloatArray = field(default_factory=lambda: np.zeros(3), repr=False)
    harmonic_damping: float = 0.02
    state_std: float = 0.05


@dataclass(frozen=True)
class ForceModel:
    """The force model's states xi: xi_{k+1} = A xi_k + eta (covariance Q), u = G xi (X-K1, X-K6)."""

    a: FloatArray = field(repr=False)
    g: FloatArray = field(repr=False)
    q: FloatArray = field(repr=False)


def force_model(tuning: Tuning, dt: float, m: int = 3) -> ForceModel:
    """Broadband states first (one per component), then (cos, sin) pairs of the narrow-band line."""
    phi = math.exp(-2.0 * math.pi * tuning.leak_hz * dt)
    blocks_a = [phi * np.eye(m)]
    blocks_q = [np.diag(tuning.broadband_std**2 * (1.0 - phi * phi))]
    g = [np.eye(m)]
    if tuning.harmonic_hz > 0.0:
        w = 2.0 * math.pi * tuning.harmonic_hz * dt
        rho = math.exp(-tuning.harmonic_damping * 2.0 * math.pi * tuning.harmonic_hz * dt)
        rot = rho * np.array([[math.cos(w), -math.sin(w)], [math.sin(w), math.cos(w)]])
        for j in range(m):
            blocks_a.append(rot)
            blocks_q.append(np.eye(2) * float(tuning.harmonic_std[j]) ** 2 * (1.0 - rho * rho))
            pick = np.zeros((m, 2))
            pick[j, 0] = 1.0
            g.append(pick)
    return ForceModel(scipy.linalg.block_diag(*blocks_a), np.hstack(g), scipy.linalg.block_diag(*blocks_q))


def augmented(model: LinearModel, forces: ForceModel) -> tuple[FloatArray, FloatArray]:
    """(A_a, C_a) of the augmented system s = [x, xi] (X-K1)."""
    n = model.b_d.shape[0]
    nf = forces.a.shape[0]
    a = np.zeros((n + nf, n + nf))
    a[:n, :n] = model.a_d
    a[:n, n:] = model.b_d @ forces.g
    a[n:, n:] = forces.a
    c = np.hstack([model.c, model.d @ forces.g])
    return a, c


def process_covariance(model: LinearModel, forces: ForceModel, state_std: float) -> FloatArray:
    """Q: the force model's and a model-error noise on the states (the state response to force increments
    of state_std times their size)."""
    n = model.b_d.shape[0]
    nf = forces.a.shape[0]
    q = np.zeros((n + nf, n + nf))
    q[n:, n:] = forces.q
    q_u = forces.g @ forces.q @ forces.g.T
    q[:n, :n] = state_std**2 * (model.b_d @ q_u @ model.b_d.T)
    return q


@dataclass(frozen=True)
class SteadyFilter:
    """Augmented matrices, steady-state gains and covariances (X-K3, X-K4)."""

    a: FloatArray = field(repr=False)  # (ns, ns) augmented transition
    c: FloatArray = field(repr=False)  # (n_out, ns)
    gain: FloatArray = field(repr=False)  # (ns, n_out) Kalman gain K
    smoother_gain: FloatArray = field(repr=False)  # (ns, ns) RTS gain J = P_f A^T P_p^-1
    p_pred: FloatArray = field(repr=False)  # prior covariance
    p_filt: FloatArray = field(repr=False)  # posterior covariance
    p_smooth: FloatArray = field(repr=False)  # steady-state smoothed covariance
    n_x: int  # states of the linear model; the force model's are s[n_x:]
    force_map: FloatArray = field(repr=False)  # G: u = G s[n_x:]

    @property
    def n_states(self) -> int:
        """Size of the augmented state."""
        return int(self.a.shape[0])

    def forces(self, states: FloatArray) -> FloatArray:
        """The load deviations u (..., 3) of augmented states (..., ns)."""
        return np.asarray(states[..., self.n_x:] @ self.force_map.T, dtype=np.float64)

    def force_covariance(self, covariance: FloatArray) -> FloatArray:
        """G P_xi G^T (3, 3) of an augmented covariance."""
        p = covariance[self.n_x:, self.n_x:]
        return np.asarray(self.force_map @ p @ self.force_map.T, dtype=np.float64)


def steady_filter(model: LinearModel, tuning: Tuning) -> SteadyFilter:
    """Solve the filter's discrete Riccati equation and the smoother's Lyapunov equation."""
    forces = force_model(tuning, model.dt, model.b_d.shape[1])
    a, c = augmented(model, forces)
    q = process_covariance(model, forces, tuning.state_std)
    r = np.diag(tuning.noise_std**2)
    # solved in states scaled to their open-loop stationary std: metres, m/s and newtons differ by 1e9
    scale = np.sqrt(np.maximum(np.diag(scipy.linalg.solve_discrete_lyapunov(a, q)), 1e-300))
    a_s = a * scale[None, :] / scale[:, None]
    q_s = q / np.outer(scale, scale) + REGULARISATION * np.eye(q.shape[0])  # every state a little noise
    p_scaled = scipy.linalg.solve_discrete_are(a_s.T, (c * scale[None, :]).T, q_s, r)
    p_pred = p_scaled * np.outer(scale, scale)
    p_pred = 0.5 * (p_pred + p_pred.T)
    s = c @ p_pred @ c.T + r
    gain = scipy.linalg.solve(s, c @ p_pred, assume_a="pos").T
    p_filt = p_pred - gain @ c @ p_pred
    p_filt = 0.5 * (p_filt + p_filt.T)
    p_pred_s = p_pred / np.outer(scale, scale)
    p_filt_s = p_filt / np.outer(scale, scale)
    j_s = scipy.linalg.solve(p_pred_s, a_s @ p_filt_s, assume_a="sym").T  # J = P_f A^T P_p^-1 (scaled)
    p_smooth_s = scipy.linalg.solve_discrete_lyapunov(j_s, p_filt_s - j_s @ p_pred_s @ j_s.T)
    smoother_gain = j_s * scale[:, None] / scale[None, :]
    p_smooth = p_smooth_s * np.outer(scale, scale)
    p_smooth = 0.5 * (p_smooth + p_smooth.T)
    return SteadyFilter(a, c, gain, smoother_gain, p_pred, p_filt, p_smooth, model.b_d.shape[0], forces.g)


@jit
def run_filter(a: FloatArray, c: FloatArray, gain: FloatArray, y: FloatArray, s0: FloatArray,
               pred: FloatArray, filt: FloatArray) -> None:
    """Steady-state filter over y (n, n_out) from the prior s0: pred[k] the prior, filt[k] the posterior."""
    s = s0.copy()
    ns = s.shape[0]
    for k in range(y.shape[0]):
        pred[k] = s
        innovation = y[k] - c @ s
        post = s + gain @ innovation
        filt[k] = post
        s = np.zeros(ns)
        s += a @ post


@jit
def run_smoother(a: FloatArray, j: FloatArray, pred: FloatArray, filt: FloatArray, end: FloatArray,
                 out: FloatArray) -> None:
    """RTS pass backwards: out[k] = filt[k] + J (out[k+1] - A filt[k]), with out[n-1] = end (X-K4)."""
    n = filt.shape[0]
    nxt = end.copy()
    out[n - 1] = nxt
    for k in range(n - 2, -1, -1):
        cur = filt[k] + j @ (nxt - a @ filt[k])
        out[k] = cur
        nxt = cur


def warm_up_kernels() -> None:
    """Compile (or load from the cache) run_filter and run_smoother on a 1-state system."""
    one = np.ones((1, 1))
    pred, filt, out = np.empty((2, 1)), np.empty((2, 1)), np.empty((2, 1))
    run_filter(one, one, one, np.zeros((2, 1)), np.zeros(1), pred, filt)
    run_smoother(one, one, pred, filt, filt[-1], out)


class Estimator:
    """The steady-state filter and smoother over blocks of measurements; keeps its state between blocks.

    feed(y) filters the block (n, n_out) and returns the smoothed states of the samples that are `lag`
    samples old or older (fixed-lag smoothing, X-K5); finish() smooths what is left. lag 0: filtered states."""

    def __init__(self, steady: SteadyFilter, lag: int) -> None:
        self.steady = steady
        self.lag = lag
        ns = steady.n_states
        self._s = np.zeros(ns)
        self._pred = np.zeros((0, ns))
        self._filt = np.zeros((0, ns))

    def _filter(self, y: FloatArray) -> None:
        n, ns = y.shape[0], self.steady.n_states
        pred = np.empty((n, ns))
        filt = np.empty((n, ns))
        run_filter(self.steady.a, self.steady.c, self.steady.gain, np.ascontiguousarray(y), self._s, pred, filt)
        self._s = self.steady.a @ filt[-1] if n else self._s
        self._pred = np.concatenate([self._pred, pred])
        self._filt = np.concatenate([self._filt, filt])

    def _smooth(self, stop: int) -> FloatArray:
        """Smoothed states of the first `stop` held samples (smoothed from the newest held one)."""
        n = self._filt.shape[0]
        if n == 0 or stop <= 0:
            return np.zeros((0, self.steady.n_states))
        out = np.empty_like(self._filt)
        run_smoother(self.steady.a, self.steady.smoother_gain, self._pred, self._filt, self._filt[-1], out)
        return np.asarray(out[:stop])

    def feed(self, y: FloatArray) -> FloatArray:
        """Filter a block; the smoothed states (m, ns) of the samples now at least `lag` old, oldest first."""
        self._filter(y)
        if self.lag == 0:
            out, self._pred, self._filt = self._filt, self._pred[:0], self._filt[:0]
            return out
        ready = self._filt.shape[0] - self.lag
        out = self._smooth(ready)
        keep = max(ready, 0)
        self._pred, self._filt = self._pred[keep:], self._filt[keep:]
        return out

    def finish(self) -> FloatArray:
        """The smoothed states of every sample still held."""
        out = self._smooth(self._filt.shape[0])
        self._pred, self._filt = self._pred[:0], self._filt[:0]
        return out


def smooth_record(steady: SteadyFilter, y: FloatArray) -> FloatArray:
    """Filter and smooth a whole record y (n, n_out): the smoothed augmented states (n, ns) (X-K4)."""
    estimator = Estimator(steady, lag=y.shape[0] + 1)
    estimator.feed(y)
    return estimator.finish()
