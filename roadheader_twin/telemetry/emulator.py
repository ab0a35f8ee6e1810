"""The emulated machine's telemetry (S-T7): a second twin's rotor states -> the MachineState a controller reports.

For each RotorState block of the machine twin (`up --machine-emulator`):

* head_speed_rpm = (omega + mean phi_h') x 60 / (2 pi): the head's speed over the block (omega the set
  point, phi_h' the perturbation rate of eq 22);
* motor_power_kw = mean(T_1 x (omega + phi_1')) / 1000 with the motor torque T_1 = M_bar - c_m phi_1' of
  A-T2 (M_bar = P_cut / omega, c_m the slope of the torque-slip line): the motor's torque x speed;
* swing_m_per_min from the condition; rock_f from the condition's name (fp6 -> 6, fp10 -> 10: the paper's
  working conditions are named by their Protodyakonov f), NaN otherwise; rock_class "";
* motor current and boom angles: NaN (not modelled).

Stamped at the block's first sample (sim time), source "emulator", sequence = block count from 1.
"""

from __future__ import annotations

import math
import re

import numpy as np

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.dofs import PHI1, PHIH
from roadheader_twin.telemetry.sample import MachineSample

_FP = re.compile(r"^fp(\d+(?:\.\d+)?)$")


def condition_rock_f(condition: str) -> float:
    """Protodyakonov f of a condition named fp<f> (fp6 -> 6.0); NaN for any other name."""
    match = _FP.match(condition.strip().lower())
    return float(match.group(1)) if match else math.nan


class MachineEmulator:
    """Turns the machine twin's rotor states into MachineSamples (module text)."""

    def __init__(self, config: TwinConfig) -> None:
        from roadheader_twin.core.model.rotor import build_rotor

        rotor = build_rotor(config)
        self.omega = rotor.loads.kin.omega  # rad/s
        self.mean_torque = rotor.mean_torque  # N*m, M_bar (A-T2)
        self.motor_damping = rotor.motor_damping  # N*m*s/rad, c_m (A-T2)
        self.swing_m_per_min = config.drive.swing_m_per_min
        self.rock_f = condition_rock_f(config.condition)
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
