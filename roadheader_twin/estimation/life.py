"""Spindle-bearing life after ISO 281 from bearing-force histories (docs/estimation.md, X-L1..X-L5).

X-L1 The bearings are cylindrical roller bearings (line contact, load-life exponent p = 10/3) under pure radial
     load: the dynamic equivalent load of a sample is its radial force P = |(Fx, Fy)| (X = 1, Y = 0).
X-L2 Their basic dynamic load rating C is an assumption computed from the twin's bearing geometry with ISO 281's
     rating formula for radial roller bearings, C = b_m f_c (i L_we cos a)^(7/9) Z^(3/4) D_we^(29/27) (N, mm):
     b_m = 1.1 (cylindrical roller), i = 1 row, a = 0, roller diameter D_we = R - r and pitch diameter
     D_pw = R + r of config bearings.*.inner_radius / outer_radius, Z = n_rollers, roller length L_we = D_we,
     f_c from ISO 281 Table 7 at D_we / D_pw. This gives 6.3e5 N (b1) and 5.4e5 N (b2): the class of a
     single-row NU cylindrical roller bearing of 200-220 mm bore (d = the shaft of a 280-300 mm pitch circle).
X-L3 Over a record with samples of equal weight at one speed, P_eq = (mean P^p)^(1/p) (ISO 281 variable load).
X-L4 L10 = (C / P_eq)^p million revolutions; L10h = 1e6 L10 / (60 n) with n the head speed in r/min (the
     spindle turns with the head).
X-L5 Palmgren-Miner: each cutting hour at the present operating point consumes 1 / L10h of the life; the
     damage of a record of T s is T / (3600 L10h); the projected life is (1 - damage) / rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import BearingConfig

FloatArray = npt.NDArray[np.float64]

LIFE_EXPONENT = 10.0 / 3.0  # roller bearings (X-L1)
B_M = 1.1  # ISO 281 rating factor of cylindrical roller bearings (X-L2)
# ISO 281 Table 7, radial roller bearings: f_c against D_we cos(a) / D_pw (X-L2)
FC_RATIO = np.array([0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.11, 0.12, 0.13, 0.14, 0.15,
                     0.16, 0.17, 0.18, 0.19, 0.20])
FC_VALUE = np.array([52.1, 60.8, 66.5, 70.7, 74.1, 76.9, 79.2, 81.2, 82.8, 84.2, 85.4, 86.4, 87.1, 87.7, 88.2,
                     88.5, 88.7, 88.8, 88.8, 88.7])
BEARING_NAMES = ("b1", "b2")


def dynamic_load_rating(bearing: BearingConfig) -> float:
    """C in N of a bearing from its configured geometry (X-L2)."""
    d_we = (bearing.outer_radius - bearing.inner_radius) * 1000.0  # mm
    d_pw = (bearing.outer_radius + bearing.inner_radius) * 1000.0
    ratio = d_we / d_pw
    if not FC_RATIO[0] <= ratio <= FC_RATIO[-1]:
        raise ValueError(f"roller/pitch diameter ratio {ratio:.3f} outside ISO 281 Table 7 (0.01-0.20)")
    f_c = float(np.interp(ratio, FC_RATIO, FC_VALUE))
    length = d_we
    return float(B_M * f_c * length ** (7.0 / 9.0) * bearing.n_rollers ** 0.75 * d_we ** (29.0 / 27.0))


def equivalent_load(fx: FloatArray, fy: FloatArray) -> float:
    """P_eq in N of a radial-force history (X-L1, X-L3)."""
    radial = np.hypot(fx, fy)
    return float(np.mean(radial**LIFE_EXPONENT) ** (1.0 / LIFE_EXPONENT))


def l10_hours(rating: float, load: float, speed_rpm: float) -> float:
    """L10h in h at radial load P (N) and speed n (r/min) (X-L4); inf without load."""
    if load <= 0.0:
        return math.inf
    return float(1e6 * (rating / load) ** LIFE_EXPONENT / (60.0 * speed_rpm))


@dataclass(frozen=True)
class BearingLife:
    """One bearing's life figures over a record (X-L1..X-L5)."""

    name: str
    rating_n: float
    equivalent_load_n: float
    l10_h: float
    damage: float  # of the record
    damage_per_cutting_hour: float
    projected_life_h: float

    def to_dict(self) -> dict[str, float | str]:
        """JSON-ready form (summary.json bearing_life)."""
        return {
            "dynamic_load_rating_n": self.rating_n, "equivalent_load_n": self.equivalent_load_n,
            "l10_h": self.l10_h, "damage": self.damage, "damage_per_cutting_hour": self.damage_per_cutting_hour,
            "projected_life_h": self.projected_life_h,
        }


def life_at(name: str, rating: float, load: float, speed_rpm: float, duration_s: float,
            prior_damage: float = 0.0) -> BearingLife:
    """Life figures of one bearing at equivalent load P_eq (N) over duration_s s of cutting (X-L4, X-L5)."""
    l10 = l10_hours(rating, load, speed_rpm)
    rate = 1.0 / l10
    damage = prior_damage + duration_s / 3600.0 * rate
    projected = (1.0 - damage) / rate if rate > 0.0 else math.inf
    return BearingLife(name, rating, load, l10, damage, rate, projected)


def bearing_life(name: str, rating: float, fx: FloatArray, fy: FloatArray, speed_rpm: float, duration_s: float,
                 prior_damage: float = 0.0) -> BearingLife:
    """Life figures of one bearing from its force history over duration_s s of cutting (X-L3..X-L5)."""
    return life_at(name, rating, equivalent_load(fx, fy), speed_rpm, duration_s, prior_damage)


def bearing_lives(bearing_force: FloatArray, ratings: tuple[float, float], speed_rpm: float,
                  duration_s: float) -> tuple[BearingLife, ...]:
    """Both bearings' figures from a (n, 4) Fx1, Fy1, Fx2, Fy2 history (timeseries.npz layout)."""
    return tuple(
        bearing_life(name, rating, bearing_force[:, 2 * b], bearing_force[:, 2 * b + 1], speed_rpm, duration_s)
        for b, (name, rating) in enumerate(zip(BEARING_NAMES, ratings, strict=True))
    )
