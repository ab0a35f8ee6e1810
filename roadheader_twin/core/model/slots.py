"""Slots of the parameter arrays the compiled kernels read: the one home of the kernel's scalar parameters.

`par` (float64, N_PAR) holds the drive, the mesh and the pick-load scale (the integrator settings are the named,
typed fields of kernel_data.Settings);
`bearing_par` (float64, (n_bearings, N_BEARING_PAR)) one row per bearing (dofs.BEARINGS gives its DOFs).
A new parameter is a new slot here and a line in `kernel_data.kernel_parameters` (or `loads.pick_parameters`,
`faults.fault_parameters`); the vector lengths follow from the last slot. The compiled kernels inline these
numbers; the digest of this file is in every kernel's cache key (model/jit.py), so a change recompiles them.
The operating point that varies during a run (S-O5) does not live here: it travels per load sample in the
kernel's LoadWindow (kernel_data.py).
"""

from __future__ import annotations

# drive (A-T2, A-L1), mesh (A-S2, A-S3)
P_OMEGA, P_MBAR = 0, 1
P_KGC, P_EPSGC, P_KH, P_EPSH, P_TEETH = 2, 3, 4, 5, 6
# pick loads (A-L2, A-L3, A-G5, A-G6, eq 8)
P_ZREF, P_KY, P_HMAX, P_ARC0, P_ARCW, P_C1, P_C2, P_C3, P_SCM = 7, 8, 9, 10, 11, 12, 13, 14, 15
# faults (docs/faults.md): par[P_FAULTS:] is the fault parameter vector `fault_par` (zeros and -1: off)
P_FAULTS = P_SCM + 1
F_WEAR_BEARING, F_WEAR_RATE, F_WEAR_FINAL, F_WEAR_ONSET = 0, 1, 2, 3  # bearing row (or -1), m/s, m, s
F_DENT_BEARING, F_DENT_RACE, F_DENT_DEPTH, F_DENT_HALF, F_DENT_ANGLE, F_DENT_PROFILE, F_DENT_ONSET = range(4, 11)
F_UNB_ME, F_UNB_ANGLE, F_UNB_ONSET = 11, 12, 13  # kg*m, rad, s
F_SPL_LOSS, F_SPL_DEPS, F_SPL_ONSET = 14, 15, 16  # -, -, s
N_FAULT_PAR = F_SPL_ONSET + 1  # the fault vector ends at its last slot
N_PAR = P_FAULTS + N_FAULT_PAR

# one row per bearing: Hertz constant (N/m^1.5, E-T1), clearance gamma_0 (m), cage ratio r/(R + r) (E-M2)
B_KC, B_GAP, B_RATIO = 0, 1, 2
N_BEARING_PAR = 3
