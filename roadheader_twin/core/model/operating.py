"""The operating point of the cutting head and what the load model makes of it (docs/model.md S-O1 to S-O5).

S-O1  An operating point is the head speed n (r/min), the swing speed v_b (m/min) and the rock's
      Protodyakonov strength f; the condition (drive.*, load.rock_f) gives the point a run starts at.
S-O2  sigma_c = 10 f MPa (Protodyakonov's scale: f = sigma_c / 100 kgf/cm^2 = sigma_c / 9.81 MPa, rounded to
      10 as in the mining literature).
S-O3  Rock strength moves the load's shape coefficients k_Y, V_Z, V_Y along the line through the paper's two
      working conditions, fp6 (f = 6: 0.8, 0.5, 0.5) and fp10 (f = 10: 1.0, 0.6, 0.6); outside [6, 10] they are
      held at the nearer end (the paper gives no data there; V <= 1 bounds the chi-square factors). The
      condition's own values are the start: k_Y(f) = k_Y,condition + line(f) - line(f_condition), so a run at
      its condition's point (fp6, fp10 or any --set) is that condition bit for bit.
S-O7  Option load.rock_law = power (default held: S-O3 as it is): below 6 and above 10 each coefficient
      continues from the nearer anchor as the power law through both anchors, v(f) = v_anchor (f/f_anchor)^a,
      a = ln(v10/v6)/ln(10/6) (k_Y 0.437, V 0.357), held outside ROCK_POWER_RANGE = [3, 15], where k_Y and V
      reach the ends of the ranges MODEL.md quotes for A-L3 (0.6-2) and A-L4 (0.3-0.7). Inside [6, 10] it is
      S-O3's line. The log-log form is the usual shape of strength scaling in rock cutting (specific energy and
      pick forces against sigma_c); the exponent is the paper's two points, not data outside them.
S-O4  The mean cutting force is set by the motor power, as in A-L1: Mbar = P_cut / w, Z_ref = Mbar /
      sum(cos beta r) (the paper's section 4: speed inversely proportional to cutting force). A harder rock at
      the same power and speed gives the same mean force with a smaller chip - the specific energy of
      cutting grows with sigma_c (Evans' theory: pick force ~ sigma_c h for a wedge; Roxborough; Rostami's
      SE ~ sigma_c): the operator slows the swing. The chip thickness follows the kinematics,
      h_max = v_b / (f_r * helices) (A-G6), and so do the chip-force Rc (eq 8) and alpha = w rbar / (2 h_max)
      (A-L6, when load.alpha is auto); the motor slope c_m = Mbar / (s w) (A-T2) follows the set point.
S-O5  The speed may change during a run: w(t) is piecewise linear between the scenario's knots (load
      samples), and the head angle is its integral Theta(t) = int w dt (exact for piecewise-linear w: the
      trapezoid at the load samples, the quadratic within one); pick angles, cage angles and the mesh phase
      use Theta(t) where the fixed-speed model has w t. See model.schedule for the timing.
No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import TwinConfig

FloatArray = npt.NDArray[np.float64]

SIGMA_C_MPA_PER_F = 10.0  # S-O2
# S-O3: the paper's two working conditions, f -> (k_Y, V_Z, V_Y) (config/fp6.yaml, config/fp10.yaml)
ROCK_ANCHORS: tuple[tuple[float, tuple[float, float, float]], ...] = (
    (6.0, (0.8, 0.5, 0.5)),
    (10.0, (1.0, 0.6, 0.6)),
)
SPEED_RANGE_RPM = (1.0, 200.0)  # a point outside is refused (the model is not valid at standstill)
SWING_RANGE_M_PER_MIN = (0.01, 100.0)
ROCK_F_RANGE = (0.1, 30.0)
ROCK_POWER_RANGE = (3.0, 15.0)  # S-O7: the power-law continuation's bounds
ROCK_LAWS = ("held", "power")  # S-O3, S-O7 (config load.rock_law)


@dataclass(frozen=True)
class OperatingPoint:
    """Head speed (r/min), swing speed (m/min) and rock strength (Protodyakonov f) (S-O1)."""

    speed_rpm: float
    swing_m_per_min: float
    rock_f: float

    @property
    def sigma_c_mpa(self) -> float:
        """Uniaxial compressive strength in MPa (S-O2)."""
        return SIGMA_C_MPA_PER_F * self.rock_f

    @classmethod
    def from_config(cls, config: TwinConfig) -> OperatingPoint:
        """The point a run of `config` starts at."""
        return cls(config.drive.speed_rpm, config.drive.swing_m_per_min, config.load.rock_f)

    @staticmethod
    def rock_f_of_sigma_c(sigma_c_mpa: float) -> float:
        """f of a compressive strength in MPa (S-O2)."""
        return sigma_c_mpa / SIGMA_C_MPA_PER_F

    def with_values(
        self, speed_rpm: float | None = None, swing_m_per_min: float | None = None, rock_f: float | None = None
    ) -> OperatingPoint:
        """This point with the values given changed (None or NaN keeps a value)."""
        def keep(new: float | None, old: float) -> float:
            return old if new is None or math.isnan(new) else float(new)

        return replace(
            self,
            speed_rpm=keep(speed_rpm, self.speed_rpm),
            swing_m_per_min=keep(swing_m_per_min, self.swing_m_per_min),
            rock_f=keep(rock_f, self.rock_f),
        )

    def refusal(self) -> str | None:
        """Why the model cannot run this point, or None."""
        for name, value, (lo, hi), unit in (
            ("speed_rpm", self.speed_rpm, SPEED_RANGE_RPM, "r/min"),
            ("swing_m_per_min", self.swing_m_per_min, SWING_RANGE_M_PER_MIN, "m/min"),
            ("rock_f", self.rock_f, ROCK_F_RANGE, ""),
        ):
            if not (math.isfinite(value) and lo <= value <= hi):
                return f"{name} = {value:g}: the model runs {lo:g} to {hi:g} {unit}".rstrip()
        return None


def rock_line(rock_f: float | FloatArray, law: str = "held") -> tuple[FloatArray, FloatArray, FloatArray]:
    """(k_Y, V_Z, V_Y) of the S-O3 line at strength f: held outside the anchors, or (law "power", S-O7)
    continued by the anchors' power law up to ROCK_POWER_RANGE."""
    fs = np.array([f for f, _ in ROCK_ANCHORS])
    values = np.array([v for _, v in ROCK_ANCHORS])
    f = np.asarray(rock_f, dtype=np.float64)
    line = tuple(np.interp(f, fs, values[:, k]) for k in range(3))
    if law == "held":
        return line
    if law != "power":
        raise ValueError(f"rock law {law!r}: expected one of {', '.join(ROCK_LAWS)}")
    bounded = np.clip(f, *ROCK_POWER_RANGE)
    exponents = np.log(values[1] / values[0]) / math.log(fs[1] / fs[0])
    out = []
    for k in range(3):
        below = values[0, k] * (bounded / fs[0]) ** exponents[k]
        above = values[1, k] * (bounded / fs[1]) ** exponents[k]
        out.append(np.where(f < fs[0], below, np.where(f > fs[1], above, line[k])))
    return out[0], out[1], out[2]


