"""RotorIntegrator: the rotor's state kept between load blocks; the same object offline and in the node.

Feed it LoadBlocks in order (any sizes); it integrates as far as the loads it has allow and returns the
recorded states as a StateBlock. The first block must start at load sample 0: the initial state is the
static equilibrium under the t = 0 load with zero velocity (A-N5, A-T1). The in-kernel faults (docs/faults.md)
are the configuration's and can be changed between feeds (set_faults, a block boundary); the initial state is
the equilibrium of the healthy bearings.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.blocks import LoadBlock, StateBlock
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.dofs import BEARINGS, PHI2, PHIH
from roadheader_twin.core.model import system
from roadheader_twin.core.model.bearing import cage_angle
from roadheader_twin.core.model.equilibrium import bearing_terms, static_lateral
from roadheader_twin.core.model.faults import active_faults, fault_inputs
from roadheader_twin.core.model.kernel_data import (
    LoadWindow,
    State,
    empty_record,
    integrator_settings,
    kernel_model,
)
from roadheader_twin.core.model.kernel_inputs import HEALTHY
from roadheader_twin.core.model.loads import operating_schedule
from roadheader_twin.core.model.newmark import kernel_for
from roadheader_twin.core.model.projection import head_load
from roadheader_twin.core.model.rotor import Rotor, build_rotor, lateral_load_vector
from roadheader_twin.core.model.signatures import load_zone_angle
from roadheader_twin.errors import SimulationDivergedError

FloatArray = npt.NDArray[np.float64]

FAILURES = {
    system.NOT_FINITE: "state is NaN or infinite",
    system.NO_CONVERGENCE: "Newton did not converge",
    system.TOO_LARGE: "lateral displacement beyond integrator.max_displacement (non-physical)",
}


class RotorDivergedError(SimulationDivergedError):
    """A failed step; `partial` holds every state recorded since the last feed() returned (the initial state
    included when it fails in the first block)."""

    def __init__(self, time_s: float, dof: str, what: str, partial: StateBlock) -> None:
        super().__init__(time_s, dof, what)
        self.partial = partial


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
        self.model = kernel_model(self.rotor, integrator_settings(config))
        # the run's operating points (S-O5): the condition's until a change is added (a scenario, a live request)
        self.schedule = operating_schedule(config, self.rotor.loads)
        self.faults = HEALTHY  # the in-kernel faults (kernel_inputs.FaultInputs): the configuration's, next line
        self.set_faults(config)
        self._kernel = kernel_for(self.model)
        self.dofs = self.rotor.dofs
        self.q = np.zeros(self.dofs.n)
        self.v = np.zeros(self.dofs.n)
        self.a = np.zeros(self.dofs.n)
        self.step = 0
        self.started = False
        n_picks = self.rotor.loads.layout.n_picks
        self._z = np.zeros((0, n_picks), dtype=np.float32)
        self._y = np.zeros((0, n_picks), dtype=np.float32)
        self._load_first = 0
        self._status = np.zeros(3, dtype=np.int64)
        self._initial_loads = np.zeros(4)

    def set_faults(self, config: TwinConfig) -> None:
        """Take the in-kernel faults (bearing wear, race defect, unbalance, spline wear) of `config`'s faults
        section from the next step on; their onsets are sim times. Lost picks act on the load blocks
        (faults.LostPicks), not here. Faults off: the healthy parameters, bit for bit."""
        defect = config.faults.race_defect
        angle = 0.0
        if "race_defect" in active_faults(config):
            angle = (
                load_zone_angle(config, defect.bearing, self.rotor)
                if defect.angle_deg is None
                else math.radians(defect.angle_deg)
            )
        self.faults = fault_inputs(config, angle)

    @property
    def time(self) -> float:
        """Sim time of the current state in s."""
        return self.step * self.dt

    def cage_angles(self, t: float, q: FloatArray) -> tuple[float, ...]:
        """Cage angle of each bearing in rad at time t (s) and state q (eq 15, A-N3)."""
        omega = self.rotor.omega
        return tuple(
            float(cage_angle(bearing.cage_ratio, omega, t, float(q[dof])))
            for bearing, (_, _, dof) in zip(self.rotor.bearings, BEARINGS, strict=True)
        )

    def initial_state(self, block: LoadBlock) -> None:
        """Static equilibrium under the t = 0 load, zero velocity, a from the equations of motion (A-N5)."""
        rotor, model = self.rotor, self.model
        dofs = self.dofs
        lateral, pairs = dofs.lateral, dofs.bearings_lateral()
        q = np.zeros(dofs.n)
        q[PHI2] = -rotor.mean_torque / self.config.rotor.kt  # A-T1: phi1 = 0, phi2 = -Mbar/k_t
        loads = np.empty(4)
        for _ in range(3):  # phi_h and the load torque at t = 0 agree after a few passes
            head_load(q[PHIH], block.z_factor, block.y_factor, 0, 0.0, *model.picks, model.pick_law, loads)
            kgc0 = system.mesh_stiffness(model.mesh, system.mesh_factor(model.mesh, 0.0, q))
            q[PHIH] = q[PHI2] - loads[3] / kgc0  # A-T1: phi_h = phi_2 - M(0)/k_gc(0)
        stiffness = self.stiffness_at(0.0, q)
        k_lat = stiffness[np.ix_(lateral, lateral)]
        cages = self.cage_angles(0.0, q)
        load_lat = lateral_load_vector(loads[0], loads[1], dofs)
        q[lateral] = static_lateral(k_lat, rotor.bearings, cages, load_lat, pairs=pairs)
        force = np.zeros(dofs.n)
        system.external_force(model.drive.mean_torque, loads, force)
        bearing_force, _ = bearing_terms(rotor.bearings, cages, q[lateral], pairs)
        internal = stiffness @ q
        internal[lateral] += bearing_force
        self.q = q
        self.v = np.zeros(dofs.n)
        self.a = (force - internal) / rotor.mass
        self._initial_loads = loads.copy()

    def stiffness_at(self, t: float, q: FloatArray) -> FloatArray:
        """K(t) with the mesh modulation of A-S2/A-S3 at the phase z (w t + phi_2)."""
        return system.stiffness_at(self.rotor.stiffness, self.model.drive, self.model.mesh, self.faults.spline, t, q)

    def _append_loads(self, block: LoadBlock) -> None:
        expected = self._load_first + self._z.shape[0]
        if block.first_index != expected:
            raise ValueError(f"load block starts at sample {block.first_index}, expected {expected}")
        self._z = np.concatenate([self._z, block.z_factor])
        self._y = np.concatenate([self._y, block.y_factor])

    def feed(self, block: LoadBlock) -> StateBlock:
        """Integrate as far as the loads allow; returns the states recorded on the way (maybe none).

        A failing step raises RotorDivergedError whose `partial` holds what this call recorded before it
        (the initial state too, in the first call).
        """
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
        next_index = self.step // self.output_every + 1
        if n_steps > 0:
            try:
                outputs.append(self._advance(n_steps))
            except RotorDivergedError as error:
                outputs.append(error.partial)
                error.partial = concatenate_states(outputs, self.output_period, next_index, self.dofs.n)
                raise
        keep_from = self.step // self.steps_per_load
        if keep_from > self._load_first:
            self._z = self._z[keep_from - self._load_first :]
            self._y = self._y[keep_from - self._load_first :]
            self._load_first = keep_from
        return concatenate_states(outputs, self.output_period, self.step // self.output_every + 1, self.dofs.n)

    def _initial_output(self) -> StateBlock:
        cages = self.cage_angles(0.0, self.q)
        pairs = self.dofs.bearings_lateral()
        force, _ = bearing_terms(self.rotor.bearings, cages, self.q[self.dofs.lateral], pairs)
        if self.dofs.shell:  # the rings' reactions sum on the shared shell DOFs: take each bearing's own
            force = np.zeros_like(force)
            for bearing, angle, (ix, iy, rx, ry) in zip(self.rotor.bearings, cages, pairs, strict=True):
                one, _ = bearing_terms((bearing,), (angle,), self.q[self.dofs.lateral], ((ix, iy, rx, ry),))
                force[ix], force[iy] = one[ix], one[iy]
        bearing_force = np.array([[force[ix], force[iy]] for ix, iy, _, _ in pairs]).reshape(1, -1)
        return StateBlock(
            0,
            self.output_period,
            self.q[None].copy(),
            self.v[None].copy(),
            self.a[None].copy(),
            bearing_force,
            self._initial_loads[None].copy(),
            np.zeros(1, dtype=np.uint8),
        )

    def _load_window(self) -> LoadWindow:
        """The kernel's LoadWindow over the loads held: with the operating point of each sample once the
        schedule's first change is within reach (S-O5), the fixed-point window before (bit for bit)."""
        last = self._load_first + self._z.shape[0] - 1
        if not self.schedule.varies_by(last):
            return LoadWindow(self._z, self._y, self._load_first, self.steps_per_load)
        window = self.schedule.window(self._load_first, last + 1)
        point = window.loads
        return LoadWindow(
            self._z, self._y, self._load_first, self.steps_per_load, True, window.omega, window.theta,
            point.z_ref, point.k_y, point.h_max, point.mean_torque, point.motor_damping - self.rotor.motor_damping,
        )

    def _advance(self, n_steps: int) -> StateBlock:
        first_out = self.step // self.output_every + 1
        n_out = (self.step + n_steps) // self.output_every - self.step // self.output_every
        out = empty_record(n_out, self.dofs.n, len(self.rotor.bearings))
        self._status[:] = 0
        step0 = self.step
        loads = self._load_window()
        state = State(self.q, self.v, self.a)
        kernel = self._kernel if not loads.varying else kernel_for(self.model, scheduled=True)
        written = kernel(state, self.model, self.faults, loads, step0, n_steps, out, self._status)
        block = StateBlock(
            first_out,
            self.output_period,
            out.q[:written],
            out.qd[:written],
            out.qdd[:written],
            out.bearing_force[:written],
            out.head_load[:written],
            out.newton_iterations[:written],
        )
        code = int(self._status[0])
        if code != system.OK:
            failed_step = int(self._status[1])
            self.step = failed_step - 1
            dof = int(self._status[2])
            raise RotorDivergedError(
                failed_step * self.dt, self.dofs.names[dof] if dof >= 0 else "?", FAILURES[code], block
            )
        self.step = step0 + n_steps
        return block


def concatenate_states(blocks: list[StateBlock], period: float, next_index: int, n_dof: int = 9) -> StateBlock:
    """Join consecutive StateBlocks (an empty list gives an empty block of n_dof DOFs starting at next_index)."""
    blocks = [b for b in blocks if len(b)]
    if not blocks:
        empty_q, empty4 = np.empty((0, n_dof)), np.empty((0, 4))
        return StateBlock(next_index, period, empty_q, empty_q, empty_q, empty4, empty4, np.empty(0, np.uint8))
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
