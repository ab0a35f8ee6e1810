"""The compiled kernel's inputs and outputs, packed into a few typed, numba-compatible tuples of arrays.

`KernelModel` is the rotor as the kernel sees it (matrices, bearings, picks, its shape, the named scalars of
kernel_inputs.py: Drive, Mesh, PickLaw, and the integrator `Settings`), built once per integrator; the faults
(kernel_inputs.FaultInputs) are an argument of their own, changed between calls; `State`, `LoadWindow` and
`Record` carry the state, the load factors and the recorded outputs of one call. The DOF tables (which DOFs
the bearings, the mesh couplings and the loads act on) are not here: the kernel compiles dofs.py's tables in as
constants (faster, docs/BENCHMARKS.md). More DOFs or bearings change dofs.py and these arrays, not the kernel.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from roadheader_twin.core import dofs
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.model.bearing import Bearing, BearingTable
from roadheader_twin.core.model.kernel_inputs import BEARING_ROW, Drive, Mesh, PickLaw
from roadheader_twin.core.model.loads import pick_arrays, pick_law
from roadheader_twin.core.model.projection import PickArrays
from roadheader_twin.core.model.rotor import Rotor
from roadheader_twin.core.model.system import Shape

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
IntArray = npt.NDArray[np.int64]
UIntArray = npt.NDArray[np.uint64]


class Settings(NamedTuple):
    """The integrator settings (A-N1, A-N7), read by name in the compiled loop; numba types a field by its
    Python type (float64 or int64), so a field added or changed is a new type and a new cache key by itself."""

    dt: float  # s, integration step
    tolerance: float  # Newton tolerance on the displacement increment
    max_iterations: int  # Newton iterations per step
    max_displacement: float  # m, bound on the lateral DOFs
    output_every: int  # record every n-th step


def integrator_settings(config: TwinConfig) -> Settings:
    """The Settings of a configuration (the exact values of its integrator section)."""
    integ = config.integrator
    return Settings(
        dt=float(integ.dt),
        tolerance=float(integ.tolerance),
        max_iterations=int(integ.max_iterations),
        max_displacement=float(integ.max_displacement),
        output_every=int(integ.output_every),
    )


class KernelModel(NamedTuple):
    """The rotor for the kernel, in SI units; n DOFs, n_b bearings."""

    mass: FloatArray  # (n,) diagonal of M
    jac0: FloatArray  # (n, n) 4/dt^2 M + 2/dt C + K with the mean mesh stiffness (the constant Jacobian)
    coupling_dof: UIntArray  # (n, w) columns j where K[i, j] or C[i, j] is non-zero, padded with i (unsigned)
    coupling_k: FloatArray  # (n, w) K[i, j] (0 in the padding)
    coupling_c: FloatArray  # (n, w) C[i, j] (0 in the padding)
    lateral: IntArray  # DOFs bounded by integrator.max_displacement
    lateral_ref: IntArray  # ... measured from these DOFs (the shell, S-H5), -1: from the ground
    bearing_rings: IntArray  # (n_b, 2) x, y DOF of each bearing's outer ring, -1: ground (dofs.DofSet, S-H2)
    bearing_table: BearingTable  # (n_b,) records of kernel_inputs.BEARING_ROW
    # (n_b + 1,) bearing b owns rollers roller_start[b]:roller_start[b + 1]; unsigned, so that the compiled roller
    # loops over range(start, stop) index without a negative-index fix-up and without slicing views
    roller_start: UIntArray
    roller_cos: FloatArray  # cos of the roller offsets 2 pi (i - 1)/N_b (eq 16), all bearings in a row
    roller_sin: FloatArray
    picks: PickArrays
    pick_law: PickLaw
    drive: Drive
    mesh: Mesh
    settings: Settings
    # n DOFs, couplings per row, rings on shell DOFs (the rotor's DofSet: the shell option, S-H1 to S-H5); picks
    # the time loop (newmark.kernel_for)
    shape: Shape


class State(NamedTuple):
    """q, q', q'' (n,) of the current step, advanced in place."""

    q: FloatArray
    v: FloatArray
    a: FloatArray


