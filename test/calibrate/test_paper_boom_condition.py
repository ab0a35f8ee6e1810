"""The shipped boom condition, config/fp6_paper_boom.yaml (issue 18 §1, §4 fidelity): fp6_paper with the arm's
modes; it must explain more Table 3 points within one E-T8 bin than fp6_paper and keep Table 2.

fp6_paper over the calibration's seeds 1-4 x 20 s (calibrate/check.py, benchmarks/check_condition.py) explains
2 of 7 points on shell.ax (1.9, 9 Hz), 3 on shell.ay (1.9, 9, 50 Hz) and 3 on cutting_arm.ay (1.9, 9, 50 Hz).
The same runs of fp6_paper_boom must explain at least as many on every channel and more in total and on x, with
3.4 Hz (the slew / lift modes) on all three, and keep the RMS of x and y within 10 % and the maxima within 25 %.
"""

from __future__ import annotations

import pytest

from roadheader_twin.calibrate.check import channel_records, check_config, table2_check, table3_check
from roadheader_twin.calibrate.targets import PAPER, load_targets, mode_targets
from roadheader_twin.core.config import condition_provenance, load_config
from roadheader_twin.core.config.boom_modes import loaded_mode_frequencies

CONDITION = "fp6_paper_boom"
FP6_PAPER_EXPLAINED = {"shell.ax": 2, "shell.ay": 3, "cutting_arm.ay": 3}  # seeds 1-4 x 20 s (module docstring)
SEEDS, DURATION = (1, 2, 3, 4), 20.0


def test_it_is_fp6_paper_with_the_boom_and_says_how_it_was_made() -> None:
    boom, paper = load_config(CONDITION), load_config("fp6_paper")
    assert boom.shell.boom.enabled and not paper.shell.boom.enabled
    assert boom.load.impacts == paper.load.impacts and boom.rotor == paper.rotor
    block = condition_provenance(boom)
    assert block is not None and "--fit shell.boom.lift_xi" in block["made_by"] and "identifiable" in block["caveat"]
    assert block["differs_from_file"] == []


def test_its_modes_sit_on_their_table3_points() -> None:
    config = load_config(CONDITION)
    loaded = loaded_mode_frequencies(config)
    targets = {m.name: m.target_hz for m in mode_targets(config)}
    assert targets == {"slew": 3.4, "bend_x": 8.0, "lift": 3.4, "bend_y": 9.0}
    for name, target in targets.items():
        assert loaded[name] == pytest.approx(target, abs=0.05)  # a tenth of an E-T8 bin


def test_more_table3_points_and_table2_kept() -> None:
    config = check_config(CONDITION)
    names = [t.channel for t in load_targets(config, PAPER, {}, DURATION).channels]
    records = channel_records(config, SEEDS, DURATION, names)
    table3 = {c.channel: c for c in table3_check(CONDITION, SEEDS, DURATION, records=records)}
    for channel, before in FP6_PAPER_EXPLAINED.items():
        assert len(table3[channel].explained_hz) >= before, (channel, table3[channel].explained_hz)
        assert 3.4 in table3[channel].explained_hz
    assert len(table3["shell.ax"].explained_hz) > FP6_PAPER_EXPLAINED["shell.ax"]
    assert sum(len(c.explained_hz) for c in table3.values()) > sum(FP6_PAPER_EXPLAINED.values())
    table2 = {c.channel: c for c in table2_check(CONDITION, SEEDS, DURATION, records=records)}
    for channel in ("shell.ax", "shell.ay"):
        assert abs(table2[channel].rms_error) <= 0.10, (channel, table2[channel].rms_error)
        assert abs(table2[channel].max_error) <= 0.25, (channel, table2[channel].max_error)
