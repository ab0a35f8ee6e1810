"""The sensor's anti-alias low-pass without scipy.signal: a Butterworth design in second-order sections, its
steady-state initial conditions and the section filter, bit for bit those of scipy.signal.

scipy.signal costs 1.5 s of CPU to import (it pulls in scipy.stats, interpolate, spatial, optimize), most of
the virtual_accelerometer node's start-up, for one design and one filter. Here the same computation follows
scipy's own steps (scipy.signal.butter -> buttap, lp2lp_zpk, bilinear_zpk, zpk2sos with pairing "nearest";
sosfilt_zi -> lfilter_zi; sosfilt's section loop, direct form II transposed), with the same numpy calls in
the same order, so that every coefficient and sample is identical (test/core/test_antialias.py compares
them with scipy's bit for bit). Restricted to what the sensor uses: a digital low-pass of even order.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.model.jit import jit

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]


def _poly(roots: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
    """Polynomial coefficients from its roots (scipy.signal._polyutils.poly: repeated np.convolve)."""
    a: npt.NDArray[np.generic] = np.ones((1,), dtype=roots.dtype)
    one = np.ones_like(roots[0])
    for root in roots:
        a = np.convolve(a, np.stack((one, -root)), mode="full")
    if np.iscomplexobj(a):
        as_complex = np.asarray(roots, dtype=np.complex128)
        if np.all(np.sort(np.imag(as_complex)) == np.sort(np.imag(np.conj(as_complex)))):
            a = np.array(np.real(a), copy=True)
    return a


def _section(zeros: list[np.generic], poles: list[np.generic]) -> FloatArray:
    """One second-order section [b0 b1 b2 1 a1 a2] of unit gain (scipy's _single_zpksos over zpk2tf)."""
    sos = np.zeros(6)
    z, p = np.asarray(zeros), np.asarray(poles)
    gain = np.atleast_1d(np.asarray(1, dtype=np.result_type(np.real(z), np.real(p), 1)))
    b = np.multiply(gain, _poly(z))
    a = np.atleast_1d(np.asarray(_poly(p)))
    sos[3 - len(b):3] = b
    sos[6 - len(a):6] = a
    return sos


def _upper_conjugates(p: ComplexArray) -> ComplexArray:
    """The complex poles' upper halves, each averaged with its conjugate (scipy's _cplxreal, no real poles)."""
    tol = 100 * np.finfo(np.float64).eps  # scipy: of (1.0 * p).dtype, complex128 -> float64's
    p = p[np.lexsort((abs(p.imag), p.real))]
    if np.any(abs(p.imag) <= tol * abs(p)):
        raise ValueError("a real pole: only even orders are supported")
    upper, lower = p[p.imag > 0], p[p.imag < 0]
    same_real = np.diff(upper.real) <= tol * abs(upper[:-1])
    if np.any(same_real):  # scipy reorders runs of equal real parts; a Butterworth low-pass has none
        raise ValueError("poles with equal real parts")
    if len(upper) != len(lower) or np.any(abs(upper - lower.conj()) > tol * abs(lower)):
        raise ValueError("a complex pole without its conjugate")
    averaged: ComplexArray = (upper + lower.conj()) / 2
    return averaged


def butter_lowpass_sos(order: int, cutoff_hz: float, fs_hz: float) -> FloatArray:
    """scipy.signal.butter(order, cutoff_hz, btype="low", fs=fs_hz, output="sos"), (order / 2, 6); even order."""
    if order <= 0 or order % 2:
        raise ValueError(f"order {order}: an even order > 0 is supported")
    wn = np.asarray(cutoff_hz, dtype=np.float64) / (float(fs_hz) / 2)
    if not 0 < wn < 1:
        raise ValueError(f"cutoff {cutoff_hz} Hz: must be in (0, {fs_hz / 2}) Hz")
    m = np.arange(-order + 1, order, 2, dtype=np.float64)  # buttap: the analog prototype's poles
    poles = -np.exp(1j * np.pi * m / (2 * order))
    warped = float(2 * 2.0 * np.tan(np.pi * wn / 2.0))  # pre-warped for the bilinear transform at fs = 2
    poles, gain = warped * poles, 1.0 * warped**order  # lp2lp_zpk
    fs2 = 2.0 * 2.0  # bilinear_zpk: every zero (at infinity) goes to -1
    digital_poles = (fs2 + poles) / (fs2 - poles)
    gain = gain * np.real(np.prod(fs2 - np.asarray([], dtype=np.float64)) / np.prod(fs2 - poles))
    zeros = list(-np.ones(order))
    p = _upper_conjugates(digital_poles)
    n_sections = order // 2
    sos = np.zeros((n_sections, 6))
    for si in range(n_sections - 1, -1, -1):  # zpk2sos, pairing "nearest": the pole nearest the unit circle last
        worst = int(np.argmin(np.abs(1 - np.abs(p))))
        p1 = p[worst]
        p = np.delete(p, worst)
        z1, z2 = zeros.pop(), zeros.pop()  # every zero is -1: the nearest is any of them
        sos[si] = _section([z1, z2], [p1, p1.conj()])
    sos[0][:3] *= np.asarray(gain).real
    return sos


def sosfilt_zi(sos: FloatArray) -> FloatArray:
    """scipy.signal.sosfilt_zi: (n_sections, 2) initial states of a unit step's steady state."""
    zi = np.empty((sos.shape[0], 2), dtype=sos.dtype)
    scale = 1.0
    for section in range(sos.shape[0]):
        b, a = sos[section, :3], sos[section, 3:]
        if a[0] != 1.0:
            b, a = b / a[0], a / a[0]
        companion = np.zeros((2, 2), dtype=a.dtype)  # scipy.linalg.companion(a)
        companion[0] = -a[1:] / (1.0 * a[0])
        companion[1, 0] = 1.0
        i_minus_a = np.eye(2) - companion.T
        zi[section, ...] = scale * np.linalg.solve(i_minus_a, b[1:] - a[1:] * b[0])
        scale *= np.sum(b) / np.sum(a)
    return zi


@jit
def _sosfilt_in_place(sos: FloatArray, x: FloatArray, zi: FloatArray) -> None:  # pragma: no cover - numba
    """scipy's _sosfilt loop: x (signals, samples) and zi (signals, sections, 2) updated in place."""
    for i in range(x.shape[0]):
        for n in range(x.shape[1]):
            x_cur = x[i, n]
            for s in range(sos.shape[0]):
                x_new = sos[s, 0] * x_cur + zi[i, s, 0]
                zi[i, s, 0] = sos[s, 1] * x_cur - sos[s, 4] * x_new + zi[i, s, 1]
                zi[i, s, 1] = sos[s, 2] * x_cur - sos[s, 5] * x_new
                x_cur = x_new
            x[i, n] = x_cur


def load_filter() -> None:
    """Load (or compile) the section filter's kernel now: a node does it in its set-up, before it confirms its
    readers, so that numba's cache load (seconds on a loaded machine) never stalls the stream."""
    sosfilt(np.zeros((1, 6)), np.zeros((1, 1)), np.zeros((1, 1, 2)))


def sosfilt(sos: FloatArray, x: FloatArray, zi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """scipy.signal.sosfilt(sos, x, axis=-1, zi=zi) for x (signals, samples) and zi (sections, signals, 2):
    (filtered x, final zi), new arrays."""
    if x.ndim != 2 or zi.shape != (sos.shape[0], x.shape[0], 2):
        raise ValueError(f"x {x.shape} and zi {zi.shape} do not fit {sos.shape[0]} sections")
    y = np.array(x, dtype=np.float64, order="C")
    state = np.ascontiguousarray(np.moveaxis(zi, 0, 1), dtype=np.float64)
    _sosfilt_in_place(np.ascontiguousarray(sos, dtype=np.float64), y, state)
    return y, np.moveaxis(state, 1, 0)