class LoadWindow(NamedTuple):
    """Pick factors of load samples first, first + 1, ... (float32, A-N4) and integration steps per sample.

    varying: the operating point changes in this window (S-O5); the kernel then reads, per load sample (the
    rows of z), w (rad/s), Theta (rad), Z_ref (N), k_Y, h_max (m), Mbar (N*m) and c_m - c_m of the
    condition (N*m*s/rad, A-T2), interpolated linearly between samples. Fixed point: empty arrays, unread."""

    z: Float32Array
    y: Float32Array
    first: int
    steps_per_load: int
    varying: bool = False
    omega: FloatArray = np.empty(0)
    theta: FloatArray = np.empty(0)
    z_ref: FloatArray = np.empty(0)
    k_y: FloatArray = np.empty(0)
    h_max: FloatArray = np.empty(0)
    mean_torque: FloatArray = np.empty(0)
    motor_damping_change: FloatArray = np.empty(0)


class Record(NamedTuple):
    """Outputs written by the kernel, one row per recorded step (A-N7); the fields of a StateBlock."""

    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    bearing_force: FloatArray  # (k, 2 n_b): Fx, Fy of each bearing
    head_load: FloatArray  # (k, 4): Ra, Rb, Rc, M
    newton_iterations: npt.NDArray[np.uint8]


def empty_record(n_out: int, n_dof: int, n_bearings: int) -> Record:
    """Output arrays for n_out recorded steps."""
    return Record(
        np.empty((n_out, n_dof)),
        np.empty((n_out, n_dof)),
        np.empty((n_out, n_dof)),
        np.empty((n_out, 2 * n_bearings)),
        np.empty((n_out, 4)),
        np.empty(n_out, dtype=np.uint8),
    )


def couplings(stiffness: FloatArray, damping: FloatArray) -> tuple[UIntArray, FloatArray, FloatArray]:
    """Row-wise sparse form of K and C: the columns each DOF couples to, ascending, padded to one width."""
    n = stiffness.shape[0]
    rows = [np.flatnonzero((stiffness[i] != 0.0) | (damping[i] != 0.0)) for i in range(n)]
    # dofs.COUPLING_WIDTH for the 9-DOF rotor; the shell's bearing dampers couple a spindle DOF to one more
    width = max(dofs.COUPLING_WIDTH, *(len(r) for r in rows))
    cols = np.empty((n, width), dtype=np.uint64)  # unsigned: the compiled residual indexes without a fix-up
    k = np.zeros((n, width))
    c = np.zeros((n, width))
    for i, row in enumerate(rows):
        cols[i] = i
        cols[i, : len(row)] = row
        k[i, : len(row)] = stiffness[i, row]
        c[i, : len(row)] = damping[i, row]
    return cols, k, c


def bearing_table(bearings: tuple[Bearing, ...]) -> BearingTable:
    """One kernel_inputs.BEARING_ROW record per bearing."""
    table = np.zeros(len(bearings), dtype=BEARING_ROW)
    for row, bearing in zip(table, bearings, strict=True):
        row["kc"], row["clearance"], row["cage_ratio"] = bearing.kc, bearing.clearance, bearing.cage_ratio
    return table


def kernel_model(rotor: Rotor, settings: Settings) -> KernelModel:
    """The KernelModel of a rotor integrated with these settings (step settings.dt, s)."""
    dt = settings.dt
    a0 = 4.0 / (dt * dt)
    a1 = 2.0 / dt
    cols, k, c = couplings(rotor.stiffness, rotor.damping)
    counts = [b.n_rollers for b in rotor.bearings]
    return KernelModel(
        mass=rotor.mass,
        jac0=a0 * np.diag(rotor.mass) + a1 * rotor.damping + rotor.stiffness,
        coupling_dof=cols,
        coupling_k=k,
        coupling_c=c,
        lateral=rotor.dofs.bounded.copy(),
        lateral_ref=rotor.dofs.bounded_ref.copy(),
        bearing_rings=rotor.dofs.bearing_rings.copy(),
        bearing_table=bearing_table(rotor.bearings),
        roller_start=np.concatenate([[0], np.cumsum(counts)]).astype(np.uint64),
        roller_cos=np.concatenate([b.offset_cos for b in rotor.bearings]),
        roller_sin=np.concatenate([b.offset_sin for b in rotor.bearings]),
        picks=pick_arrays(rotor.loads.layout),
        pick_law=pick_law(rotor.loads),
        drive=Drive(float(rotor.omega), float(rotor.mean_torque)),
        mesh=Mesh(float(rotor.kgc), float(rotor.eps_gc), float(rotor.kh), float(rotor.eps_h), float(rotor.teeth)),
        settings=settings,
        shape=Shape(int(rotor.dofs.n), int(cols.shape[1]), rotor.dofs.shell),
    )