def shape_coefficients(config: TwinConfig, rock_f: float | FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(k_Y, V_Z, V_Y) at strength f: the condition's values moved along the S-O3 line (S-O7 with the power
    law; exact at its own f)."""
    load = config.load
    now = rock_line(rock_f, load.rock_law)
    start = rock_line(load.rock_f, load.rock_law)
    k_y, v_z, v_y = (base + (n - s) for base, n, s in zip((load.k_Y, load.V_Z, load.V_Y), now, start, strict=True))
    return k_y, np.clip(v_z, 0.0, 1.0), np.clip(v_y, 0.0, 1.0)


class PointLoads(NamedTuple):
    """What the load model and the rotor take from operating points (S-O4), one value per point (arrays)."""

    omega: FloatArray  # rad/s, w = 2 pi n / 60 (E-T5)
    h_max: FloatArray  # m, v_b / (f_r helices) (A-G6)
    mean_torque: FloatArray  # N*m, Mbar = P_cut / w (A-L1)
    z_ref: FloatArray  # N, Mbar / sum(cos beta r) (A-L2)
    k_y: FloatArray  # - (S-O3)
    v_z: FloatArray  # - (S-O3)
    v_y: FloatArray  # - (S-O3)
    alpha: FloatArray  # 1/s, w rbar / (2 h_max) (A-L6) or load.alpha
    motor_damping: FloatArray  # N*m*s/rad, c_m = Mbar / (s w) (A-T2)


def point_loads(
    config: TwinConfig,
    speed_rpm: FloatArray,
    swing_m_per_min: FloatArray,
    rock_f: FloatArray,
    cosine_radius_sum: float,
    mean_radius: float,
) -> PointLoads:
    """The load quantities of points (arrays of one shape) by the same formulas, in the same order, as
    layout.kinematics and loads.load_model (so the condition's own point gives its numbers bit for bit).

    cosine_radius_sum: the revolution average of sum cos(beta_rel) r over the engaged picks (m, A-L1);
    mean_radius: rbar (m, A-L6)."""
    f_r = np.asarray(speed_rpm, dtype=np.float64) / 60.0
    v_b = np.asarray(swing_m_per_min, dtype=np.float64) / 60.0
    omega = 2.0 * math.pi * f_r
    h_max = v_b / (f_r * config.head.helices)
    mean_torque = config.load.P_cut / omega
    z_ref = mean_torque / cosine_radius_sum
    k_y, v_z, v_y = shape_coefficients(config, rock_f)
    alpha = omega * mean_radius / (2.0 * h_max) if config.load.alpha is None else np.full_like(omega, config.load.alpha)
    motor_damping = mean_torque / (config.drive.slip * omega)
    return PointLoads(omega, h_max, mean_torque, z_ref, k_y, v_z, v_y, alpha, motor_damping)


def point_config(config: TwinConfig, point: OperatingPoint) -> TwinConfig:
    """`config` moved to `point`: drive speeds and rock_f set, k_Y, V_Z, V_Y along S-O3 (a fixed-point run of
    it is the steady state a scenario reaches at that point)."""
    k_y, v_z, v_y = (float(v) for v in shape_coefficients(config, point.rock_f))
    drive = replace(config.drive, speed_rpm=point.speed_rpm, swing_m_per_min=point.swing_m_per_min)
    load = replace(config.load, rock_f=point.rock_f, k_Y=k_y, V_Z=v_z, V_Y=v_y)
    return replace(config, drive=drive, load=load)
