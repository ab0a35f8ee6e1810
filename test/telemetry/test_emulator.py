"""The emulated machine's telemetry (S-T7) against its analytic values on synthetic rotor states.

With phi_1' = A sin(2 pi f t) over whole periods, the motor's power T_1 (omega + phi_1') with
T_1 = M_bar - c_m phi_1' (A-T2) averages to M_bar omega - c_m A^2 / 2; with phi_h' = delta the head speed is
(omega + delta) x 60 / (2 pi). M_bar omega is the condition's cutting power P_cut (A-L1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from roadheader_twin.core.blocks import StateBlock
from roadheader_twin.core.config import load_config
from roadheader_twin.core.dofs import PHI1, PHIH
from roadheader_twin.telemetry.emulator import MachineEmulator

N, PERIOD = 1000, 1e-4  # one 0.1 s block at the output interval (A-N7)


def block(first_index: int, phi1_amplitude: float, head_rate: float) -> StateBlock:
    t = (first_index + np.arange(N)) * PERIOD
    qd = np.zeros((N, 9))
    qd[:, PHI1] = phi1_amplitude * np.sin(2 * np.pi * 50.0 * t)  # 5 whole periods in the block
    qd[:, PHIH] = head_rate
    zeros = np.zeros((N, 9))
    return StateBlock(first_index, PERIOD, zeros, qd, zeros, np.zeros((N, 4)), np.zeros((N, 4)),
                      np.zeros(N, dtype=np.uint8))


@pytest.mark.parametrize("condition", ["fp6", "fp10"])
def test_power_and_speed_are_the_motors_torque_times_speed(condition: str) -> None:
    config = load_config(condition)
    emulator = MachineEmulator(config)
    omega = config.drive.speed_rpm * 2 * math.pi / 60
    assert emulator.mean_torque * emulator.omega == pytest.approx(config.load.P_cut, rel=1e-12)
    amplitude, delta = 0.2, -0.05
    first = emulator.sample(block(0, amplitude, delta))
    second = emulator.sample(block(N, amplitude, delta))
    assert first is not None and second is not None
    expected_kw = (emulator.mean_torque * omega - emulator.motor_damping * amplitude**2 / 2) * 1e-3
    assert first.motor_power_kw == pytest.approx(expected_kw, rel=1e-9)
    assert first.head_speed_rpm == pytest.approx((omega + delta) * 60 / (2 * math.pi), rel=1e-12)
    assert (first.t_s, second.t_s) == (0.0, pytest.approx(0.1))
    assert (first.sequence, second.sequence, first.source) == (1, 2, "emulator")
    assert first.swing_m_per_min == config.drive.swing_m_per_min
    assert first.rock_f == float(condition[2:]) and math.isnan(first.motor_current_a)


def test_the_end_of_run_marker_gives_no_sample() -> None:
    emulator = MachineEmulator(load_config("fp6"))
    empty = StateBlock(5, PERIOD, np.zeros((0, 9)), np.zeros((0, 9)), np.zeros((0, 9)), np.zeros((0, 4)),
                       np.zeros((0, 4)), np.zeros(0, dtype=np.uint8))
    assert emulator.sample(empty) is None


def test_f_and_swing_are_the_configured_operating_point_not_the_conditions_name() -> None:
    config = load_config("fp6", ["load.rock_f=8.5", "drive.swing_m_per_min=1.2"])
    sample = MachineEmulator(config).sample(block(0, 0.0, 0.0))
    assert sample is not None
    assert (sample.rock_f, sample.swing_m_per_min) == (8.5, 1.2)  # an fp6 name, an f = 8.5 machine
