"""The run condition a comparison needs: speed, mesh, bearings, modes, built from a TwinConfig in one place.

`RunCondition.from_config(config)` is the only place where the analysis reads the configuration:
f_r = speed/60 (E-T5), f_m = z * f_r with z = rotor.spline_teeth, the bearing varying-compliance lines
N_b * r/(R + r) * f_r (A-B1, from bearings.b*.n_rollers and the radii) and the linearised modes at the
mean-load equilibrium (model.modes) with their damping ratios and load band (see `ModeLine`), and the lines
of the faults the configuration switches on (BPFO, BPFI, 1×f_r unbalance, mesh sidebands: model.signatures,
docs/faults.md).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from roadheader_twin.core.config.loading import condition_provenance

if TYPE_CHECKING:
    from roadheader_twin.core.config import TwinConfig

MIN_LOAD_SCALE = 0.1  # the load band's lower end never drops below 10 % of the mean cutting power


@dataclass(frozen=True)
class BearingLine:
    """A rolling bearing's varying-compliance excitation N_b * cage_ratio * f_r (A-B1)."""

    tag: str  # b1, b2
    n_rollers: int
    cage_ratio: float  # r / (R + r), outer ring fixed (E-M2)

    def frequency(self, rotation_hz: float) -> float:
        """N_b * ratio * f_r in Hz."""
        return self.n_rollers * self.cage_ratio * rotation_hz


def bearing_lines(config: TwinConfig) -> tuple[BearingLine, BearingLine]:
    """The lines of the configured bearings b1, b2 (A-B1, the cage ratio r / (R + r) of E-M2)."""
    def line(tag: str, b: Any) -> BearingLine:
        return BearingLine(tag, b.n_rollers, b.inner_radius / (b.inner_radius + b.outer_radius))

    return line("b1", config.bearings.b1), line("b2", config.bearings.b2)


@dataclass(frozen=True)
class ModeLine:
    """A linearised mode (model.modes): frequency in Hz at the mean load, damping ratio, dominant DOF.

    The bearings stiffen with load (Hertz, eqs 13-21), so under the random load the resonance wanders:
    `low_hz`..`high_hz` are the mode's frequencies with the mean cutting power scaled by (1 - V) and (1 + V),
    V = max(load.V_Z, load.V_Y) (A-L4), the load-shift allowance. A peak is this mode when it lies inside that
    band widened by the half-power half-width zeta * f (half of the half-power bandwidth 2 zeta f)."""

    frequency_hz: float
    damping_ratio: float
    dof: str
    low_hz: float
    high_hz: float

    @property
    def label(self) -> str:
        """`mode <dominant DOF>`, e.g. `mode yh`."""
        return f"mode {self.dof}"

    @property
    def window_hz(self) -> tuple[float, float]:
        """(lowest, highest) frequency in Hz this mode can show at: load band +- zeta * f."""
        half_power = self.damping_ratio * self.frequency_hz
        return max(0.0, min(self.low_hz, self.frequency_hz) - half_power), max(
            self.high_hz, self.frequency_hz
        ) + half_power


