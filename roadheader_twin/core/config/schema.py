"""The configuration schema: frozen dataclasses whose field metadata hold unit, range or choices and spec tag.

Every leaf of TwinConfig is a key of the YAML files (`rotor.kb`, `shell.enabled`, ...); sensor_points is the one
free-form section (S-P1), read by config.sensor_points.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from roadheader_twin.core.dofs import ALL_DOF_NAMES

BASE_FILE = "xtr260.yaml"
CONDITIONS = ("fp6", "fp10", "fp6_paper", "fp6_hf", "fp6_paper_boom")  # config/<name>.yaml; fp6_paper: fp6
# calibrated to the paper; fp6_hf: fp6 with the high-frequency path (S-HF1..S-HF4); fp6_paper_boom: fp6_paper
# with the boom's modes (S-B1..S-B5)


def spec(
    unit: str = "-",
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = False,
    choices: tuple[str, ...] = (),
    tag: str = "",
) -> Any:
    """A schema field: unit, inclusive range [lo, hi] (lo exclusive if lo_open), choices and spec tag."""
    return field(
        metadata={"unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open, "choices": choices, "tag": tag}
    )


@dataclass(frozen=True)
class RotorConfig:
    """Table 1 masses, inertias, stiffnesses and damping ratios (eqs 22-31)."""

    m1: float = spec("kg", 0, lo_open=True, tag="T1")
    m2: float = spec("kg", 0, lo_open=True, tag="T1")
    mh: float = spec("kg", 0, lo_open=True, tag="T1")
    I1: float = spec("kg*m^2", 0, lo_open=True, tag="T1")
    I2: float = spec("kg*m^2", 0, lo_open=True, tag="T1")
    Ih: float = spec("kg*m^2", 0, lo_open=True, tag="T1")
    kb: float = spec("N/m", 0, lo_open=True, tag="T1")
    kt: float = spec("N*m/rad", 0, lo_open=True, tag="T1")
    kgc: float = spec("N*m/rad", 0, lo_open=True, tag="T1")
    kh: float = spec("N/m", 0, lo_open=True, tag="E-T2")
    xi_spindle: float = spec("-", 0, 1, tag="E-T4")
    xi_gc: float = spec("-", 0, 1, tag="T1")
    xi_h: float = spec("-", 0, 1, tag="A-D2")
    xi_bearing: float = spec("-", 0, 1, tag="A-D1")
    spline_teeth: int = spec("-", 1, 500, tag="T1")
    spline_module: float = spec("m", 0, lo_open=True, tag="A-G7")
    eps_gc: float = spec("-", 0, 0.9, tag="A-S2")
    eps_h: float = spec("-", 0, 0.9, tag="A-S3")


@dataclass(frozen=True)
class BearingConfig:
    """One rolling bearing, eqs 13-21."""

    n_rollers: int = spec("-", 3, 200, tag="T1")
    kc: float = spec("N/m^1.5", 0, lo_open=True, tag="E-T1")
    clearance: float = spec("m", 0, 1e-3, tag="T1")
    inner_radius: float = spec("m", 0, 2, lo_open=True, tag="A-B1")
    outer_radius: float = spec("m", 0, 2, lo_open=True, tag="A-B1")


@dataclass(frozen=True)
class BearingsConfig:
    """Both bearings: b1 on m1, b2 on m2 (A-B2)."""

    kc_scale: float = spec("-", 0, 1e4, lo_open=True, tag="A-B3")
    b1: BearingConfig = spec(tag="A-B2")
    b2: BearingConfig = spec(tag="A-B2")


@dataclass(frozen=True)
class HeadConfig:
    """Pick layout and engagement (A-G1 to A-G6)."""

    layout: str = spec(choices=("helical", "uniform"), tag="A-G3")
    lines: int = spec("-", 1, 200, tag="A-G1")
    helices: int = spec("-", 1, 8, tag="A-G1")
    line_spacing: float = spec("m", 0, 1, lo_open=True, tag="A-G2")
    r_tip: float = spec("m", 0, 5, lo_open=True, tag="A-G2")
    r_max: float = spec("m", 0, 5, lo_open=True, tag="A-G2")
    nose_length: float = spec("m", 0, 5, lo_open=True, tag="A-G2")
    helix_pitch_deg: float = spec("deg", -360, 360, tag="A-G3")
    engaged_from_deg: float = spec("deg", -180, 180, tag="A-G5")
    engaged_to_deg: float = spec("deg", -180, 180, tag="A-G5")


@dataclass(frozen=True)
class DriveConfig:
    """Head speed, swing speed and the motor's torque-slip line (section 4, A-T2)."""

    speed_rpm: float = spec("rev/min", 0, 1000, lo_open=True, tag="section 4")
    swing_m_per_min: float = spec("m/min", 0, 100, lo_open=True, tag="E-T6")
    slip: float = spec("-", 0, 1, lo_open=True, tag="A-T2")


