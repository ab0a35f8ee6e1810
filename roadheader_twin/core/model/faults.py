"""Injectable faults (docs/faults.md, tags F-*): which are on, and the pieces of each that act on the model.

* Bearing wear (F-W1..F-W4): the clearance gamma_0 of one bearing grows from `onset` (clearance_at).
* Local race defect (F-D1..F-D7): a dent of `depth` over `width_deg` in one race; a roller whose angle lies
  over it loses that much contact deflection in eq 17 (dent_depth). Outer race fixed in space, inner race
  turning with the spindle (E-M2).
* Lost picks (F-P1, F-P2): the picks' random factors Z_i/Zbar_i and Y_i/Ybar_i are zero from `onset`
  (LostPicks.apply), so they cut nothing (eqs 9-12).
* Head unbalance (F-U1..F-U3): a force m e w^2 on the head, turning with it (unbalance_force).
* Spline wear (F-S1..F-S3): k_gc (1 - kgc_loss) and eps_gc grown by the fault's eps_gc (A-S2).

A fault is off when its severity is zero (or no picks are listed); an off fault leaves every number of the
healthy run untouched (tests in test/faults). No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import BearingConfig, FaultsConfig, TwinConfig
from roadheader_twin.core.model.jit import jit_inline
from roadheader_twin.core.model.kernel_inputs import (
    COSINE,
    INNER,
    NO_BEARING,
    OUTER,
    RECTANGULAR,
    BearingWear,
    FaultInputs,
    RaceDent,
    SplineWear,
    Unbalance,
)

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]

FAULT_KINDS = ("bearing_wear", "race_defect", "lost_picks", "unbalance", "spline_wear")


def bearing_config(config: TwinConfig, name: str) -> BearingConfig:
    """bearings.b1 or bearings.b2."""
    bearing: BearingConfig = getattr(config.bearings, name)
    return bearing


def active_faults(config: TwinConfig) -> tuple[str, ...]:
    """The kinds of fault with a non-zero severity, in FAULT_KINDS order."""
    f = config.faults
    wear_base = bearing_config(config, f.bearing_wear.bearing).clearance
    on = {
        "bearing_wear": f.bearing_wear.clearance_rate > 0.0 or f.bearing_wear.clearance_final > wear_base,
        "race_defect": f.race_defect.depth > 0.0,
        "lost_picks": bool(f.lost_picks.picks),
        "unbalance": f.unbalance.mass_eccentricity > 0.0,
        "spline_wear": f.spline_wear.kgc_loss > 0.0 or f.spline_wear.eps_gc > 0.0,
    }
    return tuple(kind for kind in FAULT_KINDS if on[kind])


def onset_of(faults: FaultsConfig, kind: str) -> float:
    """The onset time in s of fault `kind`."""
    onset: float = getattr(faults, kind).onset
    return onset


@jit_inline
def clearance_at(base: float, rate: float, final: float, onset: float, t: float) -> float:
    """Clearance in m at sim time t (F-W2, F-W3): base before onset; then base + rate (t - onset), capped at
    final when final > base; with rate 0 a step to final (if final > base). Never below base (wear only
    opens a bearing)."""
    if t < onset:
        return base
    if rate > 0.0:
        grown = base + rate * (t - onset)
        return min(grown, final) if final > base else grown
    return max(base, final)


@jit_inline
def dent_depth(rel: float, half_width: float, depth: float, profile: int) -> float:
    """Depth in m of the dent at angle `rel` (rad) from its centre, `rel` wrapped to (-pi, pi] (F-D3, F-D6).

    rectangular: depth over |rel| <= half_width; cosine: depth (1 + cos(pi rel / half_width)) / 2 there.
    The dent depends on angles only (A-N3), never on the journal displacement, so the Hertz tangent of
    eq 21 keeps its form: dF/dq = 1.5 k_c sqrt(delta) with the reduced delta."""
    if abs(rel) > half_width:
        return 0.0
    if profile == RECTANGULAR:
        return depth
    return 0.5 * depth * (1.0 + math.cos(math.pi * rel / half_width))


@jit_inline
def wrap_angle(angle: float) -> float:
    """angle in rad wrapped to (-pi, pi]."""
    two_pi = 2.0 * math.pi
    wrapped = angle - two_pi * math.floor((angle + math.pi) / two_pi)  # in [-pi, pi)
    return math.pi if wrapped == -math.pi else wrapped


@jit_inline
def unbalance_force(mass_eccentricity: float, omega: float, head_angle: float) -> tuple[float, float]:
    """(F_x, F_y) in N on the head of an eccentric mass m e at head angle `head_angle` (rad): m e w^2 along
    (cos, sin) of that angle (F-U1). The nominal w is used: the speed perturbation phi_h' is ~1e-3 w."""
    magnitude = mass_eccentricity * omega * omega
    return magnitude * math.cos(head_angle), magnitude * math.sin(head_angle)


