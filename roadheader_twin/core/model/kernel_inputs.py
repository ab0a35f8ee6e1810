"""The compiled kernels' scalar inputs as named, typed tuples: the one home of the kernel's parameters.

numba types a NamedTuple by its class and its fields' Python types (float -> float64, int -> int64, bool),
and model/jit.py adds the field names of every named tuple in a signature to the cache key: a field added,
removed, retyped, renamed or moved is a new cache entry by itself (no slot numbers, no cache to delete). The
bearing table is a structured array whose record type (field names, types, offsets) is part of numba's type.

* Drive (A-T2, A-L1) and Mesh (A-S2, A-S3): the motor and the modulated couplings, in KernelModel;
* PickLaw (A-L2, A-L3, A-G5, A-G6, eq 8): the pick-load scale of the projection, in KernelModel; the
  projection of a varying operating point (S-O5) builds one per load sample or step;
* FaultInputs (docs/faults.md): the in-kernel faults, an argument of the time loop (set_faults changes them
  between feeds); off: bearing rows -1 and zero severities, which leave the healthy arithmetic untouched;
* BEARING_ROW: one record per bearing (Hertz constant, clearance gamma_0, cage ratio; E-T1, E-M2).

The operating point that varies during a run (S-O5) travels per load sample in the LoadWindow (kernel_data.py).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

NO_BEARING = -1  # the bearing row of a fault that is off
RECTANGULAR, COSINE = 0, 1  # dent profiles (F-D6)
OUTER, INNER = 0, 1  # races (F-D2)


class Drive(NamedTuple):
    """The nominal drive: head speed w (rad/s, A-L1) and the motor's mean torque Mbar (N*m, A-T2)."""

    omega: float
    mean_torque: float


class Mesh(NamedTuple):
    """The modulated couplings: spline k_gc (N*m/rad) and eps_gc (A-S2), gear k_h (N/m) and eps_h (A-S3), and
    the spline's tooth count z (float: it multiplies an angle)."""

    kgc: float
    eps_gc: float
    kh: float
    eps_h: float
    teeth: float


class PickLaw(NamedTuple):
    """The pick loads' scale: engaged arc from arc_from over arc_width (rad, A-G5), Z_ref (N, A-L2), k_Y
    (A-L3), h_max (m, A-G6), C1, C2 (cm), C3 of eq 8 and the line spacing s (cm, E-L4)."""

    arc_from: float
    arc_width: float
    z_ref: float
    k_y: float
    h_max: float
    c1: float
    c2: float
    c3: float
    line_spacing_cm: float


class BearingWear(NamedTuple):
    """F-W1..F-W4: the clearance of bearing row `bearing` (-1: off) grows at `rate` (m/s) to `final` (m)
    from `onset` (s)."""

    bearing: int
    rate: float
    final: float
    onset: float


class RaceDent(NamedTuple):
    """F-D1..F-D7: a dent in bearing row `bearing` (-1: off), race OUTER or INNER, `depth` (m) over
    +-half_width (rad) about `angle` (rad), profile RECTANGULAR or COSINE, from `onset` (s)."""

    bearing: int
    race: int
    depth: float
    half_width: float
    angle: float
    profile: int
    onset: float


class Unbalance(NamedTuple):
    """F-U1..F-U3: m e (kg*m, 0: off) at `angle` (rad) from the head's reference, from `onset` (s)."""

    mass_eccentricity: float
    angle: float
    onset: float


class SplineWear(NamedTuple):
    """F-S1..F-S3: k_gc loses `kgc_loss` (-) and eps_gc grows by `d_eps` (-) from `onset` (s); both 0: off."""

    kgc_loss: float
    d_eps: float
    onset: float


class FaultInputs(NamedTuple):
    """The in-kernel faults of a run (docs/faults.md); lost picks act on the load factors, not here."""

    wear: BearingWear
    dent: RaceDent
    unbalance: Unbalance
    spline: SplineWear


HEALTHY = FaultInputs(
    BearingWear(NO_BEARING, 0.0, 0.0, 0.0),
    RaceDent(NO_BEARING, OUTER, 0.0, 0.0, 0.0, RECTANGULAR, 0.0),
    Unbalance(0.0, 0.0, 0.0),
    SplineWear(0.0, 0.0, 0.0),
)

# One record per bearing: Hertz constant (N/m^1.5, E-T1), clearance gamma_0 (m), cage ratio r/(R + r) (E-M2);
# aligned, so that numba reads it as a plain (aligned) array of records.
BEARING_ROW = np.dtype([("kc", np.float64), ("clearance", np.float64), ("cage_ratio", np.float64)], align=True)
