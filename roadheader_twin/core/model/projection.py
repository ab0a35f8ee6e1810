"""Compiled projection of the pick loads onto the cutting head at one instant (eqs 9-12, E-L5).

The same arithmetic as loads.head_loads (the vectorised reference), used by the Newmark kernel at every step
and by the LoadGenerator for the nominal loads it publishes.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.model.jit import jit, jit_inline
from roadheader_twin.core.model.kernel_inputs import PickLaw

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]


class PickArrays(NamedTuple):
    """The picks for the compiled projection: cos and sin of beta_i0, beta_i0 (rad) and the tip radius r_i (m)."""

    beta_cos: FloatArray
    beta_sin: FloatArray
    beta0: FloatArray
    radius: FloatArray


@jit
def head_load(
    theta: float,
    zfac: Float32Array,
    yfac: Float32Array,
    row: int,
    w: float,
    beta_cos: FloatArray,
    beta_sin: FloatArray,
    beta0: FloatArray,
    radius: FloatArray,
    law: PickLaw,
    out: FloatArray,
) -> int:
    """Ra, Rb, Rc (N), M (N*m) into out[0:4] at head angle theta = w t + phi_h; returns the engaged count.

    The picks are the fields of PickArrays, the load scale is `law`. The pick factors are zfac/yfac[row]
    interpolated linearly towards [row + 1] by w in [0, 1) (A-N2).
    Same projection as loads.head_loads (E-L5, A-L2, A-G5, A-G6, eq 8, eq 12), one time instant.
    """
    ct = math.cos(theta)
    st = math.sin(theta)
    two_pi = 2.0 * math.pi
    inv_two_pi = 1.0 / two_pi
    arc0 = law.arc_from
    arcw = law.arc_width
    zref = law.z_ref
    ky = law.k_y
    hmax_cm = law.h_max * 100.0
    c1 = law.c1
    c2 = law.c2
    c3 = law.c3
    s_cm = law.line_spacing_cm
    ra = 0.0
    rb = 0.0
    rc = 0.0
    m = 0.0
    count = 0
    for i in range(beta0.shape[0]):
        rel = beta0[i] + theta - arc0
        rel -= two_pi * math.floor(rel * inv_two_pi)
        if rel <= arcw:
            zf = float(zfac[row, i])
            yf = float(yfac[row, i])
            if w > 0.0:
                zf += w * (float(zfac[row + 1, i]) - zf)
                yf += w * (float(yfac[row + 1, i]) - yf)
            cb = beta_cos[i] * ct - beta_sin[i] * st
            sb = beta_sin[i] * ct + beta_cos[i] * st
            zbar = zref * cb
            z = zbar * zf
            y = ky * zbar * yf
            rb += z * sb - y * cb
            ra += -z * cb - y * sb
            h = hmax_cm * cb
            rc += z * (c1 / (c2 + h) + c3) * h / s_cm
            m += z * radius[i]
            count += 1
    out[0] = ra
    out[1] = rb
    out[2] = rc
    out[3] = m
    return count


@jit_inline
def scaled_law(law: PickLaw, z_ref: float, k_y: float, h_max: float) -> PickLaw:
    """`law` at another operating point's load scale (S-O4): Z_ref (N), k_Y and h_max (m) replaced."""
    return PickLaw(law.arc_from, law.arc_width, z_ref, k_y, h_max, law.c1, law.c2, law.c3, law.line_spacing_cm)


@jit
def head_load_series(
    theta: FloatArray,
    zfac: Float32Array,
    yfac: Float32Array,
    picks: PickArrays,
    law: PickLaw,
    out: FloatArray,
    engaged: npt.NDArray[np.uint16],
) -> None:
    """head_load at every load sample n (angle theta[n], factors row n): out (n, 4), engaged (n,)."""
    loads = np.empty(4)
    beta_cos, beta_sin, beta0, radius = picks  # unpacked once: a tuple passed per call costs refcounts
    for n in range(theta.shape[0]):
        engaged[n] = head_load(theta[n], zfac, yfac, n, 0.0, beta_cos, beta_sin, beta0, radius, law, loads)
        for k in range(4):
            out[n, k] = loads[k]


@jit
def head_load_series_varying(
    theta: FloatArray,
    zfac: Float32Array,
    yfac: Float32Array,
    picks: PickArrays,
    law: PickLaw,
    z_ref: FloatArray,
    k_y: FloatArray,
    h_max: FloatArray,
    out: FloatArray,
    engaged: npt.NDArray[np.uint16],
) -> None:
    """head_load_series with the load scale of each sample's operating point (S-O4): Z_ref (N), k_Y and
    h_max (m) per sample n, the other fields of `law` as they are."""
    loads = np.empty(4)
    beta_cos, beta_sin, beta0, radius = picks
    for n in range(theta.shape[0]):
        local = scaled_law(law, z_ref[n], k_y[n], h_max[n])
        engaged[n] = head_load(theta[n], zfac, yfac, n, 0.0, beta_cos, beta_sin, beta0, radius, local, loads)
        for k in range(4):
            out[n, k] = loads[k]
