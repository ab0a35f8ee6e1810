"""Analytic fault signatures from the model's radii, speed and linearisation (docs/faults.md). No ROS.

* Race defects (F-D*): with the outer ring fixed and the inner ring turning with the spindle (E-M2) the cage
  turns at f_c = f_r r/(R + r) (eq 15, A-B1), so a roller passes a point of the outer race at
  BPFO = N_b f_c and a point of the inner race at BPFI = N_b (f_r - f_c); an inner-race dent passes the load
  zone once per revolution, so BPFI is modulated by f_r (sidebands BPFI +- k f_r).
* Head unbalance (F-U*): a force m e w^2 turning at 1 x f_r; the head's response is that force through the
  receptance H(w) = (K_lin - w^2 M + i w C)^-1 of the rotor linearised at the mean-load equilibrium
  (model.modes: bearings by their cage-averaged tangent, A-D1).
* Lost picks (F-P*): the missing pick's mean force is a pulse once per revolution; its 1 x f_r Fourier
  component through the same receptance.
* Spline wear (F-S*): the mesh modulation eps k_gc cos(z (w t + phi_2)) acting on the mean twist
  Mbar / k_gc is a torque eps Mbar at f_m (A-S2, first order in eps), between phi_2 and phi_h; lines f_m and
  f_m +- k f_r (the load torque's orders modulate it).
* Bearing wear (F-W*): a larger clearance loads fewer rollers, the cage-averaged tangent falls, and the modes
  dominated by that bearing's mass go down (model.modes with the worn clearance, damping kept).
"""

from __future__ import annotations

import cmath
import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import BearingConfig, TwinConfig
from roadheader_twin.core.model.bearing import make_bearing
from roadheader_twin.core.model.bearing_frequencies import defect_frequencies
from roadheader_twin.core.model.coupling import add_coupling
from roadheader_twin.core.model.faults import active_faults, bearing_config, worn_spline
from roadheader_twin.core.model.loads import head_loads
from roadheader_twin.core.model.modes import Mode, linearised_stiffness, modal_analysis
from roadheader_twin.core.model.rotor import Rotor, build_rotor

ComplexArray = npt.NDArray[np.complex128]
XH, YH, X1, Y1, X2, Y2, PHI2, PHIH = 6, 7, 0, 1, 3, 4, 5, 8  # eq 22
BEARING_DOFS = {"b1": (X1, Y1), "b2": (X2, Y2)}  # A-B2


def rotation_hz(config: TwinConfig) -> float:
    """f_r in Hz (E-T5)."""
    return config.drive.speed_rpm / 60.0


def cage_ratio(bearing: BearingConfig) -> float:
    """r / (R + r) (eq 15, E-M2, A-B1)."""
    return bearing.inner_radius / (bearing.inner_radius + bearing.outer_radius)


def cage_hz(bearing: BearingConfig, f_r: float) -> float:
    """Cage (fundamental train) frequency in Hz with the outer ring fixed."""
    return cage_ratio(bearing) * f_r


def bpfo_hz(bearing: BearingConfig, f_r: float) -> float:
    """Ball (roller) pass frequency of the outer race, N_b f_c, in Hz (= the varying-compliance line, A-B1)."""
    return defect_frequencies(bearing.n_rollers, cage_ratio(bearing), f_r).bpfo


def bpfi_hz(bearing: BearingConfig, f_r: float) -> float:
    """Roller pass frequency of the inner race, N_b (f_r - f_c), in Hz."""
    return defect_frequencies(bearing.n_rollers, cage_ratio(bearing), f_r).bpfi


def bsf_hz(bearing: BearingConfig, f_r: float) -> float:
    """Roller spin frequency relative to the cage in Hz (see `defect_frequencies`)."""
    return defect_frequencies(bearing.n_rollers, cage_ratio(bearing), f_r).bsf


@dataclass(frozen=True)
class FaultLine:
    """A spectral line a configured fault adds: frequency in Hz, label (e.g. `BPFO b2`), fault kind."""

    frequency_hz: float
    label: str
    fault: str


def _k(k: int) -> str:
    return "" if k == 1 else f"{k}·"


