"""The shipped paper calibration, config/fp6_paper.yaml (issue 15 §1): it loads, says how it was made, changes
nothing of the default, and re-derives its calibration's Table 2 result.

The re-derivation runs the condition as the calibration measured it (calibrate/check.py: accelerated step,
the calibration's features). In sample — the calibration's own seeds 1-4 x 20 s — the shell and arm channels
must give the fit's RMS and max (provenance.table2_fit) within 1.5 % (the fitted values are shipped rounded to
2-3 digits; measured: 0.2-0.5 % off) and so meet the calibration's acceptance against Table 2 (RMS within
10 %, max within 25 %). Out of sample — seeds 101-104 — the RMS must stay within the 10 % plus three seed
standard errors of ln RMS (measured over 16 seeds: -3.1 / -4.8 / +2.6 %, sem 0.7-0.8 %; over 4 seeds the
bound is ~14-15 %, while fp6 with the shell at its defaults is +17 % / +58 % off on x / y).
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from roadheader_twin.calibrate.check import table2_check
from roadheader_twin.commands.sources import DEFAULT_CONDITION
from roadheader_twin.core.config import condition_provenance, config_dir, load_config
from roadheader_twin.errors import ConfigError

CONDITION = "fp6_paper"
RMS_TOL, ROUNDING_TOL = 0.10, 0.015


def provenance() -> dict[str, Any]:
    block = condition_provenance(load_config(CONDITION))
    assert block is not None
    return block


def test_the_default_stays_fp6_of_model_md_and_the_paper_condition_is_named() -> None:
    default, paper = load_config(), load_config(CONDITION)
    assert DEFAULT_CONDITION == "fp6" and default.condition == "fp6"
    assert not default.shell.enabled and not default.load.impacts.enabled  # MODEL.md: no option on
    assert paper.condition == CONDITION and paper.shell.enabled and paper.load.impacts.enabled
    assert paper.drive.speed_rpm == default.drive.speed_rpm  # the wall test's 55 r/min
    assert condition_provenance(default) is None


def test_provenance_says_how_it_was_made_and_is_no_model_value(tmp_path: Path) -> None:
    block = provenance()
    assert "roadheader-twin calibrate --condition fp6 --set shell.enabled=true" in block["made_by"]
    assert "--set load.impacts.enabled=true" in block["made_by"] and "--reference paper" in block["made_by"]
    assert re.match(r"[0-9a-f]{7}", block["commit"]) and block["objective"]["chi2_final"] == 1.372
    assert "identifiable" in block["caveat"] and block["file"] == "config/fp6_paper.yaml"
    assert block["differs_from_file"] == []
    assert condition_provenance(load_config(CONDITION, ["load.V_Z=0.3"]))["differs_from_file"] == ["load.V_Z"]
    data = yaml.safe_load((config_dir() / f"{CONDITION}.yaml").read_text())
    del data["provenance"]
    bare = tmp_path / "bare.yaml"
    bare.write_text(yaml.safe_dump(data))
    assert load_config(str(bare)).to_dict() == load_config(CONDITION).to_dict()
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({**data, "provenance": "made by hand"}))
    with pytest.raises(ConfigError, match=r"bad\.yaml: provenance must be a mapping"):
        load_config(str(bad))


def test_in_sample_the_shipped_values_give_the_fit_and_meet_table_2() -> None:
    block = provenance()
    fit, paper = block["table2_fit"], block["table2_paper"]
    checks = {c.channel: c for c in table2_check(CONDITION, range(1, 5), 20.0)}
    assert set(checks) == set(fit) == set(paper)
    for name, c in checks.items():
        assert (c.paper_rms, c.paper_max) == (paper[name]["rms"], paper[name]["max"])  # the loader's Table 2
        assert c.rms == pytest.approx(fit[name]["rms"], rel=ROUNDING_TOL), (name, c)
        assert c.max_abs == pytest.approx(fit[name]["max"], rel=ROUNDING_TOL), (name, c)
        assert abs(c.rms_error) < block["tolerance"]["rms"] and abs(c.max_error) < block["tolerance"]["max"], c


def test_out_of_sample_the_shell_rms_stays_within_the_tolerance_of_table_2() -> None:
    for c in table2_check(CONDITION, range(101, 105), 20.0):
        bound = math.log1p(RMS_TOL) + 3 * c.sem_ln_rms
        assert abs(math.log(c.rms / c.paper_rms)) < bound, (c, bound)


def test_the_run_condition_carries_the_provenance_into_the_comparison() -> None:
    """compare's RunCondition (stats.json `provenance`, the report's "How this condition was made")."""
    from roadheader_twin.analysis.condition import RunCondition

    paper = RunCondition.from_config(load_config(CONDITION), with_modes=False)
    assert paper.provenance is not None and paper.provenance["file"] == "config/fp6_paper.yaml"
    assert paper.name == CONDITION and "provenance" not in paper.describe()  # its own stats.json key
    assert RunCondition.from_config(load_config("fp6"), with_modes=False).provenance is None
