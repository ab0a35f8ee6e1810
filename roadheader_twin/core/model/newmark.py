"""Newmark-beta, average acceleration (gamma = 1/2, beta = 1/4), with full Newton-Raphson (A-N1).

One compiled kernel advances the rotor over many steps. Per step n -> n+1 (t = (n+1) dt):
  * the pick loads are the float32 factors interpolated linearly in time (A-N2), projected with the pick
    angles w t + phi_h(n); the cage angles ratio (w t + phi_j(n)) and the mesh phase z (w t + phi_2(n)) use
    the previous step too (A-N3);
  * Newton on r(q) = M a + C v + K(t) q + F_b(q) - F with a = 4/dt^2 (q - q_n - dt v_n) - a_n and
    v = 2/dt (q - q_n) - v_n; the Jacobian 4/dt^2 M + 2/dt C + K(t) + dF_b/dq is exact (E-M7), so the
    iteration converges quadratically: it stops when max|dq| < tol.
The physics lives in system.py (K(t), F, residual, Jacobian, step check, output), bearing.py (F_b) and
linsolve.py (the solve); this module is the time loop, compiled per shape from one source (time_loop):
newmark_advance for MODEL.md's 9-DOF rotor, newmark_advance_any for the others (the shell, S-H1); kernel_for
picks one. Run with NUMBA_DISABLE_JIT=1 for the same algorithm as plain Python.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.dofs import (
    BEARINGS,
    COUPLING_WIDTH,
    HEAD_ANGLE_DOF,
    MESH_COUPLINGS,
    MOTOR_DOF,
    N_BEARINGS,
    N_DOF,
    PHI1,
    PHI2,
    PHIH,
)
from roadheader_twin.core.model.bearing import all_bearing_forces, all_roller_directions, all_roller_gaps, healthy_gaps
from roadheader_twin.core.model.faults import bearing_faults_on, force_faults_on
from roadheader_twin.core.model.jit import jit
from roadheader_twin.core.model.kernel_data import KernelModel, LoadWindow, Record, State
from roadheader_twin.core.model.kernel_inputs import FaultInputs
from roadheader_twin.core.model.linsolve import newton_solve, solve_lateral, solve_torsion
from roadheader_twin.core.model.projection import head_load, scaled_law
from roadheader_twin.core.model.system import (
    N_MESH,
    OK,
    Shape,
    add_fault_force,
    check_step,
    external_force,
    mesh_deltas,
    mesh_factor,
    newmark_rates,
    record_output,
    residual,
    set_bearing_jacobian,
    set_mesh_jacobian,
    spline_wear_deltas,
)

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


TORSION_DOFS = (PHI1, PHI2, PHIH)  # the torsional chain: the inertias the nominal rotation Theta(t) spins up

# The compiled time loop: advance `state` in place from step `step0` by n_steps under the faults (docs/faults.md;
# kernel_inputs.HEALTHY: none); returns the number of outputs written. loads.z/y[j - loads.first] hold the
# factors of load sample j. Every model.settings.output_every steps the state is written to out[k] (bearing
# forces from the last Newton evaluation, |dq| < tol away).
# status = [code, step, dof] is set when a step fails; the state is then left at the last good step.
TimeLoop = Callable[[State, KernelModel, FaultInputs, LoadWindow, int, int, Record, IntArray], int]

# MODEL.md's shape: 9 DOFs, dofs.COUPLING_WIDTH couplings per row, every outer ring grounded
DEFAULT_SHAPE = Shape(N_DOF, COUPLING_WIDTH, False)


def time_loop(shape: Shape | None, scheduled: bool = False) -> TimeLoop:
    """The time loop compiled for `shape` (n_dof DOFs, `width` couplings per row of K and C, outer rings on
    shell DOFs, S-H2, or all grounded), its values compiled in as constants (unrolled loops, no ring tests);
    None: the model's shape (KernelModel.shape) read when called (any shape, the shell S-H1).
    scheduled: the loop of a window whose operating point varies (S-O5: the LoadWindow's per-sample w, Theta,
    Z_ref, k_Y, h_max, Mbar, c_m), compiled apart so that the fixed-point loop carries none of it.

    Each call gives its own compiled function from this one source, compiled (or loaded from numba's cache,
    keyed by these values) at its first call only: a run compiles the loop it uses, not the others.
    """
    n_dof, width, rings_on_shell = shape if shape is not None else (0, 0, True)  # closure constants

    @jit
    def advance_steps(
        state: State,
        model: KernelModel,
        faults: FaultInputs,
        loads: LoadWindow,
        step0: int,
        n_steps: int,
        out: Record,
        status: IntArray,
    ) -> int:
        q, v, a = state.q, state.v, state.a
        mass, jac0 = model.mass, model.jac0
        coupling_dof, coupling_k, coupling_c = model.coupling_dof, model.coupling_k, model.coupling_c
        # The DOF tables every DOF set shares are dofs.py's module arrays, which numba compiles in as constants:
        # with the helpers' loops unrolled, every index is then known at compile time (measured ~130 ns/step
        # faster than passing them in the KernelModel, docs/BENCHMARKS.md). What the shell option changes (the
        # bounded DOFs and their reference, the outer rings, S-H2, S-H5) comes with the model.
        couplings, bearing_dofs = MESH_COUPLINGS, BEARINGS
        lateral, lateral_ref = model.lateral, model.lateral_ref
        bearing_table, bearing_rings = model.bearing_table, model.bearing_rings
        roller_start, roller_cos, roller_sin = model.roller_start, model.roller_cos, model.roller_sin
        beta_cos, beta_sin, beta0, radius = model.picks
        zfac, yfac, load_first = loads.z, loads.y, loads.first
        op_omega, op_theta, op_zref, op_ky = loads.omega, loads.theta, loads.z_ref, loads.k_y
        op_hmax, op_mbar, op_dcm = loads.h_max, loads.mean_torque, loads.motor_damping_change
        out_q, out_v, out_a, out_bearing, out_load, out_iter = out
        dims = Shape(n_dof, width, rings_on_shell) if n_dof > 0 else model.shape  # 9 DOFs, or 11 with the shell
        n = dims.n_dof
        # The packed inputs are unpacked once here: a tuple of arrays passed to a helper at every step would cost
        # reference counting (atomic operations) per call.
        dt, tol, max_iter, max_disp, output_every = model.settings  # s, -, -, m, - (A-N1, A-N7)
        omega, mean_torque = model.drive  # rad/s, N*m (A-L1, A-T2)
        mesh_par, law = model.mesh, model.pick_law
        per_load = loads.steps_per_load
        a0 = 4.0 / (dt * dt)
        a1 = 2.0 / dt
        dt_load = dt * per_load
        step_law = law  # the pick law at this step's operating point (S-O5)
        step_torque = mean_torque
        speed = omega  # rad/s, w(t)
        motor_slope = 0.0  # c_m(t) - c_m (N*m*s/rad, A-T2)
        spin_up = 0.0  # rad/s^2, dw/dt of this load step
        jac_t = jac0.copy()  # the constant Jacobian with this step's K(t)
        jac = jac0.copy()  # ... and the bearings' tangent of this iteration
        qn = np.empty(n)
        vn = np.empty(n)
        an = np.empty(n)
        res = np.empty(n)
        dq = np.empty(n)
        fext = np.zeros(n)
        deltas = np.empty(N_MESH)
        bearings = np.empty((N_BEARINGS, 5))
        head = np.empty(4)
        cos_dir = np.empty(roller_cos.shape[0])
        sin_dir = np.empty(roller_cos.shape[0])
        gaps = np.empty(roller_cos.shape[0])
        healthy_gaps(bearing_table, roller_start, gaps)
        gaps_vary = bearing_faults_on(faults)
        forces_vary = force_faults_on(faults)  # one test per block, not per step
        written = 0
        iter_max_interval = 0
        for s in range(n_steps):
            step = step0 + s + 1
            t = step * dt
            row = step // per_load - load_first
            w = (step % per_load) / per_load
            if scheduled:  # S-O5: the point of this step, w linear and Theta quadratic within the load step
                nxt = row + 1 if w > 0.0 else row
                tau = (step % per_load) * dt
                spin_up = (op_omega[nxt] - op_omega[row]) / dt_load
                speed = op_omega[row] + w * (op_omega[nxt] - op_omega[row])
                wt = op_theta[row] + tau * (op_omega[row] + 0.5 * w * (op_omega[nxt] - op_omega[row]))
                step_law = scaled_law(
                    law,
                    op_zref[row] + w * (op_zref[nxt] - op_zref[row]),
                    op_ky[row] + w * (op_ky[nxt] - op_ky[row]),
                    op_hmax[row] + w * (op_hmax[nxt] - op_hmax[row]),
                )
                step_torque = op_mbar[row] + w * (op_mbar[nxt] - op_mbar[row])
                motor_slope = op_dcm[row] + w * (op_dcm[nxt] - op_dcm[row])
                jac_t[MOTOR_DOF, MOTOR_DOF] = jac0[MOTOR_DOF, MOTOR_DOF] + a1 * motor_slope  # A-T2's c_m(t)
                jac[MOTOR_DOF, MOTOR_DOF] = jac_t[MOTOR_DOF, MOTOR_DOF]
            else:
                wt = omega * t
            # A-N3: angles of this step from the previous step's torsional perturbations.
            theta = wt + q[HEAD_ANGLE_DOF]
            head_load(theta, zfac, yfac, row, w, beta_cos, beta_sin, beta0, radius, step_law, head)
            external_force(step_torque, head, fext)
            if scheduled:  # the nominal rotation's angular acceleration on every torsional inertia (S-O5)
                fext[PHI2] = 0.0  # the one torsional entry external_force leaves as it is
                for i in TORSION_DOFS:
                    fext[i] -= mass[i] * spin_up
            if forces_vary:
                add_fault_force(faults.unbalance, speed, t, theta, fext)
            modulation = mesh_factor(mesh_par, wt, q)
            mesh_deltas(mesh_par, modulation, deltas)
            if forces_vary:
                spline_wear_deltas(faults.spline, mesh_par, modulation, t, deltas)
            set_mesh_jacobian(couplings, jac0, deltas, jac_t, jac)
            all_roller_directions(
                bearing_dofs, bearing_table, roller_start, roller_cos, roller_sin, wt, q, cos_dir, sin_dir
            )
            if gaps_vary:
                all_roller_gaps(bearing_dofs, bearing_table, roller_start, faults, wt, t, q, gaps)
            for i in range(n):
                qn[i] = q[i] + dt * v[i] + 0.5 * dt * dt * a[i]
            converged = False
            it = 0
            while it < max_iter:
                it += 1
                newmark_rates(qn, q, v, a, dt, a0, a1, vn, an, n)
                all_bearing_forces(
                    bearing_dofs, bearing_table, roller_start, qn, cos_dir, sin_dir, gaps, bearings, bearing_rings,
                    rings_on_shell, gaps_vary,
                )
                residual(
                    mass, coupling_dof, coupling_k, coupling_c, bearing_rings, dims, qn, vn, an, fext, deltas, bearings,
                    res,
                )
                if scheduled:  # A-T2: the motor slope of the set point in force, c_m(t) phi1'
                    res[MOTOR_DOF] -= motor_slope * vn[MOTOR_DOF]
                set_bearing_jacobian(bearing_dofs, bearings, jac_t, jac, bearing_rings, rings_on_shell)
                if n_dof == N_DOF:  # known when compiled: the chain elimination inlined, no test per iteration
                    solve_lateral(jac, res, dq)
                    solve_torsion(jac, res, dq)
                else:
                    newton_solve(jac, res, dq)
                largest = 0.0
                for i in range(n):
                    qn[i] += dq[i]
                    largest = max(largest, abs(dq[i]))
                if not math.isfinite(largest):
                    break
                if largest < tol:
                    converged = True
                    break
            newmark_rates(qn, q, v, a, dt, a0, a1, vn, an, n)
            code, bad_dof = check_step(lateral, qn, vn, an, dq, converged, max_disp, lateral_ref, n)
            if code != OK:
                status[0] = code
                status[1] = step
                status[2] = bad_dof
                return written
            for i in range(n):
                q[i] = qn[i]
                v[i] = vn[i]
                a[i] = an[i]
            iter_max_interval = max(iter_max_interval, it)
            if step % output_every == 0:
                record_output(out_q, out_v, out_a, out_bearing, out_load, out_iter, written, q, v, a, bearings, head,
                              iter_max_interval)
                iter_max_interval = 0
                written += 1
        return written

    return advance_steps


# MODEL.md's 9-DOF rotor, the shape as constants; every other shape (the shell, S-H1) read from the model; and
# the same two for windows whose operating point varies (S-O5), compiled at their first call only.
newmark_advance = time_loop(DEFAULT_SHAPE)
newmark_advance_any = time_loop(None)
newmark_scheduled = time_loop(DEFAULT_SHAPE, scheduled=True)
newmark_scheduled_any = time_loop(None, scheduled=True)


def kernel_for(model: KernelModel, scheduled: bool = False) -> TimeLoop:
    """The time loop for `model`, chosen by its shape: newmark_advance for MODEL.md's (DEFAULT_SHAPE: 9 DOFs,
    grounded rings), newmark_advance_any for any other (the shell, S-H1);
    scheduled: the loop of windows whose operating point varies (S-O5)."""
    shape = model.shape
    arrays = Shape(model.mass.shape[0], model.coupling_dof.shape[1], bool(np.any(model.bearing_rings >= 0)))
    if shape != arrays:  # the shape is the model's word; arrays of another shape are a defect of its making
        raise ValueError(f"kernel model of shape {tuple(shape)} holds arrays of shape {tuple(arrays)}")
    default = shape == DEFAULT_SHAPE
    if scheduled:
        return newmark_scheduled if default else newmark_scheduled_any
    return newmark_advance if default else newmark_advance_any
