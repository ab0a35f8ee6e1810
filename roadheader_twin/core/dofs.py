"""The DOF vector of eq 22 (E-M9) and where every force of the model acts: the one home of DOF indices.

q = [x1, y1, phi1, x2, y2, phi2, xh, yh, phih] in m and rad. Everything else in the package (the kernel, the
static equilibrium, the initial state, the sensor channels) takes its indices from here; the compiled kernel
compiles the index tables below in as constants (newmark.py; with the loops unrolled every index is then known
at compile time, measured faster than passing them as arrays), so a model with more DOFs (a shell mass under
the bearings' outer rings) changes this module and the matrices, not the kernel. The compiled code inlines
these tables and the integer constants (N_DOF, the loop bounds): numba's cache does not see a change here, so
after editing this file delete roadheader_twin/core/model/__pycache__/*.nb[ic].
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt

IntArray = npt.NDArray[np.int64]

X1, Y1, PHI1, X2, Y2, PHI2, XH, YH, PHIH = range(9)
N_DOF = 9
DOF_NAMES = ("x1", "y1", "phi1", "x2", "y2", "phi2", "xh", "yh", "phih")
DOF_UNITS = ("m", "m", "rad", "m", "m", "rad", "m", "m", "rad")

# The cantilever shell option (shell.enabled, S-H1): lateral DOFs x_s, y_s of the lumped shell mass that holds
# both bearings' outer rings, appended after the rotor's nine so that every rotor index stays as it is.
XS, YS = 9, 10
SHELL_DOF_NAMES = ("xs", "ys")
SHELL_DOF_UNITS = ("m", "m")
# The high-frequency path (hf_path.enabled, S-HF1): x, y DOFs of each bearing's housing, appended after whatever
# DOFs the structure gives (with_housings): the outer ring of bearing j is its housing, on the structure's DOF.
HOUSING_DOF_NAMES = ("hx1", "hy1", "hx2", "hy2")
HOUSING_DOF_UNITS = ("m", "m", "m", "m")
ALL_DOF_NAMES = DOF_NAMES + SHELL_DOF_NAMES + HOUSING_DOF_NAMES  # every DOF name a sensor point may use
ALL_DOF_UNITS = DOF_UNITS + SHELL_DOF_UNITS + HOUSING_DOF_UNITS

LATERAL: IntArray = np.array([X1, Y1, X2, Y2, XH, YH])  # the DOFs max_displacement bounds; static solve order

# Bearing j acts on mass j (A-B2): its (x, y) DOFs and the torsion DOF that turns its inner ring (cage angle
# ratio (w t + phi_j), eqs 15-16, E-M2, A-N3). Row j is bearing j + 1.
BEARINGS: IntArray = np.array([[X1, Y1, PHI1], [X2, Y2, PHI2]])

# Couplings whose stiffness the spline mesh modulates with cos(z (w t + phi_2)) (A-S2, A-S3):
# (DOF a, DOF b, modulation: MESH_GC for k_gc, MESH_H for k_h).
MESH_GC, MESH_H = 0, 1
MESH_COUPLINGS: IntArray = np.array([[PHI2, PHIH, MESH_GC], [X2, XH, MESH_H], [Y2, YH, MESH_H]])
MESH_PHASE_DOF = PHI2  # the mesh phase z (w t + phi_2)
HEAD_ANGLE_DOF = PHIH  # pick angles beta_i0 + w t + phi_h

# Loop bounds the compiled kernel is specialised for (compile-time constants: LLVM unrolls the loops).
N_BEARINGS = int(BEARINGS.shape[0])
N_MESH_COUPLINGS = int(MESH_COUPLINGS.shape[0])
COUPLING_WIDTH = 3  # most non-zero columns in a row of K or C (a DOF, its chain neighbours)

# Where the external forces act (eqs 29-31, A-T2, E-M8): motor torque, Rb along x_h, Ra along y_h, -M.
MOTOR_DOF, RB_DOF, RA_DOF, LOAD_TORQUE_DOF = PHI1, XH, YH, PHIH


def lateral_position(dof: int) -> int:
    """Index of a lateral DOF within LATERAL (the static equilibrium's vector)."""
    return int(np.flatnonzero(dof == LATERAL)[0])


# (x, y) of each bearing within the lateral vector of the static equilibrium.
BEARINGS_LATERAL = tuple((lateral_position(int(x)), lateral_position(int(y))) for x, y, _ in BEARINGS)


@dataclass(frozen=True)
class DofSet:
    """The DOFs of one model: the 9-DOF rotor, or the rotor on the cantilever shell (S-H1).

    lateral: the DOFs the static equilibrium solves for; bearing_rings: the
    (x, y) DOFs of each bearing's outer ring, -1 where it is fixed to ground (MODEL.md: the rigid shell).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    lateral: IntArray = field(repr=False)
    bearing_rings: IntArray = field(repr=False)
    bounded: IntArray = field(repr=False)  # the DOFs integrator.max_displacement bounds (the rotor's lateral)
    bounded_ref: IntArray = field(repr=False)  # ... each measured from this DOF (its shell, S-H5), -1: ground

    @property
    def n(self) -> int:
        """Number of DOFs."""
        return len(self.names)

    @property
    def shell(self) -> bool:
        """True when the bearings' outer rings are DOFs (the shell, S-H2, or the housings, S-HF1): the model
        then runs the generic time loop."""
        return bool((self.bearing_rings >= 0).any())

    @property
    def housings(self) -> bool:
        """True when the DOFs end with the bearing housings of the high-frequency path (S-HF1)."""
        return self.names[-len(HOUSING_DOF_NAMES):] == HOUSING_DOF_NAMES

    def lateral_position(self, dof: int) -> int:
        """Index of a lateral DOF within `lateral`; -1 for ground (a fixed outer ring)."""
        return -1 if dof < 0 else int(np.flatnonzero(dof == self.lateral)[0])

    def bearings_lateral(self) -> tuple[tuple[int, int, int, int], ...]:
        """(x, y, ring x, ring y) of each bearing within the lateral vector (ring -1: fixed to ground)."""
        return tuple(
            (self.lateral_position(int(x)), self.lateral_position(int(y)),
             self.lateral_position(int(rx)), self.lateral_position(int(ry)))
            for (x, y, _), (rx, ry) in zip(BEARINGS, self.bearing_rings, strict=True)
        )


ROTOR_DOFS = DofSet(
    DOF_NAMES,
    DOF_UNITS,
    LATERAL,
    np.full((N_BEARINGS, 2), -1, dtype=np.int64),  # the outer rings on the rigid shell: ground
    LATERAL,
    np.full(LATERAL.shape, -1, dtype=np.int64),
)
SHELL_DOFS = DofSet(
    DOF_NAMES + SHELL_DOF_NAMES,
    DOF_UNITS + SHELL_DOF_UNITS,
    np.concatenate([LATERAL, [XS, YS]]).astype(np.int64),
    np.array([[XS, YS]] * N_BEARINGS, dtype=np.int64),  # both outer rings on the one lumped shell (S-H2)
    # S-H5: the rotor's deflections are bounded relative to the shell they ride on; the boom's is not bounded
    LATERAL,
    np.array([XS, YS, XS, YS, XS, YS], dtype=np.int64),
)


def dof_set(shell: bool) -> DofSet:
    """The DOFs of the model with or without the cantilever shell (shell.enabled)."""
    return SHELL_DOFS if shell else ROTOR_DOFS


def boom_dof_names(n_x: int, n_y: int) -> tuple[str, ...]:
    """The boom's internal DOFs after x_s, y_s (S-B3): xb1.. of the x plane, then yb1.. of the y plane."""
    return tuple(f"xb{k}" for k in range(1, n_x)) + tuple(f"yb{k}" for k in range(1, n_y))


def structure_dofs(n_x: int, n_y: int) -> DofSet:
    """The rotor on a cantilever structure of n_x, n_y modes per plane (shell.boom, S-B1 to S-B3).

    x_s, y_s stay the spline end that both outer rings sit on (S-H2); each plane's other n - 1 modes add one
    internal DOF each (indices 11.., x plane first), the realisation of boom.plane_matrices. (1, 1) is the
    lumped shell, SHELL_DOFS itself. A later step (bearing housings) may add DOFs between the outer rings and
    this structure: it takes this DofSet and returns a larger one.
    """
    if n_x < 1 or n_y < 1:
        raise ValueError(f"a structure needs at least one mode per plane, got {n_x}, {n_y}")
    if (n_x, n_y) == (1, 1):
        return SHELL_DOFS
    extra = boom_dof_names(n_x, n_y)
    first = SHELL_DOFS.n
    return DofSet(
        SHELL_DOFS.names + extra,
        SHELL_DOFS.units + ("m",) * len(extra),
        np.concatenate([SHELL_DOFS.lateral, np.arange(first, first + len(extra))]).astype(np.int64),
        SHELL_DOFS.bearing_rings,
        SHELL_DOFS.bounded,
        SHELL_DOFS.bounded_ref,
    )


def plane_dofs(dofs: DofSet, plane: int) -> tuple[int, ...]:
    """The DOFs of the structure's x (plane 0) or y (plane 1) plane: the spline end first (S-B3)."""
    prefix = ("xb", "yb")[plane]
    return ((XS, YS)[plane], *tuple(i for i, name in enumerate(dofs.names) if name.startswith(prefix)))


def with_housings(structure: DofSet) -> DofSet:
    """`structure` with a housing per bearing (S-HF1): DOFs hx_j, hy_j appended, each bearing's outer ring moved
    onto its housing, the housing on the DOF the ring sat on before (ground, the shell, or any structure).

    Composable: it reads only `structure`'s DOFs and rings, so it stacks on any DofSet the structure gives."""
    if structure.housings:
        raise ValueError("the DOF set has its housings already")
    first = structure.n
    rings = np.arange(first, first + 2 * N_BEARINGS, dtype=np.int64).reshape(N_BEARINGS, 2)
    return DofSet(
        structure.names + HOUSING_DOF_NAMES,
        structure.units + HOUSING_DOF_UNITS,
        np.concatenate([structure.lateral, rings.ravel()]).astype(np.int64),
        rings,
        structure.bounded,  # the rotor's deflection keeps its bound relative to the structure (S-H5)
        structure.bounded_ref,
    )


class _Option(Protocol):
    @property
    def enabled(self) -> bool: ...


class _Boom(Protocol):
    @property
    def enabled(self) -> bool: ...

    @property
    def slew_hz(self) -> float: ...

    @property
    def bend_x_hz(self) -> float: ...

    @property
    def lift_hz(self) -> float: ...

    @property
    def bend_y_hz(self) -> float: ...


class _Shell(Protocol):
    @property
    def enabled(self) -> bool: ...

    @property
    def boom(self) -> _Boom: ...


class ModelOptions(Protocol):
    """What dofs_of reads of a TwinConfig (the configuration imports this module, so not TwinConfig itself)."""

    @property
    def shell(self) -> _Shell: ...

    @property
    def hf_path(self) -> _Option: ...


def structure_of(config: ModelOptions) -> DofSet:
    """The structure under the outer rings: ground (the rotor's 9 DOFs), the lumped shell (S-H1) or, with
    shell.boom.enabled, the boom's modes (S-B3: one DOF per mode present, f > 0, in each plane)."""
    shell = config.shell
    if not (shell.enabled and shell.boom.enabled):
        return dof_set(bool(shell.enabled))
    boom = shell.boom
    n_x = int(boom.slew_hz > 0) + int(boom.bend_x_hz > 0)
    return structure_dofs(n_x, int(boom.lift_hz > 0) + int(boom.bend_y_hz > 0))


def dofs_of(config: ModelOptions) -> DofSet:
    """The DOF set of a configuration: the rotor, on the shell if shell.enabled (S-H1) or the boom's modes
    (S-B3), with the housings if hf_path.enabled (S-HF1). The one place a configuration's DOFs are chosen."""
    dofs = structure_of(config)
    return with_housings(dofs) if config.hf_path.enabled else dofs