def fault_lines(
    config: TwinConfig, *, harmonics: int = 3, sidebands: int = 2, mesh_sidebands: int = 3
) -> tuple[FaultLine, ...]:
    """The lines of the faults that are on in `config` (none for a healthy configuration)."""
    f_r = rotation_hz(config)
    on = active_faults(config)
    lines: list[FaultLine] = []
    if "race_defect" in on:
        d = config.faults.race_defect
        bearing = bearing_config(config, d.bearing)
        if d.race == "outer":
            f_d = bpfo_hz(bearing, f_r)
            lines += [FaultLine(n * f_d, f"{_k(n)}BPFO {d.bearing}", "race_defect") for n in range(1, harmonics + 1)]
        else:
            f_d = bpfi_hz(bearing, f_r)
            for n in range(1, harmonics + 1):
                lines.append(FaultLine(n * f_d, f"{_k(n)}BPFI {d.bearing}", "race_defect"))
                for k in range(1, sidebands + 1):
                    lines.append(FaultLine(n * f_d + k * f_r, f"{_k(n)}BPFI {d.bearing}+{_k(k)}f_r", "race_defect"))
                    lines.append(FaultLine(n * f_d - k * f_r, f"{_k(n)}BPFI {d.bearing}−{_k(k)}f_r", "race_defect"))
    if "unbalance" in on:
        lines.append(FaultLine(f_r, "1×f_r unbalance", "unbalance"))
    if "lost_picks" in on:
        lines.append(FaultLine(f_r, "1×f_r lost pick", "lost_picks"))
    if "spline_wear" in on:
        f_m = config.rotor.spline_teeth * f_r
        lines.append(FaultLine(f_m, "f_m spline wear", "spline_wear"))
        for k in range(1, mesh_sidebands + 1):
            lines.append(FaultLine(f_m + k * f_r, f"f_m+{_k(k)}f_r spline wear", "spline_wear"))
            lines.append(FaultLine(f_m - k * f_r, f"f_m−{_k(k)}f_r spline wear", "spline_wear"))
    return tuple(ln for ln in lines if ln.frequency_hz > 0.0)


def receptance(rotor: Rotor, omega: float, stiffness: npt.NDArray[np.float64] | None = None) -> ComplexArray:
    """H(w) = (K_lin - w^2 M + i w C)^-1 (9 x 9, m/N and rad/(N m)) of the linearised rotor at w rad/s."""
    k = linearised_stiffness(rotor) if stiffness is None else stiffness
    dynamic = k - omega * omega * np.diag(rotor.mass) + 1j * omega * rotor.damping
    return np.asarray(np.linalg.inv(dynamic), dtype=np.complex128)


@dataclass(frozen=True)
class LineResponse:
    """A forced line: frequency (Hz), force amplitude (N or N*m), complex displacement amplitudes (9,)
    (x(t) = Re(q e^{i w t})) and acceleration amplitudes |w^2 q| (9,)."""

    frequency_hz: float
    force: float
    displacement: ComplexArray
    acceleration: npt.NDArray[np.float64]


def _response(rotor: Rotor, frequency_hz: float, force: float, load: ComplexArray) -> LineResponse:
    omega = 2.0 * math.pi * frequency_hz
    q = receptance(rotor, omega) @ load
    return LineResponse(frequency_hz, force, q, np.abs(omega * omega * q))


def unbalance_response(config: TwinConfig, rotor: Rotor | None = None) -> LineResponse:
    """The head's 1 x f_r response to m e w^2 turning with it (F-U1): force (cos, sin) of the head angle."""
    rotor = rotor if rotor is not None else build_rotor(config)
    u = config.faults.unbalance
    omega = rotor.omega
    force = u.mass_eccentricity * omega * omega
    phase = cmath.exp(1j * math.radians(u.angle_deg))
    load = np.zeros(9, dtype=np.complex128)
    load[XH], load[YH] = force * phase, -1j * force * phase  # F_x = F cos(wt + a), F_y = F sin(wt + a)
    return _response(rotor, rotation_hz(config), force, load)