@dataclass(frozen=True)
class RunCondition:
    """What the peak labeller and the report need to know about the run that made the twin channels."""

    name: str
    speed_rpm: float  # head speed, rev/min (section 4)
    mesh_teeth: int  # spline teeth z (T1); f_m = z * f_r (E-T5)
    bearings: tuple[BearingLine, ...]
    modes: tuple[ModeLine, ...] = ()
    mesh_reaches_lateral: bool = True  # False with rotor.eps_h = 0 (A-S3): f_m cannot reach x, y
    warmup_s: float = 0.0  # discarded warm-up (A-N5)
    seed: int | None = None
    random_loads: bool | None = None
    twin_source: str = "twin"
    config_source: str = ""
    notes: tuple[str, ...] = ()  # for the report, e.g. blocks lost in a paced recording
    fault_lines: tuple[tuple[float, str, str], ...] = ()  # (Hz, label, fault kind): configured faults' lines
    # how a shipped condition was made (config/fp6_paper.yaml's provenance block, config.condition_provenance)
    provenance: dict[str, Any] | None = dataclasses.field(default=None, compare=False, hash=False)

    @property
    def rotation_hz(self) -> float:
        """f_r = speed / 60 in Hz (E-T5: 55 r/min -> 0.9167 Hz, never the rounded 0.92)."""
        return self.speed_rpm / 60.0

    @property
    def mesh_hz(self) -> float:
        """f_m = z * f_r in Hz (E-T5)."""
        return self.mesh_teeth * self.rotation_hz

    def replace(self, **changes: Any) -> RunCondition:
        """A copy with `changes` (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    def describe(self) -> dict[str, Any]:
        """The condition as plain data for stats.json and the report's condition table."""
        out: dict[str, Any] = {
            "name": self.name,
            "speed_rpm": self.speed_rpm,
            "fr_hz": self.rotation_hz,
            "mesh_teeth": self.mesh_teeth,
            "fm_hz": self.mesh_hz,
            **{f"f_{b.tag}_hz ({b.n_rollers}·{b.cage_ratio:.4g}·f_r)": b.frequency(self.rotation_hz)
               for b in self.bearings},
            "warmup_s": self.warmup_s,
            "mesh_reaches_lateral": self.mesh_reaches_lateral,
            "twin_source": self.twin_source,
            "config_source": self.config_source,
        }
        if self.seed is not None:
            out["seed"] = self.seed
        if self.random_loads is not None:
            out["random_loads"] = self.random_loads
        if self.fault_lines:
            out["fault_lines"] = "; ".join(f"{label} {hz:.4g} Hz" for hz, label, _ in self.fault_lines)
        return out

    @classmethod
    def from_config(
        cls,
        config: TwinConfig,
        *,
        with_modes: bool = True,
        twin_source: str = "twin",
        config_source: str = "",
    ) -> RunCondition:
        """The condition of a run with the resolved `config` (modes: three modal analyses, a few ms)."""
        bearings = bearing_lines(config)
        return cls(
            name=config.condition,
            speed_rpm=float(config.drive.speed_rpm),
            mesh_teeth=int(config.rotor.spline_teeth),
            bearings=bearings,
            modes=linearised_modes(config) if with_modes else (),
            mesh_reaches_lateral=config.rotor.eps_h > 0.0,
            warmup_s=float(config.integrator.warmup),
            twin_source=twin_source,
            config_source=config_source,
            fault_lines=configured_fault_lines(config),
            provenance=condition_provenance(config),
        )


def configured_fault_lines(config: TwinConfig) -> tuple[tuple[float, str, str], ...]:
    """(frequency in Hz, label, fault kind) of every line the configured faults add (none for a healthy run)."""
    from roadheader_twin.core.model.signatures import fault_lines

    return tuple((line.frequency_hz, line.label, line.fault) for line in fault_lines(config))


def linearised_modes(config: TwinConfig) -> tuple[ModeLine, ...]:
    """The modes at the mean load, each with its band over mean cutting power x (1 -+ V) (see ModeLine).

    A load level whose equilibrium the model cannot find leaves that end of the band at the nominal mode."""
    from roadheader_twin.core.model.equilibrium import EquilibriumError
    from roadheader_twin.core.model.modes import ModalResult, modal_analysis
    from roadheader_twin.core.model.rotor import build_rotor

    def at(scale: float) -> ModalResult:
        load = dataclasses.replace(config.load, P_cut=config.load.P_cut * scale)
        return modal_analysis(build_rotor(dataclasses.replace(config, load=load)))

    def frequencies(scale: float) -> dict[str, float]:
        try:
            return {m.dominant_dof: float(m.frequency_hz) for m in at(scale).modes}
        except EquilibriumError:
            return {}

    spread = max(config.load.V_Z, config.load.V_Y)
    low, high = frequencies(max(MIN_LOAD_SCALE, 1.0 - spread)), frequencies(1.0 + spread)
    lines = []
    for mode in at(1.0).modes:
        f = float(mode.frequency_hz)
        band = [f, low.get(mode.dominant_dof, f), high.get(mode.dominant_dof, f)]
        lines.append(ModeLine(f, float(mode.damping_ratio), mode.dominant_dof, min(band), max(band)))
    return tuple(lines)