@dataclass(frozen=True)
class ImpactsConfig:
    """Intermittent impact loads on the engaged picks (docs/model.md S-I1 to S-I5); off by default.

    Events arrive as a Poisson process of `rate_hz`; event k multiplies every pick's factors Z_i/Zbar_i and
    Y_i/Ybar_i by 1 + a_k sin(pi (t - t_k) / duration_s) over its half-sine pulse, a_k exponential with mean
    `amplitude`, thinned from a fixed candidate process with a fade-in (model/impacts.py, S-I5)."""

    enabled: bool = spec(choices=("true", "false"), tag="S-I1")
    rate_hz: float = spec("1/s", 0, 40, tag="S-I2")  # below model.impacts.MAX_RATE_HZ (S-I5)
    amplitude: float = spec("-", 0, 10, tag="S-I3")
    duration_s: float = spec("s", 0, 1, lo_open=True, tag="S-I4")


@dataclass(frozen=True)
class LoadConfig:
    """Random pick loads, eqs 1-8 (E-L*, A-L*), and the impact option (S-I*)."""

    P_cut: float = spec("W", 0, 1e8, lo_open=True, tag="A-L1")
    k_Y: float = spec("-", 0, 10, tag="A-L3")
    V_Z: float = spec("-", 0, 1, tag="A-L4")
    V_Y: float = spec("-", 0, 1, tag="A-L4")
    R_ZY: float = spec("-", -1, 1, tag="A-L5")
    rock_f: float = spec("-", 0, 30, lo_open=True, tag="S-O2")
    rock_law: str = spec(choices=("held", "power"), tag="S-O7")
    alpha: float | None = spec("1/s", 0, 1e6, lo_open=True, tag="A-L6")
    C1: float = spec("-", 0, 100, tag="A-L7")
    C2: float = spec("cm", 0, 100, tag="A-L7")
    C3: float = spec("-", 0, 100, tag="A-L7")
    dt: float = spec("s", 0, 0.1, lo_open=True, tag="A-N2")
    rho_mode: str = spec(choices=("ou", "uniform"), tag="E-L2")
    eta3_mode: str = spec(choices=("ar1", "white"), tag="A-L5")
    impacts: ImpactsConfig = spec(tag="S-I1")


@dataclass(frozen=True)
class IntegratorConfig:
    """Newmark-beta with full Newton (A-N1) and the run's time frame (A-N5, A-N7)."""

    method: str = spec(choices=("newmark",), tag="A-N1")
    dt: float = spec("s", 0, 1e-2, lo_open=True, tag="A-N1")
    tolerance: float = spec("m", 0, 1e-3, lo_open=True, tag="A-N1")
    max_iterations: int = spec("-", 1, 100, tag="A-N1")
    output_every: int = spec("-", 1, 10000, tag="A-N7")
    warmup: float = spec("s", 0, 100, tag="A-N5")
    max_displacement: float = spec("m", 0, 1, lo_open=True)
    step_control: str = spec(choices=("fixed", "period_error"))
    period_error: float = spec("-", 0, 0.5, lo_open=True)
    control_band_hz: float = spec("Hz", 0, 1e5, lo_open=True)


@dataclass(frozen=True)
class SensorConfig:
    """Virtual accelerometers: a SCADAS-like acquisition of the rotor's accelerations."""

    sample_rate: float = spec("Hz", 1, 1e5)
    block_size: int = spec("-", 1, 1_000_000)
    cutoff_ratio: float = spec("-", 0, 0.5, lo_open=True)
    noise_density: float = spec("(m/s^2)/sqrt(Hz)", 0, 10)
    sensitivity: float = spec("V/(m/s^2)", 0, 100, lo_open=True)
    imu_rate: float = spec("Hz", 0, 1e4, lo_open=True)
    seed_offset: int = spec("-", 0, 2**31)
    mount_hz: float = spec("Hz", 0, 1e6, tag="S-HF3")  # 0: an ideal sensor (no mount resonance)
    mount_zeta: float = spec("-", 0, 1, lo_open=True, tag="S-HF3")