def lost_pick_response(config: TwinConfig, rotor: Rotor | None = None, samples: int = 7200) -> LineResponse:
    """The 1 x f_r response to the mean force the lost picks no longer apply (F-P1); force = |dR| at 1 x f_r."""
    rotor = rotor if rotor is not None else build_rotor(config)
    model = rotor.loads
    theta = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
    ones = np.ones((samples, model.layout.n_picks))
    lost = ones.copy()
    lost[:, list(config.faults.lost_picks.picks)] = 0.0
    ra0, rb0, _, _, _ = head_loads(model, theta, ones, ones)
    ra1, rb1, _, _, _ = head_loads(model, theta, lost, lost)
    basis = np.exp(-1j * theta) * 2.0 / samples  # x(t) = Re(X e^{i theta}), theta = w t (phi_h ~ 0)
    load = np.zeros(9, dtype=np.complex128)
    load[XH] = np.sum((rb1 - rb0) * basis)  # R_b drives x_h, R_a drives y_h (eqs 29-30)
    load[YH] = np.sum((ra1 - ra0) * basis)
    force = float(np.hypot(abs(load[XH]), abs(load[YH])))
    return _response(rotor, rotation_hz(config), force, load)


def spline_mesh_response(config: TwinConfig, rotor: Rotor | None = None) -> LineResponse:
    """The f_m response to the mesh torque eps Mbar between phi_2 and phi_h (A-S2; F-S1, F-S2), first order
    in eps: the modulated stiffness acting on the mean twist Mbar / k_gc. k_gc lost lowers the mean k_gc in
    the linearisation."""
    worn = spline_worn_rotor(config, rotor)
    wear = config.faults.spline_wear
    _, eps = worn_spline(wear.kgc_loss, config.rotor.eps_gc, wear.eps_gc)
    torque = eps * worn.mean_torque
    load = np.zeros(9, dtype=np.complex128)
    load[PHI2], load[PHIH] = -torque, torque
    return _response(worn, config.rotor.spline_teeth * rotation_hz(config), torque, load)


def spline_worn_rotor(config: TwinConfig, rotor: Rotor | None = None) -> Rotor:
    """The rotor with k_gc (1 - kgc_loss) in K (damping kept: wear does not change c_gc)."""
    rotor = rotor if rotor is not None else build_rotor(config)
    loss = config.faults.spline_wear.kgc_loss
    if loss == 0.0:
        return rotor
    factor, _ = worn_spline(loss, config.rotor.eps_gc, config.faults.spline_wear.eps_gc)
    delta = rotor.kgc * factor - rotor.kgc
    k = rotor.stiffness.copy()
    add_coupling(k, PHI2, PHIH, delta)
    return dataclasses.replace(rotor, stiffness=k, kgc=rotor.kgc + delta)


def worn_rotor(config: TwinConfig, clearance: float, rotor: Rotor | None = None) -> Rotor:
    """The rotor with the worn bearing's clearance set to `clearance` m (damping kept, A-D1 at the healthy
    clearance: wear does not change c_j)."""
    rotor = rotor if rotor is not None else build_rotor(config)
    name = config.faults.bearing_wear.bearing
    cfg = dataclasses.replace(bearing_config(config, name), clearance=clearance)
    worn = make_bearing(cfg, config.bearings.kc_scale)
    bearings = (worn, rotor.bearings[1]) if name == "b1" else (rotor.bearings[0], worn)
    return dataclasses.replace(rotor, bearings=bearings)


def bearing_modes(config: TwinConfig, clearance: float, rotor: Rotor | None = None) -> tuple[Mode, ...]:
    """The linearised modes dominated by the worn bearing's mass (x_j, y_j) at `clearance` m."""
    name = config.faults.bearing_wear.bearing
    dofs = {"b1": ("x1", "y1"), "b2": ("x2", "y2")}[name]
    modes = modal_analysis(worn_rotor(config, clearance, rotor)).modes
    return tuple(m for m in modes if m.dominant_dof in dofs)


def load_zone_angle(config: TwinConfig, bearing: str, rotor: Rotor | None = None) -> float:
    """Centre of the load zone of `bearing` in rad (CCW from +x): the direction of the force its journal puts on
    the rollers at the mean-load equilibrium (eq 17, cage-averaged), F-D5's `auto`. That force follows the
    journal's deflection relative to its outer ring, on the shell when the shell is on (S-H2), not the journal's
    displacement: the shell moves with the whole rotor."""
    rotor = rotor if rotor is not None else build_rotor(config)
    fx, fy = rotor.equilibrium.bearing_load(rotor.dofs.bearings_lateral(), {"b1": 0, "b2": 1}[bearing])
    return math.atan2(fy, fx)
