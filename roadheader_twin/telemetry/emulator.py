"""The emulated machine's telemetry (S-T7): a second twin's rotor states -> the MachineState a controller reports.

For each RotorState block of the machine twin (`up --machine-emulator`):

* head_speed_rpm = (omega + mean phi_h') x 60 / (2 pi): the head's speed over the block (omega the set
  point, phi_h' the perturbation rate of eq 22);
* motor_power_kw = mean(T_1 x (omega + phi_1')) / 1000 with the motor torque T_1 = M_bar - c_m phi_1' of
  A-T2 (M_bar = P_cut / omega, c_m the slope of the torque-slip line): the motor's torque x speed;
* swing_m_per_min and rock_f from the typed operating point of the machine's configuration
  (core.model.operating.OperatingPoint.from_config: drive.swing_m_per_min, load.rock_f, S-O2), so an
  override `load.rock_f=8` of the machine is what it reports; rock_class "";
* motor current and boom angles: NaN (not modelled).

Stamped at the block's first sample (sim time), source "emulator", sequence = block count from 1.
"""

from __future__ import annotations

import math

import numpy as np

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.dofs import PHI1, PHIH
from roadheader_twin.core.model.operating import OperatingPoint
from roadheader_twin.telemetry.sample import MachineSample


class MachineEmulator:
    """Turns the machine twin's rotor states into MachineSamples (module text)."""

    def __init__(self, config: TwinConfig) -> None:
        from roadheader_twin.core.model.rotor import build_rotor

        rotor = build_rotor(config)
        self.omega = rotor.loads.kin.omega  # rad/s
        self.mean_torque = rotor.mean_torque  # N*m, M_bar (A-T2)
        self.motor_damping = rotor.motor_damping  # N*m*s/rad, c_m (A-T2)
        point = OperatingPoint.from_config(config)  # the point the machine runs at (S-O2)
        self.swing_m_per_min = point.swing_m_per_min  # m/min
        self.rock_f = point.rock_f  # -, Protodyakonov f
        self.sequence = 0

    def sample(self, block: StateBlock) -> MachineSample | None:
        """The machine state over one block (None for an empty block, the end-of-run marker)."""
        if len(block) == 0:
            return None
        self.sequence += 1
        phi1_rate = block.qd[:, PHI1]
        torque = self.mean_torque - self.motor_damping * phi1_rate
        power_w = float(np.mean(torque * (self.omega + phi1_rate)))
        speed = (self.omega + float(np.mean(block.qd[:, PHIH]))) * 60.0 / (2.0 * math.pi)
        return MachineSample(
            t_s=block.first_index * block.period,
            head_speed_rpm=speed,
            motor_power_kw=power_w * 1e-3,
            swing_m_per_min=self.swing_m_per_min,
            rock_f=self.rock_f,
            source="emulator",
            sequence=self.sequence,
        )
