"""`up --monitor-param NAME=VALUE`: into the run's params file under the monitor's key, and refused before
anything starts (one line, exit 2) when the monitor node would refuse it (docs/monitoring.md)."""

from __future__ import annotations

import pytest

from roadheader_twin.errors import ArgumentError
from roadheader_twin.ros.bringup import check_monitor_params, params_document, parse_monitor_params
from roadheader_twin.ros.bringup_options import BringupOptions


def test_values_are_read_as_yaml_and_land_in_the_monitor_section() -> None:
    items = ["alert_mm_s=28.5", "trip_mm_s=57", "latching=true", "velocity_band_hz=[2, 500]"]
    assert parse_monitor_params(items) == {"alert_mm_s": 28.5, "trip_mm_s": 57, "latching": True,
                                           "velocity_band_hz": [2, 500]}
    check_monitor_params(items, mesh_teeth=49)  # consistent: no error
    document = params_document(BringupOptions(dashboard=True, monitor_params=items))
    assert document["/**/monitor"]["ros__parameters"]["trip_mm_s"] == 57
    assert "/**/monitor" not in params_document(BringupOptions(dashboard=True))  # nothing asked, nothing written


@pytest.mark.parametrize(
    ("items", "text"),
    [
        (["alert_mm_s"], "--monitor-param 'alert_mm_s': expected NAME=VALUE"),
        (["=3"], "expected NAME=VALUE"),
        (["alert_mm_s=[1"], "the value is not a number, word or list"),
        (["alert=30"], "--monitor-param alert: no such monitor parameter (window_s,"),
        (["alert_mm_s=fast"], "--monitor-param alert_mm_s='fast': expected a number"),
        (["latching=1"], "expected true or false"),
        (["alert_mm_s=50"], "expected 0 < alert <= trip, got alert 50, trip 7.1"),  # the default trip stays
    ],
)
def test_what_the_monitor_would_refuse_is_refused_before_the_run(items: list[str], text: str) -> None:
    with pytest.raises(ArgumentError) as raised:
        check_monitor_params(items, mesh_teeth=49)
    assert text in str(raised.value)


def test_the_command_line_refuses_it_without_the_dashboard(run_cli) -> None:
    done = run_cli("up", "--monitor-param", "alert_mm_s=30", "--duration", "1", timeout=120)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip() == "roadheader-twin: error: --monitor-param needs --dashboard " \
                                  "(the monitor runs with the dashboard)"
