"""A run's sensor channels resolved from its configuration's `sensor_points` (S-P1, S-P2, S-H4): the only list of
channels. Every consumer (the virtual accelerometer, simulate, sweeps, the recorder's readiness, compare, export)
takes `sensor_channels(config)`; a point added to the YAML, or the shell's points, reach all of them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from roadheader_twin.core.config.boom_modes import structure_point_terms
from roadheader_twin.core.dofs import SHELL_DOF_NAMES, dofs_of
from roadheader_twin.errors import ConfigError

if TYPE_CHECKING:
    from roadheader_twin.core.config.schema import SensorPointConfig, TwinConfig

FloatArray = npt.NDArray[np.float64]

__all__ = ["SensorChannel", "cantilever_shape", "point_terms", "sensor_channels"]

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
    if config.shell.enabled and config.shell.boom.enabled:  # S-B4: the point moves with every mode of its plane
        return structure_point_terms(config, 0 if direction == "+X" else 1, point.offset)
    return ((SHELL_AXIS_DOF[direction], cantilever_shape(point.offset, config.shell.length)),)


def sensor_channels(config: TwinConfig) -> tuple[SensorChannel, ...]:
    """The configured sensor points the model of `config` can represent, in configuration order (S-P1).

    A point that weighs a DOF the model lacks (x_s, y_s with shell.enabled false) is left out; its unit is
    the acceleration of its DOFs' unit (m -> m/s^2, rad -> rad/s^2), its direction from the axis unless given.
    """
    dofs = dofs_of(config)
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