@dataclass(frozen=True)
class BoomConfig:
    """The cantilever arm as a modal model (docs/model.md S-B1 to S-B5); off by default, needs shell.enabled.

    Per plane a rigid mode on the cylinders (slew: x, lift: y) and the first bending mode (bend_x, bend_y):
    frequency in Hz of the arm without the rotor (0: the mode is left out), modal mass in kg at the spline end,
    damping ratio (config/boom_modes.py). With it on, shell.m_s, k_s and xi_s are not used."""

    enabled: bool = spec(choices=("true", "false"), tag="S-B1")
    slew_hz: float = spec("Hz", 0, 100, tag="S-B1")
    slew_mass: float = spec("kg", 100, 1e6, tag="S-B1")
    slew_xi: float = spec("-", 0, 1, tag="S-B2")
    bend_x_hz: float = spec("Hz", 0, 100, tag="S-B1")
    bend_x_mass: float = spec("kg", 100, 1e6, tag="S-B1")
    bend_x_xi: float = spec("-", 0, 1, tag="S-B2")
    lift_hz: float = spec("Hz", 0, 100, tag="S-B1")
    lift_mass: float = spec("kg", 100, 1e6, tag="S-B1")
    lift_xi: float = spec("-", 0, 1, tag="S-B2")
    bend_y_hz: float = spec("Hz", 0, 100, tag="S-B1")
    bend_y_mass: float = spec("kg", 100, 1e6, tag="S-B1")
    bend_y_xi: float = spec("-", 0, 1, tag="S-B2")


@dataclass(frozen=True)
class ShellConfig:
    """The cantilever shell under the bearings' outer rings (docs/model.md S-H1 to S-H5); off by default.

    A lumped mass m_s on the boom's lateral stiffness k_s (x and y alike) with damping ratio xi_s; the
    bearing deflection of eqs 13-21 is spindle minus shell. A point `offset` m back from the spline end on an
    arm of `length` m reads the shell motion times the cantilever shape psi (channels.py, S-H4)."""

    enabled: bool = spec(choices=("true", "false"), tag="S-H1")
    m_s: float = spec("kg", 100, 1e5, tag="S-H1")
    k_s: float = spec("N/m", 1e5, 1e10, tag="S-H1")
    xi_s: float = spec("-", 0, 1, tag="S-H3")
    length: float = spec("m", 0, 20, lo_open=True, tag="S-H4")
    boom: BoomConfig = spec(tag="S-B1")


@dataclass(frozen=True)
class HfPathConfig:
    """The high-frequency path (docs/model.md S-HF1 to S-HF4); off by default.

    Each bearing's outer ring sits in a housing: x, y DOFs of modal mass m_bj on the structure under it (ground
    or the shell) with the stiffness that puts the housing alone at f_bj, damping ratio zeta (model/housing.py)."""

    enabled: bool = spec(choices=("true", "false"), tag="S-HF1")
    m_b1: float = spec("kg", 1, 1e4, tag="S-HF1")
    f_b1: float = spec("Hz", 100, 5e4, tag="S-HF1")
    m_b2: float = spec("kg", 1, 1e4, tag="S-HF1")
    f_b2: float = spec("Hz", 100, 5e4, tag="S-HF1")
    zeta: float = spec("-", 0, 0.5, tag="S-HF2")


@dataclass(frozen=True)
class SensorPointConfig:
    """One channel `<point>.<axis>` of the virtual accelerometers (docs/model.md S-P1 to S-P3).

    Either a linear combination of DOF accelerations (terms: DOF name -> weight, dofs.ALL_DOF_NAMES), or a
    point on a body at `offset` m from its reference end (body "shell": the spline end, S-H4)."""

    name: str
    terms: tuple[tuple[str, float], ...] = ()
    body: str = ""
    offset: float = 0.0
    direction: str = ""  # LMS direction; "" = from the axis (ax +X, ay +Y, az +Z, alpha +RZ)

    @property
    def point(self) -> str:
        """The measurement point: the name before the last dot."""
        return self.name.rpartition(".")[0]

    @property
    def axis(self) -> str:
        """The axis: the name after the last dot."""
        return self.name.rpartition(".")[2]


FAULT_BEARINGS = ("b1", "b2")


@dataclass(frozen=True)
class BearingWearFault:
    """Radial clearance of one bearing growing from `onset` (docs/faults.md F-W1 to F-W4).

    gamma(t) = gamma_0 + clearance_rate (t - onset), capped at clearance_final when that exceeds gamma_0;
    with clearance_rate 0 the clearance steps to clearance_final at onset. Off: rate 0 and final <= gamma_0."""

    bearing: str = spec(choices=FAULT_BEARINGS, tag="F-W1")
    clearance_rate: float = spec("m/s", 0, 1e-3, tag="F-W2")
    clearance_final: float = spec("m", 0, 5e-3, tag="F-W3")
    onset: float = spec("s", 0, 1e6, tag="F-W4")


