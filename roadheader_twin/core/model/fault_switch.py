"""Switching faults on a running twin (docs/faults.md, "Live"): the ROS-free core of the rotor simulator's
`faults` parameter.

A request is a list of `faults.<kind>.<field>=VALUE` overrides, checked like any `--set` (ConfigError with one
line) against the running configuration; only `faults.*` keys are accepted. Requests accumulate. An accepted
request waits until the next load block (a block boundary), where `apply` hands the new faults to the
integrator (RotorIntegrator.set_faults: wear, dent, unbalance, spline wear) and returns the event to record
(JSON text for the bag's fault-events topic); lost picks act on the incoming load blocks (`loads`). Onsets
keep their meaning of sim time: onset 0 (the default) means "at the next block boundary".
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from typing import Any, Protocol

from roadheader_twin.core.blocks import LoadBlock
from roadheader_twin.core.config import TwinConfig, parse_override, updated
from roadheader_twin.core.model.faults import LostPicks, active_faults
from roadheader_twin.errors import ConfigError


class FaultTarget(Protocol):
    """What takes the in-kernel faults at a block boundary (model.integrator.RotorIntegrator)."""

    def set_faults(self, config: TwinConfig) -> None:
        """Use the faults section of `config` from the next step on."""


class FaultSwitch:
    """The faults of a running twin, changed by requests, applied at block boundaries."""

    def __init__(self, config: TwinConfig) -> None:
        self.config = config
        self.lost_picks = LostPicks.from_config(config)
        self.requests: list[str] = []
        self._pending: tuple[TwinConfig, tuple[str, ...]] | None = None

    def request(self, overrides: Sequence[str]) -> TwinConfig:
        """Check `overrides` (faults.* keys only) on top of the running and pending requests; the configuration
        they give, applied at the next block boundary. ConfigError (nothing changes) if one is bad."""
        for text in overrides:
            key, _ = parse_override(text)
            if not key.startswith("faults."):
                raise ConfigError(f"fault request {text!r}: only faults.* keys can change while the twin runs")
        base = self._pending[0] if self._pending is not None else self.config
        changed = updated(base, overrides)  # validated like --set, applied to the running configuration
        earlier = self._pending[1] if self._pending is not None else ()
        self._pending = (changed, (*earlier, *overrides))
        return changed

    @property
    def pending(self) -> bool:
        """True while an accepted request waits for the next block boundary."""
        return self._pending is not None

    def apply(self, t_s: float, target: FaultTarget | None = None) -> str | None:
        """At a block boundary (sim time t_s): make a pending request the running faults, hand them to `target`
        (the integrator; lost picks act through `loads`); the event as JSON text, None if nothing was pending."""
        if self._pending is None:
            return None
        config, overrides = self._pending
        self._pending = None
        self.config = config
        if target is not None:
            target.set_faults(config)
        self.lost_picks = LostPicks.from_config(config)
        self.requests.extend(overrides)
        return json.dumps(self.event(t_s, overrides), sort_keys=False)

    def loads(self, block: LoadBlock) -> LoadBlock:
        """The load block with the lost picks of the running faults zeroed (F-P1; unchanged if none)."""
        z, y = self.lost_picks.apply(block.first_index, block.z_factor, block.y_factor)
        if z is block.z_factor:
            return block
        return dataclasses.replace(block, z_factor=z, y_factor=y)

    def event(self, t_s: float, overrides: Sequence[str]) -> dict[str, Any]:
        """The record of a change: sim time, the request, the faults now on and the whole faults section."""
        return {
            "t_s": t_s,
            "request": list(overrides),
            "active": list(active_faults(self.config)),
            "faults": self.config.to_dict()["faults"],
        }
