"""The twin's ROS nodes: one table for setup.py (executables, console scripts), `roadheader-twin up`, the
launch file and the tests.

Each row is a node: its name (node name and `ros2 run` executable alike), the module under
roadheader_twin/ros/ whose `main()` runs it, and its role. Its console script carries the package's prefix
(`roadheader-twin-rotor-simulator`, `roadheader-twin-monitor`, ...: a generic `monitor` or `player` on PATH
would shadow other tools once the venv is active):

* `stage`: a pipeline stage, started by `up` and the launch file in table order (downstream first) and given
  config/twin_params.yaml;
* `tool`: started on demand (the recorder by `up --record` / `record:=`, the monitor by `up --dashboard` /
  `monitor:=true`, the player by hand).

This file imports nothing but the standard library: setup.py loads it by path, before the package exists.
A new node (a monitor, a dashboard bridge) is one more row and one more module.
"""

from __future__ import annotations

from dataclasses import dataclass

PACKAGE = "roadheader_twin"
CONSOLE_PREFIX = "roadheader-twin-"  # console scripts: roadheader-twin-<node with dashes>


@dataclass(frozen=True)
class NodeEntry:
    """One node of the package."""

    name: str
    role: str  # "stage" or "tool"
    summary: str
    # the node's own parameters, beyond the run parameters and config.* every stage declares (ros/params.py):
    # a node leaves alone a key another twin node declares (one params file or `-p` shared across nodes)
    # and refuses only what no twin node knows; test/ros/test_params_file.py checks these against the nodes
    parameters: tuple[str, ...] = ()

    @property
    def module(self) -> str:
        """The module whose main() runs the node."""
        return f"{PACKAGE}.ros.{self.name}"

    @property
    def console_script(self) -> str:
        """The node's console script in a venv: `roadheader-twin-<name>` with dashes (`ros2 run` keeps `name`)."""
        return CONSOLE_PREFIX + self.name.replace("_", "-")


def _names(text: str) -> tuple[str, ...]:
    return tuple(text.split())


NODES: tuple[NodeEntry, ...] = (
    NodeEntry("virtual_accelerometer", "stage", "RotorState -> AccelerationBlock + Imu (SCADAS-like sampling)"),
    NodeEntry(
        "rotor_simulator", "stage", "CuttingLoad -> RotorState + /clock (Newmark-beta rotor)", ("clock_rate", "faults")
    ),
    NodeEntry(
        "load_generator",
        "stage",
        "-> CuttingLoad + WrenchStamped (chi-square pick loads)",
        ("load_block_size", "wrench_rate", "max_blocks_ahead"),
    ),
    NodeEntry(
        "recorder",
        "tool",
        "twin topics -> rosbag2 MCAP bag",
        _names(
            "out_dir topics regex split_size_mb split_duration_s discovery_period_s flush_period_s config_file "
            "log_time drain_timeout_s"
        ),
    ),
    NodeEntry(
        "monitor",
        "tool",
        "AccelerationBlock + RotorState -> ConditionIndicators, Spectrum, /diagnostics",
        _names(
            "window_s velocity_band_hz band_edges_hz order_window_s rotation_orders mesh_sidebands "
            "spectrum_period_s spectrum_record_s zone_table alert_mm_s trip_mm_s deadband min_duration_s latching "
            "envelope envelope_band_hz envelope_alert_db envelope_trip_db "
            "baseline stale_after_s diagnostic_period_s reliable_input"
        ),
    ),
    NodeEntry(
        "player",
        "tool",
        "rosbag2 MCAP bag -> topics, /clock",
        _names("bag rate loop start_offset topics publish_clock clock_rate_hz wait_for_subscribers_s"),
    ),
    NodeEntry(
        "machine_telemetry",
        "tool",
        "PLC log (CSV / Parquet) or OPC UA controller -> /machine/state",
        _names(
            "source file map time_column time_unit delimiter decimal rate wait_for_subscribers_s endpoint nodes "
            "publishing_interval_ms republish_s"
        ),
    ),
    NodeEntry(
        "machine_follower",
        "tool",
        "/machine/state -> operating_point requests, STALE on /diagnostics",
        _names(
            "stale_after_s max_speed_rate_rpm_per_s speed_noise_rpm max_power_rate_kw_per_s power_noise_kw "
            "speed_range_rpm confirm_samples speed_deadband_rpm swing_deadband_m_per_min rock_deadband_f ramp_s "
            "state_topic diagnostic_period_s summary_file"
        ),
    ),
    NodeEntry("machine_emulator", "tool", "the machine twin's RotorState -> /machine/state (up --machine-emulator)"),
    NodeEntry(
        "machine_player",
        "tool",
        "LMS recording (UFF, .mat, CSV) -> /machine/acceleration at its rate",
        _names("file map rate wait_for_subscribers_s"),
    ),
    NodeEntry(
        "residual_monitor",
        "tool",
        "twin + machine ConditionIndicators -> residual, /diagnostics",
        _names(
            "baseline pairs twin_condition machine_condition deadband min_duration_s stale_after_s "
            "diagnostic_period_s reliable_input"
        ),
    ),
    NodeEntry(
        "load_estimator",
        "tool",
        "AccelerationBlock (+ operating_point/applied) -> LoadEstimate, WrenchStamped, BearingLoadEstimate, "
        "BearingLife, RockEstimate",
        _names("channels lag_samples noise_fraction life_period_s reliable_input background_tuning rock_tables "
               "ready_file"),
    ),
)

STAGES: tuple[str, ...] = tuple(n.name for n in NODES if n.role == "stage")  # start order: downstream first
RECORDER = "recorder"


def known_parameters() -> frozenset[str]:
    """Every node-specific parameter name some twin node declares (the run parameters and config.* aside)."""
    return frozenset(name for node in NODES for name in node.parameters)


def entry(name: str) -> NodeEntry:
    """The row of node `name` (KeyError for an unknown node)."""
    for node in NODES:
        if node.name == name:
            return node
    raise KeyError(name)