@dataclass(frozen=True)
class RaceDefectFault:
    """A local dent in a race of one bearing: rollers over it lose `depth` of contact deflection (F-D1 to F-D6).

    Outer race fixed in space, the dent centred at angle_deg (CCW from +x); inner race turning with the
    spindle, the dent at angle_deg + (w t + phi_j) (E-M2). angle_deg auto: the centre of the load zone
    at the mean-load equilibrium. Off: depth 0."""

    bearing: str = spec(choices=FAULT_BEARINGS, tag="F-D1")
    race: str = spec(choices=("outer", "inner"), tag="F-D2")
    depth: float = spec("m", 0, 1e-3, tag="F-D3")
    width_deg: float = spec("deg", 0, 90, lo_open=True, tag="F-D4")
    angle_deg: float | None = spec("deg", -360, 360, tag="F-D5")
    profile: str = spec(choices=("rectangular", "cosine"), tag="F-D6")
    onset: float = spec("s", 0, 1e6, tag="F-D7")


@dataclass(frozen=True)
class LostPicksFault:
    """Picks removed from the layout from `onset`: their Z and Y are zero (F-P1, F-P2). Off: no picks.

    Pick numbers are 0-based in layout order: helix k, line j -> k * head.lines + j (A-G1, A-G3)."""

    picks: tuple[int, ...] = spec("-", 0, 10_000, tag="F-P1")
    onset: float = spec("s", 0, 1e6, tag="F-P2")


@dataclass(frozen=True)
class UnbalanceFault:
    """A head mass eccentricity m e: a force m e w^2 on the head turning with it at 1 x f_r (F-U1 to F-U3)."""

    mass_eccentricity: float = spec("kg*m", 0, 1e3, tag="F-U1")
    angle_deg: float = spec("deg", -360, 360, tag="F-U2")
    onset: float = spec("s", 0, 1e6, tag="F-U3")


@dataclass(frozen=True)
class SplineWearFault:
    """Spline wear from `onset`: k_gc (1 - kgc_loss) and the modulation eps_gc grown by eps_gc (F-S1 to F-S3)."""

    kgc_loss: float = spec("-", 0, 0.9, tag="F-S1")
    eps_gc: float = spec("-", 0, 0.9, tag="F-S2")
    onset: float = spec("s", 0, 1e6, tag="F-S3")


@dataclass(frozen=True)
class FaultsConfig:
    """Injectable faults for condition monitoring (docs/faults.md); all off by default."""

    bearing_wear: BearingWearFault = spec()
    race_defect: RaceDefectFault = spec()
    lost_picks: LostPicksFault = spec()
    unbalance: UnbalanceFault = spec()
    spline_wear: SplineWearFault = spec()


@dataclass(frozen=True)
class TwinConfig:
    """A fully resolved, validated configuration."""

    condition: str = spec()
    rotor: RotorConfig = spec()
    bearings: BearingsConfig = spec()
    head: HeadConfig = spec()
    drive: DriveConfig = spec()
    load: LoadConfig = spec()
    integrator: IntegratorConfig = spec()
    sensor: SensorConfig = spec()
    faults: FaultsConfig = spec()
    shell: ShellConfig = spec(tag="S-H1")
    hf_path: HfPathConfig = spec(tag="S-HF1")
    sensor_points: tuple[SensorPointConfig, ...] = spec(tag="S-P1")

    def to_dict(self) -> dict[str, Any]:
        """The configuration as plain data (alpha None is written as 'auto')."""
        data = dataclasses.asdict(self)
        data["sensor_points"] = {p.name: sensor_point_dict(p) for p in self.sensor_points}
        if data["load"]["alpha"] is None:
            data["load"]["alpha"] = "auto"
        defect = data["faults"]["race_defect"]
        if defect["angle_deg"] is None:
            defect["angle_deg"] = "auto"
        data["faults"]["lost_picks"]["picks"] = list(data["faults"]["lost_picks"]["picks"])
        return data


OPTIONAL_DEFAULTS: dict[str, Any] = {"condition": "custom"}

SCENARIO_SECTION = "scenario"  # a condition's timed operating points (docs/sync.md, S-O6), read by model.scenario
POINTS_SECTION = "sensor_points"  # free-form: sensor_points.<point>.<axis>.<term> (S-P1), not a schema leaf
POINT_DOF_NAMES = ALL_DOF_NAMES  # every DOF a sensor point may weigh (model.dofs)
POINT_BODIES = ("shell",)
POINT_DIRECTIONS = ("+X", "+Y", "+Z", "-X", "-Y", "-Z", "+RX", "+RY", "+RZ")
POINT_WEIGHT_RANGE = 1e3  # |weight| of a term at most this


def sensor_point_dict(point: SensorPointConfig) -> dict[str, Any]:
    """A sensor point as the YAML mapping it is read from."""
    data: dict[str, Any] = dict(point.terms)
    if point.body:
        data["body"], data["offset"] = point.body, point.offset
    if point.direction:
        data["direction"] = point.direction
    return data


