"""Live fault switching core (model.fault_switch): requests checked like --set, applied at block boundaries."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fault_runs import config_with

from roadheader_twin.core.model.fault_switch import FaultSwitch
from roadheader_twin.core.model.loads import LoadGenerator
from roadheader_twin.errors import ConfigError


@pytest.mark.parametrize(
    ("request_", "expected"),
    [
        (["rotor.m1=3"], "only faults.* keys can change while the twin runs"),
        (["faults.unbalance.mass_eccentricity=-1"], "out of range, allowed [0, 1000] kg*m"),
        (["faults.lost_picks.picks=[40]"], "pick 40 does not exist"),
        (["faults.race_defect.race=middle"], "expected one of outer, inner"),
        (["faults.unbalance.mass"], "expected KEY=VALUE"),
    ],
)
def test_a_bad_request_is_refused_with_one_line_and_changes_nothing(request_: list[str], expected: str) -> None:
    switch = FaultSwitch(config_with())
    with pytest.raises(ConfigError, match=expected.replace("[", r"\[").replace("*", r"\*")):
        switch.request(request_)
    assert not switch.pending


def test_requests_accumulate_until_the_block_boundary() -> None:
    config = config_with()
    switch = FaultSwitch(config)
    switch.request(["faults.lost_picks.onset=1"])
    new = switch.request(["faults.lost_picks.picks=[2]"])
    assert new.faults.lost_picks.onset == 1.0 and new.faults.lost_picks.picks == (2,)
    assert new.integrator == config.integrator and new.rotor == config.rotor  # nothing but the faults moved
    event = json.loads(switch.apply(2.5) or "")
    assert switch.config is new and not switch.pending and switch.apply(2.6) is None
    assert event["t_s"] == 2.5 and event["active"] == ["lost_picks"]
    assert event["request"] == ["faults.lost_picks.onset=1", "faults.lost_picks.picks=[2]"]
    assert event["faults"]["lost_picks"]["picks"] == [2]


def test_lost_picks_of_a_live_switch_zero_the_incoming_blocks() -> None:
    config = config_with()
    generator = LoadGenerator(config, seed=1, duration=1.0)
    switch = FaultSwitch(config)
    block = generator.block(0, 400)
    assert switch.loads(block) is block  # healthy: the very block
    switch.request(["faults.lost_picks.picks=[5]", "faults.lost_picks.onset=0.05"])
    switch.apply(0.0)
    out = switch.loads(block)
    assert np.all(out.z_factor[200:, 5] == 0) and np.array_equal(out.z_factor[:200], block.z_factor[:200])
