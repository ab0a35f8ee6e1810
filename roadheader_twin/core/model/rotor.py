"""The 9-DOF lateral-torsional rotor, eqs 22-31 with E-M3 to E-M9, A-T1, A-T2, A-S1 to A-S3, A-D1, A-D2.

q = [x1, y1, phi1, x2, y2, phi2, xh, yh, phih] (eq 22, E-M9). In matrix form
    M q'' + C q' + K(t) q + F_b(q, t) = F(t)
where K(t) holds k_b, k_t, k_h and the mesh stiffness k_gc(t) = k_gc [1 + eps_gc cos(z (w t + phi2))] (A-S2)
(k_h optionally modulated the same way, A-S3), F_b the Hertz bearing forces on m1 and m2 (E-M7, A-B2), and
F = [0, 0, Mbar, 0, 0, 0, Rb, Ra, -M] with the motor torque T1 = Mbar - c_m phi1' (A-T2; c_m sits in C) and
the load torque entering as -M (E-M8). The equations are solved in dimensional form (E-M11); T_1 is the only
input torque (E-M10); no gravity and no axial DOF, R_c is computed but unused (A-N6).

With shell.enabled (S-H1 to S-H5) q gains x_s, y_s of the lumped cantilever shell: mass m_s, stiffness k_s
and damper c_s to ground (the boom), the bearings' outer rings on it (deflection spindle minus shell, S-H2),
the bearing dampers c1, c2 between spindle and shell. With shell.boom.enabled (S-B1 to S-B5) the structure under
the outer rings is the arm's modal model instead (config/boom_modes.py): x_s, y_s the spline end, plus one internal DOF
per further mode of each plane.

With hf_path.enabled (S-HF1, S-HF2) q gains a housing per bearing on that structure (model/housing.py): the
outer ring is the housing, the bearing dampers act between journal and housing.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config import TwinConfig
from roadheader_twin.core.config.boom_modes import PlaneRealisation, structure_realisations
from roadheader_twin.core.dofs import (
    N_DOF,
    PHI1,
    PHI2,
    PHIH,
    ROTOR_DOFS,
    X1,
    X2,
    XH,
    XS,
    Y1,
    Y2,
    YH,
    YS,
    DofSet,
    plane_dofs,
    structure_of,
    with_housings,
)
from roadheader_twin.core.model.bearing import Bearing, make_bearing
from roadheader_twin.core.model.coupling import add_coupling
from roadheader_twin.core.model.equilibrium import EquilibriumError, cage_averaged
from roadheader_twin.core.model.housing import housing_damping, housing_mass_stiffness, housings
from roadheader_twin.core.model.loads import LoadModel, head_loads, load_model
from roadheader_twin.core.model.system import external_force
from roadheader_twin.errors import TwinError

FloatArray = npt.NDArray[np.float64]

# The configuration keys that set the lateral stiffness the static equilibrium must find (A-N5, A-D1).
LATERAL_KEYS = ("rotor.kb", "rotor.kh", "bearings.b1.kc", "bearings.b2.kc", "bearings.kc_scale")


class ModelError(TwinError):
    """The configuration passes the schema but gives a system the integrator cannot run (exit code 2)."""

    exit_code = 2


@dataclass(frozen=True)
class Rotor:
    """Everything the integrator needs, in SI units."""

    mass: FloatArray = field(repr=False)  # (9,) kg or kg*m^2 (diagonal of M)
    stiffness: FloatArray = field(repr=False)  # (9, 9) K with the mean k_gc and k_h
    damping: FloatArray = field(repr=False)  # (9, 9) C, motor slope c_m included (A-T2)
    bearings: tuple[Bearing, ...]
    kgc: float  # N*m/rad, mean mesh stiffness
    eps_gc: float  # A-S2
    kh: float  # N/m
    eps_h: float  # A-S3
    teeth: int  # z
    motor_damping: float  # c_m in N*m*s/rad (A-T2)
    bearing_damping: tuple[float, float]  # c1, c2 in N*s/m (A-D1)
    connection_damping: dict[str, float]  # c_b, c_t, c_gc, c_h (A-D2)
    loads: LoadModel
    dofs: DofSet = ROTOR_DOFS  # the 9 DOFs of eq 22, or 11 with the shell (S-H1)
    shell_damping: float = 0.0  # c_s in N*s/m (S-H3), 0 without the shell

    @functools.cached_property
    def equilibrium(self) -> MeanLoadEquilibrium:
        """The mean-load equilibrium of this K and these bearings, solved once per Rotor (build_rotor's)."""
        return mean_load_equilibrium(self.stiffness, self.bearings, self.loads, self.dofs)

    @property
    def omega(self) -> float:
        """Head speed in rad/s."""
        return self.loads.kin.omega

    @property
    def mean_torque(self) -> float:
        """Mbar = P_cut / w in N*m (A-L1)."""
        return self.loads.mean_torque


def stiffness_matrix(kb: float, kt: float, kgc: float, kh: float) -> FloatArray:
    """K of eqs 23-31 without the bearings (E-M7: they are the nonlinear F_b)."""
    k = np.zeros((N_DOF, N_DOF))
    for a, b, value in (
        (X1, X2, kb),
        (Y1, Y2, kb),
        (X2, XH, kh),
        (Y2, YH, kh),
        (PHI1, PHI2, kt),
        (PHI2, PHIH, kgc),
    ):
        add_coupling(k, a, b, value)
    return k


def damping_matrix(c1: float, c2: float, conn: dict[str, float], c_m: float) -> FloatArray:
    """C of eqs 23-31 (E-M4, E-M5) with the bearing dampers c1, c2 and the motor slope c_m on phi1."""
    c = stiffness_matrix(conn["c_b"], conn["c_t"], conn["c_gc"], conn["c_h"])
    c[X1, X1] += c1
    c[Y1, Y1] += c1
    c[X2, X2] += c2
    c[Y2, Y2] += c2
    c[PHI1, PHI1] += c_m
    return c


def connection_damping(config: TwinConfig) -> dict[str, float]:
    """c = 2 xi sqrt(k mu) with the two-body reduced mass or inertia of each connection (A-D2)."""
    r = config.rotor

    def reduced(a: float, b: float) -> float:
        return a * b / (a + b)

    return {
        "c_b": 2.0 * r.xi_spindle * math.sqrt(r.kb * reduced(r.m1, r.m2)),
        "c_t": 2.0 * r.xi_spindle * math.sqrt(r.kt * reduced(r.I1, r.I2)),
        "c_gc": 2.0 * r.xi_gc * math.sqrt(r.kgc * reduced(r.I2, r.Ih)),
        "c_h": 2.0 * r.xi_h * math.sqrt(r.kh * reduced(r.m2, r.mh)),
    }


def mean_head_load(model: LoadModel, samples: int = 7200) -> tuple[float, float, float]:
    """Revolution-averaged Ra, Rb (N) and M (N*m) with unit random factors (the mean load)."""
    theta = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
    ones = np.ones((samples, model.layout.n_picks))
    ra, rb, _, m, _ = head_loads(model, theta, ones, ones)
    return float(ra.mean()), float(rb.mean()), float(m.mean())


@dataclass(frozen=True)
class MeanLoadEquilibrium:
    """The rotor under its mean head load, averaged over the cage phases of one roller pitch (A-N5, A-D1), on
    the lateral DOFs (dofs.lateral order): the one solve behind c1, c2, the modes and the load zones."""

    q_lat: FloatArray = field(repr=False)  # m
    tangent: FloatArray = field(repr=False)  # N/m, the bearings' cage-averaged tangent
    bearing_force: FloatArray = field(repr=False)  # N, F_b: +F on each journal, -F on its outer ring (shell)
    load: FloatArray = field(repr=False)  # N, the mean head load (Rb on x_h, Ra on y_h)

    def bearing_load(self, pairs: tuple[tuple[int, int, int, int], ...], bearing: int) -> tuple[float, float]:
        """(Fx, Fy) in N that the journal of bearing `bearing` (0: b1, 1: b2) puts on its rollers."""
        ix, iy, _, _ = pairs[bearing]
        return float(self.bearing_force[ix]), float(self.bearing_force[iy])


def mean_load_equilibrium(
    stiffness: FloatArray, bearings: tuple[Bearing, ...], loads: LoadModel, dofs: DofSet
) -> MeanLoadEquilibrium:
    """Solve the cage-averaged static equilibrium under the revolution-mean head load (A-N5, A-D1)."""
    ra, rb, _ = mean_head_load(loads)
    k_lat = stiffness[np.ix_(dofs.lateral, dofs.lateral)]
    load = lateral_load_vector(ra, rb, dofs)
    q_lat, tangent, force = cage_averaged(k_lat, bearings, load, pairs=dofs.bearings_lateral())
    return MeanLoadEquilibrium(q_lat, tangent, force, load)


def lateral_load_vector(ra: float, rb: float, dofs: DofSet = ROTOR_DOFS) -> FloatArray:
    """The head load on the lateral DOFs (dofs.lateral): Rb along x_h, Ra along y_h (system.external_force)."""
    force = np.zeros(dofs.n)
    external_force(0.0, np.array([ra, rb, 0.0, 0.0]), force)
    return force[dofs.lateral]


def on_shell(matrix: FloatArray, ground: float, relative: tuple[float, float]) -> FloatArray:
    """A 9-DOF K or C extended by the shell (S-H1, S-H2): `ground` on x_s, y_s to ground, and the bearing
    terms `relative` (c1, c2 of C, absent from `matrix`) between each spindle mass and the shell."""
    out = np.zeros((N_DOF + 2, N_DOF + 2))
    out[:N_DOF, :N_DOF] = matrix
    for s in (XS, YS):
        add_coupling(out, s, -1, ground)
    for (x, y), value in zip(((X1, Y1), (X2, Y2)), relative, strict=True):
        for a, s in ((x, XS), (y, YS)):
            add_coupling(out, a, s, value)
    return out


def on_structure(matrix: FloatArray, dofs: DofSet, planes: tuple[FloatArray, FloatArray],
                 relative: tuple[float, float]) -> FloatArray:
    """A 9-DOF K or C extended by the boom's modal structure (S-B3): each plane's block on its DOFs
    (dofs.plane_dofs: the spline end first) and the bearing terms `relative` between each spindle and x_s, y_s."""
    out = np.zeros((dofs.n, dofs.n))
    out[:N_DOF, :N_DOF] = matrix
    for plane, block in enumerate(planes):
        index = plane_dofs(dofs, plane)
        out[np.ix_(index, index)] += block
    for (x, y), value in zip(((X1, Y1), (X2, Y2)), relative, strict=True):
        for a, s in ((x, XS), (y, YS)):
            add_coupling(out, a, s, value)
    return out


def structure_mass(dofs: DofSet, planes: tuple[PlaneRealisation, PlaneRealisation]) -> FloatArray:
    """The boom's DOF masses (S-B3) in dofs order after the rotor's nine."""
    mass = np.zeros(dofs.n - N_DOF)
    for plane, realisation in enumerate(planes):
        mass[np.array(plane_dofs(dofs, plane)) - N_DOF] = realisation.mass
    return mass


def lateral_keys(config: TwinConfig) -> str:
    """'key = value' of LATERAL_KEYS, for messages."""
    r, b = config.rotor, config.bearings
    values = (r.kb, r.kh, b.b1.kc, b.b2.kc, b.kc_scale)
    return ", ".join(f"{key} = {value:g}" for key, value in zip(LATERAL_KEYS, values, strict=True))


def check_system(config: TwinConfig, mass: FloatArray, stiffness: FloatArray, damping: FloatArray) -> None:
    """M > 0, K and C finite, symmetric and positive semi-definite, or ModelError naming what is not."""
    for name, matrix in (("mass", mass), ("stiffness", stiffness), ("damping", damping)):
        if not np.all(np.isfinite(matrix)):
            raise ModelError(f"the {name} matrix of eqs 22-31 is not finite ({lateral_keys(config)})")
    if not np.all(mass > 0.0):
        raise ModelError("the mass matrix of eqs 22-31 is not positive definite (rotor.m1, m2, mh, I1, I2, Ih)")
    for name, matrix in (("stiffness", stiffness), ("damping", damping)):
        scale = float(np.abs(matrix).max())
        if float(np.linalg.eigvalsh(matrix).min()) < -1e-12 * scale:
            raise ModelError(f"the {name} matrix of eqs 22-31 is not positive semi-definite ({lateral_keys(config)})")


def build_rotor(config: TwinConfig) -> Rotor:
    """Assemble M, C, K and the bearings; c1, c2 from the cage-averaged tangent at the mean load (A-D1)."""
    r = config.rotor
    model = load_model(config)
    dofs = structure = structure_of(config)
    mass = np.array([r.m1, r.m1, r.I1, r.m2, r.m2, r.I2, r.mh, r.mh, r.Ih])  # E-M3, E-M6: m1 x1'', I2 phi2''

    stiffness = stiffness_matrix(r.kb, r.kt, r.kgc, r.kh)
    shell = config.shell
    c_s = 0.0
    boom = structure_realisations(config, r.m1 + r.m2 + r.mh) if config.shell.boom.enabled and structure.shell else None
    if boom is not None:  # S-B1 to S-B3: the arm's modes under the outer rings
        mass = np.concatenate([mass, structure_mass(structure, boom)])
        stiffness = on_structure(stiffness, structure, (boom[0].stiffness, boom[1].stiffness), (0.0, 0.0))
    elif structure.shell:  # S-H1: the boom's stiffness k_s to ground; S-H3: c_s over the mass the boom mode moves
        mass = np.concatenate([mass, [shell.m_s, shell.m_s]])
        stiffness = on_shell(stiffness, shell.k_s, (0.0, 0.0))
        c_s = 2.0 * shell.xi_s * math.sqrt(shell.k_s * (shell.m_s + r.m1 + r.m2 + r.mh))
    parts = housings(config.hf_path) if config.hf_path.enabled else ()
    if parts:  # S-HF1: a housing under each outer ring, on whatever structure the ring sat on
        dofs = with_housings(structure)
        mass, stiffness = housing_mass_stiffness(mass, stiffness, structure, dofs, parts)
    scale = config.bearings.kc_scale
    bearings = (make_bearing(config.bearings.b1, scale), make_bearing(config.bearings.b2, scale))
    pairs = dofs.bearings_lateral()
    try:
        equilibrium = mean_load_equilibrium(stiffness, bearings, model, dofs)
    except EquilibriumError as error:
        raise EquilibriumError(f"{error} under the mean head load, with {lateral_keys(config)}") from None
    tangent = equilibrium.tangent
    k1, k2 = (0.5 * (tangent[ix, ix] + tangent[iy, iy]) for ix, iy, _, _ in pairs)
    c1 = 2.0 * r.xi_bearing * math.sqrt(k1 * r.m1)
    c2 = 2.0 * r.xi_bearing * math.sqrt(k2 * r.m2)
    conn = connection_damping(config)
    c_m = model.mean_torque / (config.drive.slip * model.kin.omega)  # A-T2
    if boom is not None:  # S-B2, S-H2
        damping = on_structure(damping_matrix(0.0, 0.0, conn, c_m), structure, (boom[0].damping, boom[1].damping),
                               (c1, c2))
    elif structure.shell:  # S-H2: the bearing dampers act between spindle and shell
        damping = on_shell(damping_matrix(0.0, 0.0, conn, c_m), c_s, (c1, c2))
    else:
        damping = damping_matrix(c1, c2, conn, c_m)
    if parts:  # S-HF2: ... and between spindle and housing with the housings
        damping = housing_damping(damping, structure, dofs, parts, (c1, c2))
    check_system(config, mass, stiffness, damping)
    rotor = Rotor(
        mass=mass,
        stiffness=stiffness,
        damping=damping,
        bearings=bearings,
        kgc=r.kgc,
        eps_gc=r.eps_gc,
        kh=r.kh,
        eps_h=r.eps_h,
        teeth=r.spline_teeth,
        motor_damping=c_m,
        bearing_damping=(c1, c2),
        connection_damping=conn,
        loads=model,
        dofs=dofs,
        shell_damping=c_s,
    )
    rotor.__dict__["equilibrium"] = equilibrium  # the cached_property's value: solved once (a replaced Rotor,
    return rotor  # e.g. with worn bearings, solves its own)
