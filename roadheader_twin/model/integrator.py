"""RotorIntegrator: the rotor's state kept between load blocks; the same object offline and in the node.

Feed it LoadBlocks in order (any sizes); it integrates as far as the loads it has allow and returns the
recorded states as a StateBlock. The first block must start at load sample 0: the initial state is the
static equilibrium under the t = 0 load with zero velocity (A-N5, A-T1).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from roadheader_twin.blocks import DOF_NAMES, LoadBlock, StateBlock
from roadheader_twin.config import TwinConfig
from roadheader_twin.errors import SimulationDivergedError
from roadheader_twin.model import newmark as nm
from roadheader_twin.model import slots
from roadheader_twin.model.equilibrium import LATERAL, bearing_terms, static_lateral
from roadheader_twin.model.loads import pick_arrays, pick_parameters
from roadheader_twin.model.projection import head_load
from roadheader_twin.model.rotor import Rotor, build_rotor, lateral_load_vector

FloatArray = npt.NDArray[np.float64]

FAILURES = {
    nm.NOT_FINITE: "state is NaN or infinite",
    nm.NO_CONVERGENCE: "Newton did not converge",
    nm.TOO_LARGE: "lateral displacement beyond integrator.max_displacement (non-physical)",
}


def kernel_parameters(config: TwinConfig, rotor: Rotor) -> FloatArray:
    """The scalar parameter vector of the Newmark kernel (slots nm.P_*)."""
    par = np.zeros(slots.N_PAR)
    integ, model = config.integrator, rotor.loads
    b1, b2 = rotor.bearings
    par[slots.P_DT] = integ.dt
    par[slots.P_TOL] = integ.tolerance
    par[slots.P_MAXIT] = integ.max_iterations
    par[slots.P_MAXDISP] = integ.max_displacement
    par[slots.P_OMEGA] = rotor.omega
    par[slots.P_MBAR] = rotor.mean_torque
    par[slots.P_KGC], par[slots.P_EPSGC] = rotor.kgc, rotor.eps_gc
    par[slots.P_KH], par[slots.P_EPSH] = rotor.kh, rotor.eps_h
    par[slots.P_TEETH] = rotor.teeth
    par[slots.P_KC1], par[slots.P_GAP1], par[slots.P_RATIO1] = b1.kc, b1.clearance, b1.cage_ratio
    par[slots.P_KC2], par[slots.P_GAP2], par[slots.P_RATIO2] = b2.kc, b2.clearance, b2.cage_ratio
    return pick_parameters(model, par)


class RotorIntegrator:
    """Newmark-beta + Newton over LoadBlocks (A-N1); outputs every `output_every` steps (A-N7)."""

    def __init__(self, config: TwinConfig, rotor: Rotor | None = None) -> None:
        self.config = config
        self.rotor = rotor if rotor is not None else build_rotor(config)
        integ = config.integrator
        self.dt = integ.dt
        self.output_every = integ.output_every
        self.output_period = self.dt * self.output_every
        self.steps_per_load = round(config.load.dt / self.dt)
        self.par = kernel_parameters(config, self.rotor)
        layout = self.rotor.loads.layout
        self._beta = pick_arrays(layout)
        b1, b2 = self.rotor.bearings
        self._rollers = (b1.offset_cos, b1.offset_sin, b2.offset_cos, b2.offset_sin)
        self.q = np.zeros(9)
        self.v = np.zeros(9)
        self.a = np.zeros(9)
        self.step = 0
        self.started = False
        self._z = np.zeros((0, layout.n_picks), dtype=np.float32)
        self._y = np.zeros((0, layout.n_picks), dtype=np.float32)
        self._load_first = 0
        self._status = np.zeros(3, dtype=np.int64)

    @property
    def time(self) -> float:
        """Sim time of the current state in s."""
        return self.step * self.dt

    def initial_state(self, block: LoadBlock) -> None:
        """Static equilibrium under the t = 0 load, zero velocity, a from the equations of motion (A-N5)."""
        rotor, par = self.rotor, self.par
        q = np.zeros(9)
        q[5] = -rotor.mean_torque / self.config.rotor.kt  # A-T1: phi1 = 0, phi2 = -Mbar/k_t
        loads = np.empty(4)
        for _ in range(3):  # phi_h and the load torque at t = 0 agree after a few passes
            head_load(q[8], block.z_factor, block.y_factor, 0, 0.0, *self._beta, par, loads)
            kgc0 = rotor.kgc * (1.0 + rotor.eps_gc * math.cos(rotor.teeth * q[5]))
            q[8] = q[5] - loads[3] / kgc0  # A-T1: phi_h = phi_2 - M(0)/k_gc
        stiffness = self.stiffness_at(0.0, q)
        k_lat = stiffness[np.ix_(LATERAL, LATERAL)]
        cages = (rotor.bearings[0].cage_ratio * q[2], rotor.bearings[1].cage_ratio * q[5])
        q[LATERAL] = static_lateral(k_lat, rotor.bearings, cages, lateral_load_vector(loads[0], loads[1]))
        force = np.array([0.0, 0.0, rotor.mean_torque, 0.0, 0.0, 0.0, loads[1], loads[0], -loads[3]])
        bearing_force, _ = bearing_terms(rotor.bearings, cages, q[LATERAL])
        internal = stiffness @ q
        internal[LATERAL] += bearing_force
        self.q = q
        self.v = np.zeros(9)
        self.a = (force - internal) / rotor.mass
        self._initial_loads = loads.copy()

    def stiffness_at(self, t: float, q: FloatArray) -> FloatArray:
        """K(t) with the mesh modulation of A-S2/A-S3 at the phase z (w t + phi_2)."""
        rotor = self.rotor
        k = rotor.stiffness.copy()
        mesh = math.cos(rotor.teeth * (rotor.omega * t + q[5]))
        for a, b, delta in (
            (5, 8, rotor.kgc * rotor.eps_gc * mesh),
            (3, 6, rotor.kh * rotor.eps_h * mesh),
            (4, 7, rotor.kh * rotor.eps_h * mesh),
        ):
            k[a, a] += delta
            k[b, b] += delta
            k[a, b] -= delta
            k[b, a] -= delta
        return k

    def _append_loads(self, block: LoadBlock) -> None:
        expected = self._load_first + self._z.shape[0]
        if block.first_index != expected:
            raise ValueError(f"load block starts at sample {block.first_index}, expected {expected}")
        self._z = np.concatenate([self._z, block.z_factor])
        self._y = np.concatenate([self._y, block.y_factor])

    def feed(self, block: LoadBlock) -> StateBlock:
        """Integrate as far as the loads allow; returns the states recorded on the way (maybe none)."""
        outputs: list[StateBlock] = []
        if not self.started:
            if block.first_index != 0:
                raise ValueError("the first load block must start at load sample 0")
            self.initial_state(block)
            self.started = True
            outputs.append(self._initial_output())
        self._append_loads(block)
        last_load = self._load_first + self._z.shape[0] - 1
        n_steps = last_load * self.steps_per_load - self.step
        if n_steps > 0:
            outputs.append(self._advance(n_steps))
        keep_from = self.step // self.steps_per_load
        if keep_from > self._load_first:
            self._z = self._z[keep_from - self._load_first :]
            self._y = self._y[keep_from - self._load_first :]
            self._load_first = keep_from
        return concatenate_states(outputs, self.output_period, self.step // self.output_every + 1)

    def _initial_output(self) -> StateBlock:
        cages = (self.rotor.bearings[0].cage_ratio * self.q[2], self.rotor.bearings[1].cage_ratio * self.q[5])
        bearing_force, _ = bearing_terms(self.rotor.bearings, cages, self.q[LATERAL])
        return StateBlock(
            0,
            self.output_period,
            self.q[None].copy(),
            self.v[None].copy(),
            self.a[None].copy(),
            bearing_force[None, :4].copy(),
            self._initial_loads[None].copy(),
            np.zeros(1, dtype=np.uint8),
        )

    def _advance(self, n_steps: int) -> StateBlock:
        first_out = self.step // self.output_every + 1
        n_out = (self.step + n_steps) // self.output_every - self.step // self.output_every
        out_q, out_v, out_a = np.empty((n_out, 9)), np.empty((n_out, 9)), np.empty((n_out, 9))
        out_fb, out_load = np.empty((n_out, 4)), np.empty((n_out, 4))
        out_iter = np.empty(n_out, dtype=np.uint8)
        self._status[:] = 0
        rotor = self.rotor
        step0 = self.step
        written = nm.newmark_advance(
            self.q,
            self.v,
            self.a,
            step0,
            n_steps,
            self.steps_per_load,
            self.output_every,
            self._z,
            self._y,
            self._load_first,
            rotor.mass,
            rotor.damping,
            rotor.stiffness,
            self.par,
            *self._beta,
            *self._rollers,
            out_q,
            out_v,
            out_a,
            out_fb,
            out_load,
            out_iter,
            self._status,
        )
        block = StateBlock(
            first_out,
            self.output_period,
            out_q[:written],
            out_v[:written],
            out_a[:written],
            out_fb[:written],
            out_load[:written],
            out_iter[:written],
        )
        code = int(self._status[0])
        if code != nm.OK:
            failed_step = int(self._status[1])
            self.step = failed_step - 1
            dof = int(self._status[2])
            error = SimulationDivergedError(
                failed_step * self.dt, DOF_NAMES[dof] if dof >= 0 else "?", FAILURES[code]
            )
            error.partial = block  # type: ignore[attr-defined]
            raise error
        self.step = step0 + n_steps
        return block


def concatenate_states(blocks: list[StateBlock], period: float, next_index: int) -> StateBlock:
    """Join consecutive StateBlocks (an empty list gives an empty block starting at next_index)."""
    blocks = [b for b in blocks if len(b)]
    if not blocks:
        empty9, empty4 = np.empty((0, 9)), np.empty((0, 4))
        return StateBlock(next_index, period, empty9, empty9, empty9, empty4, empty4, np.empty(0, np.uint8))
    if len(blocks) == 1:
        return blocks[0]
    return StateBlock(
        blocks[0].first_index,
        period,
        np.concatenate([b.q for b in blocks]),
        np.concatenate([b.qd for b in blocks]),
        np.concatenate([b.qdd for b in blocks]),
        np.concatenate([b.bearing_force for b in blocks]),
        np.concatenate([b.head_load for b in blocks]),
        np.concatenate([b.newton_iterations for b in blocks]),
    )
