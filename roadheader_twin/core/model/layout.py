"""Pick layout of the cutting head and the working condition's kinematics (A-G1 to A-G6, A-L6, E-T5).

Angles follow MODEL.md's conventions: beta is the CCW angle from +x (the swing direction), the head turns CCW,
and pick i sits at beta_i(t) = beta_i0 + w t + phi_h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import TwinConfig

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Kinematics:
    """Speeds and chip geometry of a working condition."""

    omega: float  # rad/s, head speed
    f_r: float  # Hz, rotation frequency (E-T5: 55 rev/min -> 0.9167 Hz)
    f_m: float  # Hz, spline mesh frequency z * f_r (E-T5)
    v_b: float  # m/s, swing speed (E-T6)
    h_max: float  # m, largest chip thickness v_b / (2 f_r) (A-G6)


@dataclass(frozen=True)
class PickLayout:
    """Where the picks sit: initial angle beta_i0 in rad, tip radius r_i in m, axial position z_i in m."""

    beta0: FloatArray = field(repr=False)
    radius: FloatArray = field(repr=False)
    axial: FloatArray = field(repr=False)
    arc_from: float  # rad, start of the engaged arc relative to +x (A-G5)
    arc_to: float  # rad, end of the engaged arc

    @property
    def n_picks(self) -> int:
        """Number of picks (38 for the XTR260, A-G1)."""
        return int(self.beta0.shape[0])

    @property
    def mean_radius(self) -> float:
        """rbar in m, the mean pick-tip radius (0.460 m, A-L6)."""
        return float(self.radius.mean())

    def relative_angles(self, theta: float | FloatArray) -> FloatArray:
        """beta_i - arc_from wrapped to [0, 2 pi) for a head angle theta = w t + phi_h (rad)."""
        theta_arr = np.asarray(theta, dtype=np.float64)
        return np.mod(self.beta0 + theta_arr[..., None] - self.arc_from, 2.0 * math.pi)

    def engaged(self, theta: float | FloatArray) -> npt.NDArray[np.bool_]:
        """Which picks are in the rock at head angle theta (A-G5, E-L6)."""
        return self.relative_angles(theta) <= self.arc_to - self.arc_from


def kinematics(config: TwinConfig) -> Kinematics:
    """Speeds of the condition: f_r from rev/min (E-T5), swing speed in m/s (E-T6), h_max (A-G6)."""
    f_r = config.drive.speed_rpm / 60.0
    v_b = config.drive.swing_m_per_min / 60.0
    helices = config.head.helices
    return Kinematics(
        omega=2.0 * math.pi * f_r,
        f_r=f_r,
        f_m=config.rotor.spline_teeth * f_r,
        v_b=v_b,
        h_max=v_b / (f_r * helices),
    )


def tip_radius(z: FloatArray, r_tip: float, r_max: float, nose_length: float) -> FloatArray:
    """Pick-tip radius along the head axis: elliptical nose, then the cylinder (A-G2)."""
    u = 1.0 - np.minimum(z / nose_length, 1.0)
    return r_tip + (r_max - r_tip) * np.sqrt(1.0 - u * u)


def pick_layout(config: TwinConfig) -> PickLayout:
    """38 picks = 19 lines x 2 helices 180 deg apart; helix pitch 25 deg (A-G1, A-G3); or a uniform pitch.

    Every line cuts (sump depth >= head length, A-G4).
    """
    head = config.head
    line = np.arange(head.lines, dtype=np.float64)
    z_line = line * head.line_spacing
    r_line = tip_radius(z_line, head.r_tip, head.r_max, head.nose_length)
    pitch = math.radians(head.helix_pitch_deg) if head.layout == "helical" else 2.0 * math.pi / head.lines
    beta0 = np.concatenate([line * pitch + 2.0 * math.pi * k / head.helices for k in range(head.helices)])
    return PickLayout(
        beta0=np.mod(beta0, 2.0 * math.pi),
        radius=np.tile(r_line, head.helices),
        axial=np.tile(z_line, head.helices),
        arc_from=math.radians(head.engaged_from_deg),
        arc_to=math.radians(head.engaged_to_deg),
    )