@dataclass(frozen=True)
class LostPicks:
    """The lost-pick fault of a run: these picks' factors are zero from load sample `first_lost` (F-P1, F-P2)."""

    picks: tuple[int, ...]
    first_lost: int  # first load sample index n with n * load.dt >= onset

    @classmethod
    def from_config(cls, config: TwinConfig) -> LostPicks:
        """The fault as configured (no picks: off)."""
        fault = config.faults.lost_picks
        first = math.ceil(fault.onset / config.load.dt - 1e-9)
        return cls(tuple(sorted(set(fault.picks))), max(first, 0))

    @property
    def active(self) -> bool:
        """True if any pick is lost."""
        return bool(self.picks)

    def apply(self, first_index: int, z: Float32Array, y: Float32Array) -> tuple[Float32Array, Float32Array]:
        """The factors of load samples first_index.. with the lost picks zeroed from `first_lost` on.

        The inputs are returned as they are when nothing changes (healthy runs stay bit-identical) and copied
        otherwise; zeroing twice gives the same (the load generator and the rotor simulator may both apply it)."""
        start = self.first_lost - first_index
        if not self.picks or start >= z.shape[0]:
            return z, y
        z, y = z.copy(), y.copy()
        rows = slice(max(start, 0), None)
        cols = list(self.picks)
        z[rows, cols] = 0.0
        y[rows, cols] = 0.0
        return z, y


def fault_inputs(config: TwinConfig, defect_angle: float) -> FaultInputs:
    """The in-kernel faults of `config` (kernel_inputs.FaultInputs); defect_angle: the dent centre in rad (F-D5
    resolved, `auto` by signatures.defect_angle). Faults that are off get the values that leave the kernel's
    healthy arithmetic untouched (bearing row -1, zero severities)."""
    f = config.faults
    on = active_faults(config)
    w, d, u, s = f.bearing_wear, f.race_defect, f.unbalance, f.spline_wear
    return FaultInputs(
        wear=BearingWear(
            bearing=FAULT_BEARING_ROW[w.bearing] if "bearing_wear" in on else NO_BEARING,
            rate=float(w.clearance_rate),
            final=float(w.clearance_final),
            onset=float(w.onset),
        ),
        dent=RaceDent(
            bearing=FAULT_BEARING_ROW[d.bearing] if "race_defect" in on else NO_BEARING,
            race=INNER if d.race == "inner" else OUTER,
            depth=float(d.depth),
            half_width=0.5 * math.radians(d.width_deg),
            angle=float(defect_angle),
            profile=COSINE if d.profile == "cosine" else RECTANGULAR,
            onset=float(d.onset),
        ),
        unbalance=Unbalance(float(u.mass_eccentricity), math.radians(u.angle_deg), float(u.onset)),
        spline=SplineWear(float(s.kgc_loss), float(s.eps_gc), float(s.onset)),
    )


FAULT_BEARING_ROW = {"b1": 0, "b2": 1}  # row of the bearing in the kernel's bearing table (A-B2)


