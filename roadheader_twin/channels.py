"""A sampled measurement channel and a spectrum: one representation for the twin's output and imported LMS data."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from roadheader_twin.errors import ConfigError
from roadheader_twin.model.dofs import SHELL_DOF_NAMES, dof_set

if TYPE_CHECKING:
    from roadheader_twin.config import SensorPointConfig, TwinConfig

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Channel:
    """A uniformly sampled channel.

    name: e.g. "head.ax"; point: measurement point id ("head", "spindle2", "cutting_arm");
    direction: LMS-style "+X", "+Y", "+Z", "+RZ"; unit: "m/s^2", "rad/s^2", "(m/s^2)^2/Hz";
    sample_rate in Hz; start_time in s (sim time or acquisition time); data in `unit`.
    """

    name: str
    point: str
    direction: str
    unit: str
    sample_rate: float
    start_time: float
    data: FloatArray = field(repr=False)

    @property
    def duration(self) -> float:
        """Length of the record in s."""
        return float(len(self.data)) / self.sample_rate

    def times(self) -> FloatArray:
        """Sample times in s."""
        return self.start_time + np.arange(len(self.data), dtype=np.float64) / self.sample_rate


@dataclass(frozen=True)
class Spectrum:
    """A one-sided spectrum at even or uneven frequencies.

    frequencies in Hz; values in `unit` (a PSD is "(m/s^2)^2/Hz"); point/direction as in `Channel`;
    kind: "psd" (power spectral density, UFF function type 9) or "autopower" (UFF type 2).
    """

    name: str
    point: str
    direction: str
    unit: str
    frequencies: FloatArray = field(repr=False)
    values: FloatArray = field(repr=False)
    kind: str = "psd"

    @property
    def resolution(self) -> float:
        """Frequency spacing in Hz (first interval)."""
        return float(self.frequencies[1] - self.frequencies[0]) if len(self.frequencies) > 1 else 0.0



# MODEL.md conventions: +x swing direction, +y up. A run's channels are `sensor_channels(config)`: the
# configuration's sensor points are the only list of channels (S-P1, S-P2).
AXIS_DIRECTIONS = {"ax": "+X", "ay": "+Y", "az": "+Z", "alpha": "+RZ"}
ACCELERATION_UNITS = {"m": "m/s^2", "rad": "rad/s^2"}
SHELL_AXIS_DOF = {"+X": SHELL_DOF_NAMES[0], "+Y": SHELL_DOF_NAMES[1]}


@dataclass(frozen=True)
class SensorChannel:
    """A virtual accelerometer channel resolved against a model's DOFs: a = sum_k weights[k] q''[dofs[k]] (S-P1)."""

    name: str
    point: str
    direction: str
    unit: str
    dofs: tuple[int, ...]
    weights: tuple[float, ...]

    def values(self, qdd: FloatArray) -> FloatArray:
        """The channel from accelerations qdd (n, n_dof); a single unit-weight DOF is its column, bit for bit."""
        if len(self.dofs) == 1 and self.weights[0] == 1.0:
            return np.asarray(qdd[:, self.dofs[0]], dtype=np.float64).copy()
        out = np.zeros(qdd.shape[0])
        for dof, weight in zip(self.dofs, self.weights, strict=True):
            out += weight * qdd[:, dof]
        return out


def cantilever_shape(offset: float, length: float) -> float:
    """psi of a point `offset` m back from the tip of a cantilever of `length` m: the static tip-load deflection
    shape psi(s) = s^2 (3 - s)/2 with s = 1 - offset/length, 1 at the tip and 0 at the root (S-H4)."""
    s = 1.0 - offset / length
    return s * s * (3.0 - s) / 2.0


def point_terms(point: SensorPointConfig, config: TwinConfig) -> tuple[tuple[str, float], ...]:
    """The DOF weights of a configured point: its own, or those of a body point (S-P1, S-H4)."""
    if not point.body:
        return point.terms
    direction = point.direction or AXIS_DIRECTIONS.get(point.axis, "")
    if direction not in SHELL_AXIS_DOF:
        what = direction or point.axis
        raise ConfigError(f"sensor_points.{point.name}: a shell point measures +X or +Y, not {what!r}")
    return ((SHELL_AXIS_DOF[direction], cantilever_shape(point.offset, config.shell.length)),)


def sensor_channels(config: TwinConfig) -> tuple[SensorChannel, ...]:
    """The configured sensor points the model of `config` can represent, in configuration order (S-P1).

    A point that weighs a DOF the model lacks (x_s, y_s with shell.enabled false) is left out; its unit is
    the acceleration of its DOFs' unit (m -> m/s^2, rad -> rad/s^2), its direction from the axis unless given.
    """
    dofs = dof_set(config.shell.enabled)
    out = []
    for point in config.sensor_points:
        terms = point_terms(point, config)
        if any(name not in dofs.names for name, _ in terms):
            continue
        index = tuple(dofs.names.index(name) for name, _ in terms)
        units = {dofs.units[i] for i in index}
        if len(units) != 1:
            raise ConfigError(f"sensor_points.{point.name}: mixes DOFs of units {', '.join(sorted(units))}")
        direction = point.direction or AXIS_DIRECTIONS.get(point.axis, "")
        if not direction:
            raise ConfigError(f"sensor_points.{point.name}: axis {point.axis!r} needs a direction (+X, +Y, ...)")
        out.append(SensorChannel(point.name, point.point, direction, ACCELERATION_UNITS[units.pop()], index,
                                 tuple(w for _, w in terms)))
    return tuple(out)
