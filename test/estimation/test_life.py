"""ISO 281 life figures against hand calculations (X-L1..X-L5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.core.config import load_config
from roadheader_twin.estimation.life import bearing_life, dynamic_load_rating, equivalent_load, l10_hours


def test_rating_of_b1_by_hand() -> None:
    """b1: D_we = 32 mm, D_pw = 280 mm, ratio 0.1143 -> f_c = 86.4 - 0.57 * 1.0 = 85.97 (Table 7 interpolated),
    Z = 24, L_we = 32 mm: C = 1.1 * 85.97 * 32^(7/9) * 24^(3/4) * 32^(29/27)."""
    b1 = load_config("fp6").bearings.b1
    f_c = 85.4 + (86.4 - 85.4) * (32 / 280 - 0.11) / 0.01
    hand = 1.1 * f_c * 32 ** (7 / 9) * 24**0.75 * 32 ** (29 / 27)
    assert dynamic_load_rating(b1) == pytest.approx(hand, rel=1e-9)
    assert 6.0e5 < hand < 6.6e5


def test_l10_hours_by_hand() -> None:
    # C/P = 5 -> 5^(10/3) = 213.7 million revolutions; at 55 r/min 1e6 * 213.7 / 3300 = 64,757 h
    assert l10_hours(5e5, 1e5, 55.0) == pytest.approx(1e6 * 5 ** (10 / 3) / 3300.0, rel=1e-12)
    assert math.isinf(l10_hours(5e5, 0.0, 55.0))


def test_equivalent_load_of_two_levels() -> None:
    """Half the time at 100 kN, half at 200 kN (radial, split over x and y): ((1e5^p + 2e5^p)/2)^(1/p)."""
    p = 10 / 3
    fx = np.array([6e4, 1.2e5])
    fy = np.array([8e4, 1.6e5])
    assert equivalent_load(fx, fy) == pytest.approx(((1e5**p + 2e5**p) / 2) ** (1 / p), rel=1e-12)


def test_miner_damage_and_projected_life() -> None:
    fx = np.full(10, 1e5)
    life = bearing_life("b1", 5e5, fx, np.zeros(10), 55.0, 3600.0)
    l10 = 1e6 * 5 ** (10 / 3) / 3300.0
    assert life.damage == pytest.approx(1.0 / l10, rel=1e-12)
    assert life.projected_life_h == pytest.approx(l10 - 1.0, rel=1e-9)
    twice = bearing_life("b1", 5e5, fx, np.zeros(10), 55.0, 3600.0, prior_damage=life.damage)
    assert twice.damage == pytest.approx(2.0 / l10, rel=1e-12)