@jit_inline
def bearing_faults_on(faults: FaultInputs) -> bool:
    """True if a fault changes a roller gap (wear or dent on some bearing row): the kernel then recomputes
    the gaps at every step; otherwise they stay the healthy gamma_0 set once."""
    return bool(faults.wear.bearing >= 0 or faults.dent.bearing >= 0)


@jit_inline
def force_faults_on(faults: FaultInputs) -> bool:
    """True if a fault changes F or K(t) (head unbalance, spline wear): the kernel then calls their hooks at
    every step; otherwise they would leave every number as it is (add_unbalance, spline_delta)."""
    spline = faults.spline
    return bool(faults.unbalance.mass_eccentricity > 0.0 or spline.kgc_loss > 0.0 or spline.d_eps > 0.0)


@jit_inline
def roller_gaps(
    faults: FaultInputs,
    bearing: int,
    clearance: float,
    cage: float,
    spin: float,
    t: float,
    start: int,
    stop: int,
    gaps: FloatArray,
) -> None:
    """gaps[start:stop] = the clearance each roller of bearing row `bearing` sees at time t (s) (eq 17 + F-*).

    clearance: the healthy gamma_0 (m); cage: the cage angle ratio (w t + phi_j) (rad, A-N3); spin: the inner
    ring's angle w t + phi_j (rad). Bearing wear replaces gamma_0 by clearance_at(...) (F-W*); a dent adds its
    depth to the gap of a roller over it (F-D*): outer race at faults.dent.angle in space, inner race at
    that angle + spin. Healthy: every gap is exactly `clearance`."""
    wear, dent = faults.wear, faults.dent
    gap = clearance
    if wear.bearing == bearing:
        gap = clearance_at(clearance, wear.rate, wear.final, wear.onset, t)
    for i in range(start, stop):
        gaps[i] = gap
    if dent.bearing == bearing and t >= dent.onset:
        centre = dent.angle + (spin if dent.race == INNER else 0.0)
        pitch = 2.0 * math.pi / (stop - start)
        half, depth, profile = dent.half_width, dent.depth, dent.profile
        for i in range(start, stop):
            rel = wrap_angle(cage + pitch * (i - start) - centre)  # roller angle alpha_i of eq 16 from the centre
            gaps[i] = gap + dent_depth(rel, half, depth, profile)


@jit_inline
def add_unbalance(
    unbalance: Unbalance, omega: float, t: float, head_angle: float, fext: FloatArray, x_dof: int, y_dof: int
) -> None:
    """Add m e w^2 (cos, sin)(head angle + F-U2 angle) to fext on the head's x, y DOFs from the onset (F-U1)."""
    me = unbalance.mass_eccentricity
    if me > 0.0 and t >= unbalance.onset:
        fx, fy = unbalance_force(me, omega, head_angle + unbalance.angle)
        fext[x_dof] += fx
        fext[y_dof] += fy


@jit_inline
def worn_spline(kgc_loss: float, eps_gc: float, d_eps: float) -> tuple[float, float]:
    """The worn spline's stiffness factor 1 - kgc_loss and mesh modulation depth eps_gc + d_eps (F-S1, F-S2):
    worn, the coupling is k_gc (1 - loss) (1 + (eps_gc + d_eps) cos(z (w t + phi_2))). The one formula of the
    kernel (spline_delta) and the analytic signatures (model/signatures.py)."""
    return 1.0 - kgc_loss, eps_gc + d_eps


@jit_inline
def spline_delta(spline: SplineWear, kgc: float, eps_gc: float, mesh: float, t: float, healthy: float) -> float:
    """K(t) - K of the spline coupling in N*m/rad: `healthy` (k_gc eps_gc cos, A-S2) before the onset; after
    it k_gc [(1 - loss)(1 + (eps_gc + d_eps) cos) - 1] (F-S1, F-S2), the worn k_gc(t) less the constant K."""
    loss, deps = spline.kgc_loss, spline.d_eps
    worn = (loss > 0.0 or deps > 0.0) and t >= spline.onset
    factor, eps = worn_spline(loss, eps_gc, deps)
    delta: float = kgc * (factor * (1.0 + eps * mesh) - 1.0) if worn else healthy
    return delta
