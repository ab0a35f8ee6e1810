"""`roadheader-twin bag scenario BAG --out FILE`: the operating-point changes a bag recorded, as a scenario.

The load generator's events on operating_point/applied (docs/sync.md) hold every change it applied - the
run's scenario and the live requests - with the load sample it applied from; as scenario steps (t in
analysed time, ramp_s in whole load steps) they make `simulate --scenario FILE` with the bag's condition and
seed rerun what happened, bit for bit.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from roadheader_twin import topics

if TYPE_CHECKING:
    from roadheader_twin.core.config import TwinConfig
    from roadheader_twin.core.model.scenario import Scenario


def scenario_from_bag(bag: Path) -> tuple[TwinConfig, Scenario]:
    """The bag's configuration and the scenario of its accepted operating-point events (refused ones left)."""
    # the model (numba) and the bag reader (rosbags) only when the command runs: the parser loads neither
    from roadheader_twin.commands.sources import _bag_config  # the one reader of a bag's stored configuration
    from roadheader_twin.core.model.loads import operating_schedule
    from roadheader_twin.core.model.scenario import scenario_of_changes
    from roadheader_twin.core.model.schedule import ScheduleError
    from roadheader_twin.errors import BagError
    from roadheader_twin.io.bag.metadata import find_bag_dir
    from roadheader_twin.io.bag.reader import read_bag
    from roadheader_twin.io.wire.operating import event_from_msg

    bag_dir = find_bag_dir(bag)
    config, _ = _bag_config(bag_dir)
    schedule = operating_schedule(config)
    for _, _, msg in read_bag(bag_dir, [topics.OPERATING_POINT_APPLIED]):
        first, point, ramp_s, source, request_id, accepted = event_from_msg(msg)
        if not accepted:
            continue
        try:
            schedule.add(first, point, ramp_s, source, request_id)
        except ScheduleError as error:
            raise BagError(bag_dir, f"{topics.OPERATING_POINT_APPLIED}: load sample {first}: {error}") from None
    return config, scenario_of_changes(config, schedule.changes)


def cmd_scenario(args: argparse.Namespace) -> int:
    """Write the bag's operating-point changes as a scenario file."""
    from roadheader_twin.commands.common import check_out_file
    from roadheader_twin.core.model.scenario import scenario_yaml

    out = Path(args.out)
    check_out_file(out)
    _, scenario = scenario_from_bag(Path(args.bag))
    out.write_text(scenario_yaml(scenario), encoding="utf-8")
    print(f"{len(scenario)} operating-point change(s) -> {out}")
    return 0


def register(bag_sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add `bag scenario`."""
    scenario = bag_sub.add_parser(
        "scenario", help="the operating-point changes a bag recorded, as a scenario file (simulate --scenario)"
    )
    scenario.add_argument("bag", help="bag directory, or a run folder holding bag/ (up --record DIR)")
    scenario.add_argument("--out", required=True, help="scenario YAML file to write")
    scenario.set_defaults(handler=cmd_scenario)
