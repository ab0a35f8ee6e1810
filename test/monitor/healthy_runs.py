"""The shape of the healthy runs of test/monitor/conftest.py (imported by name: every test folder has a
conftest module, so `from conftest import` would be ambiguous in a whole-suite run)."""

from __future__ import annotations

DURATION_S = 20.0  # s analysed per run
BASELINE_SEEDS = tuple(range(1, 9))
HELD_OUT = (101, 102)  # never in the baseline
ALERT_Q, TRIP_Q = 0.95, 0.98
