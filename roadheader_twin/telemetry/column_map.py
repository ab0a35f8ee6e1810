"""`--map FIELD=COLUMN[:UNIT][*FACTOR]`: which column (or OPC UA node) of a source gives which machine quantity.

FIELD is a MachineState quantity (sample.QUANTITIES) or rock_class. UNIT is the unit the source writes
(UNITS: r/min, 1/min, rad/s, Hz; kW, W, MW; A, kA; m/min, m/s, mm/s; rad, deg, mrad; f "-" or MPa for a
uniaxial strength sigma_c, read as f = sigma_c / 10 MPa, the Protodyakonov relation, S-T1); FACTOR a number
the raw value is multiplied by first (a PLC's fixed-point scaling, e.g. *0.1). Both are optional and are
only taken off the end when they parse, so a column name may itself hold ':' or '*'
(`motor_power_kw=Leistung [W]:W`, `head_speed_rpm=Drehzahl*0.1`).
Every defect is an ArgumentError naming the item: one line, exit 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from roadheader_twin.errors import ArgumentError
from roadheader_twin.telemetry.sample import QUANTITIES

TEXT_FIELDS = ("rock_class",)
FIELDS = (*QUANTITIES, *TEXT_FIELDS)

# field -> {written unit: factor to the field's unit}
UNITS: dict[str, dict[str, float]] = {
    "head_speed_rpm": {"r/min": 1.0, "rpm": 1.0, "1/min": 1.0, "rad/s": 60.0 / (2.0 * math.pi), "hz": 60.0},
    "motor_power_kw": {"kw": 1.0, "w": 1e-3, "mw": 1e3},
    "motor_current_a": {"a": 1.0, "ka": 1e3, "ma": 1e-3},
    "swing_m_per_min": {"m/min": 1.0, "m/s": 60.0, "mm/s": 0.06, "mm/min": 1e-3},
    "boom_swing_rad": {"rad": 1.0, "deg": math.pi / 180.0, "mrad": 1e-3},
    "boom_lift_rad": {"rad": 1.0, "deg": math.pi / 180.0, "mrad": 1e-3},
    "rock_f": {"-": 1.0, "f": 1.0, "mpa": 0.1},
}


@dataclass(frozen=True)
class ColumnSpec:
    """One map item: the source's name for a quantity and how to scale its raw value to the field's unit."""

    field: str
    column: str
    factor: float = 1.0  # raw x factor x unit factor = value in the field's unit
    unit: str = ""

    def scale(self) -> float:
        """The overall factor raw -> field unit."""
        unit_factor = UNITS.get(self.field, {}).get(self.unit.lower(), 1.0) if self.unit else 1.0
        return self.factor * unit_factor


def _example(option: str) -> str:
    """FIELD=COLUMN and an example, or FIELD=NODEID for the OPC UA bridge's --node."""
    if option == "--node":
        return "FIELD=NODEID, e.g. --node head_speed_rpm=ns=2;s=Machine.HeadSpeed"
    return f"FIELD=COLUMN, e.g. {option} head_speed_rpm=Drehzahl"


def parse_item(item: str, option: str = "--map") -> ColumnSpec:
    """One FIELD=COLUMN[:UNIT][*FACTOR] item (module text); ArgumentError naming it."""
    name, sep, rest = item.partition("=")
    name, rest = name.strip(), rest.strip()
    if not sep or not name or not rest:
        raise ArgumentError(f"{option} {item!r}: expected {_example(option)}")
    if name not in FIELDS:
        raise ArgumentError(f"{option} {item!r}: no machine quantity {name!r} ({', '.join(FIELDS)})")
    factor = 1.0
    head, star, tail = rest.rpartition("*")
    if star and head:
        try:
            factor = float(tail)
        except ValueError:
            pass
        else:
            if not (math.isfinite(factor) and factor != 0):
                raise ArgumentError(f"{option} {item!r}: the factor must be a finite number other than 0")
            rest = head.strip()
    unit = ""
    head, colon, tail = rest.rpartition(":")
    if colon and head and name in UNITS:
        if tail.strip().lower() in UNITS[name]:
            unit, rest = tail.strip(), head.strip()
        elif "/" in tail or tail.strip().lower() in {u for units in UNITS.values() for u in units}:
            known = ", ".join(UNITS[name])
            raise ArgumentError(f"{option} {item!r}: unit {tail.strip()!r} is not one of {name}'s ({known})")
    if name in TEXT_FIELDS and factor != 1.0:
        raise ArgumentError(f"{option} {item!r}: {name} is text, it takes no factor")
    if not rest:
        raise ArgumentError(f"{option} {item!r}: no column name")
    return ColumnSpec(name, rest, factor, unit)


def parse_map(items: list[str], option: str = "--map") -> list[ColumnSpec]:
    """Every item of a map; ArgumentError for an empty map or a field given twice."""
    if not items:
        raise ArgumentError(f"{option}: give at least one {_example(option)}")
    specs: list[ColumnSpec] = []
    for item in items:
        spec = parse_item(item, option)
        if any(s.field == spec.field for s in specs):
            raise ArgumentError(f"{option} {item!r}: {spec.field} is mapped twice")
        specs.append(spec)
    return specs
