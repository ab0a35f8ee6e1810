"""Slots of the scalar parameter vector `par` that the compiled kernels read (one float64 array)."""

from __future__ import annotations

P_DT, P_TOL, P_MAXIT, P_MAXDISP, P_OMEGA, P_MBAR = 0, 1, 2, 3, 4, 5
P_KGC, P_EPSGC, P_KH, P_EPSH, P_TEETH = 6, 7, 8, 9, 10
P_KC1, P_GAP1, P_RATIO1, P_KC2, P_GAP2, P_RATIO2 = 11, 12, 13, 14, 15, 16
P_ZREF, P_KY, P_HMAX, P_ARC0, P_ARCW, P_C1, P_C2, P_C3, P_SCM = 17, 18, 19, 20, 21, 22, 23, 24, 25
N_PAR = 26
