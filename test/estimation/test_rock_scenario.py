"""Issue 17 section 4, rock: the twin cuts f 4 -> 6 -> 10 at the machine's points (X-R6, S-O7), its loads are
estimated from the shell channels (2 % noise) and the rock strength from them with the packaged tables (built
from seeds 101-104, never from this one): within +-1 of the truth 3 s after each step, on most of the settled
windows, the posterior narrowing in each stretch (docs/estimation.md section 6)."""

from __future__ import annotations

from roadheader_twin.estimation.rock_scenario import (
    MACHINE_POINTS,
    PACKAGED_TABLES,
    read_tables,
    scenario_features,
    track_stretches,
)

SETTLED_WITHIN = 0.95  # issue 17
SEED = 221  # held out: not a table seed (101-104), not a development (201-203) or study (211-213) seed


def test_rock_follows_4_6_10_on_a_held_out_seed() -> None:
    stretches = scenario_features(SEED, segment_s=10.0)
    assert [s.rock_f for s in stretches] == [f for f, _, _ in MACHINE_POINTS]
    track = track_stretches(read_tables(PACKAGED_TABLES), stretches)
    figures = track.figures()
    assert max(figures["error_at_track_s"]) <= 1.0, figures
    assert figures["settled_windows"] == 3 * 7, figures  # windows ending 4-10 s after each stretch's start
    assert figures["settled_within"] >= SETTLED_WITHIN, figures
    for first, last in zip(figures["first_std"], figures["last_std"], strict=True):
        assert last < first, figures  # the posterior narrows with time in every stretch
