"""With the shell on, the paper's cutting-head (and cutting-arm) channels pair with the shell's (S-H1, S-H4)."""

from __future__ import annotations

from roadheader_twin.analysis.reference import SHELL_SENSOR_NOTE, parse_reference_spec
from roadheader_twin.calibrate.targets import paper_targets
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config


def names(*overrides: str) -> list[tuple[str, str, str]]:
    return [(c.name, c.point, c.direction) for c in sensor_channels(load_config("fp6", overrides))]


def test_compare_pairs_the_paper_with_the_shell_when_it_is_on() -> None:
    default = parse_reference_spec("paper", names())
    assert sorted(default.channels) == ["head.ax", "head.ay"]
    shell = parse_reference_spec("paper", names("shell.enabled=true"))
    assert sorted(shell.channels) == ["cutting_arm.ay", "shell.ax", "shell.ay"]
    rms = {k: v.stats.rms for k, v in shell.channels.items() if v.stats is not None}
    assert rms == {"shell.ax": 6.67, "shell.ay": 6.84, "cutting_arm.ay": 2.74}  # Table 2, horizontal cutting
    assert shell.channels["cutting_arm.ay"].peaks[0].frequency == 1.3  # Table 3 (d)
    assert SHELL_SENSOR_NOTE in shell.notes and SHELL_SENSOR_NOTE not in default.notes
    assert not any("cutting arm" in u for u in shell.unmatched)


def test_calibrate_targets_the_shell_channels() -> None:
    targets = paper_targets(load_config("fp6", ["shell.enabled=true"]), {})
    assert [t.channel for t in targets.channels] == ["shell.ax", "shell.ay", "cutting_arm.ay"]
    assert [t.rms for t in targets.channels] == [6.67, 6.84, 2.74]
    assert SHELL_SENSOR_NOTE in targets.notes
