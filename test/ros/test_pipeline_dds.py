"""The three node processes over real DDS in fast mode reproduce `roadheader_twin.core.simulate.run` exactly.

One run of the pipeline (1.5 s + 0.5 s warm-up, fp6, seed 3) per variant is shared by the tests of this module:
the MODEL.md defaults, the cantilever shell (shell.enabled, 11 DOFs, the shell.* and cutting_arm.ay
channels) with a sensor point added by override, and a scenario (a speed ramp with a rock step, then a swing
step inside a block: the nodes' `scenario` parameter, docs/sync.md). A collector in the test process subscribes
to every topic (each node waits for it: extra_subscribers=1), and what it received is compared bit for bit with
the offline driver and the offline sensor model.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import dds_helpers
import pipeline_helpers
import pytest

from roadheader_twin import topics
from roadheader_twin.core.blocks import SensorBlock, StateBlock
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
from roadheader_twin.core.model.integrator import concatenate_states
from roadheader_twin.core.model.loads import operating_schedule
from roadheader_twin.core.model.scenario import apply_scenario, read_scenario
from roadheader_twin.core.sensor import VirtualAccelerometer, concatenate_sensor
from roadheader_twin.core.simulate import SimulationResult, run
from roadheader_twin.io.bag.reader import concat_blocks
from roadheader_twin.io.wire.messages import (
    imu_fields,
    load_block_from_msg,
    sensor_block_from_msg,
    state_block_from_msg,
    wrench_fields,
)

pytestmark = pytest.mark.dds

DURATION = 1.5  # s analysed (+ 0.5 s warm-up)
SEED = 3
SETTLE_S = 60.0  # s for the collector to take what the nodes published (acknowledged is not yet taken)
SCENARIO = "- {t: 0.4, ramp_s: 0.5, speed_rpm: 40, rock_f: 8}\n- {t: 1.13, swing_m_per_min: 1.2}\n"
VARIANTS: dict[str, tuple[tuple[str, ...], str | None]] = {
    "default": ((), None),
    "shell": (("shell.enabled=true", "sensor_points.mid.ax.x2=0.5", "sensor_points.mid.ax.xs=0.5"), None),
    "scenario": ((), SCENARIO),
}


@pytest.fixture(scope="module", params=list(VARIANTS))
def variant(request: pytest.FixtureRequest) -> str:
    """The variant's name."""
    return str(request.param)


@pytest.fixture(scope="module")
def overrides(variant: str) -> tuple[str, ...]:
    """--set overrides of the variant (the nodes get them as their `overrides` parameter)."""
    return VARIANTS[variant][0]


@pytest.fixture(scope="module")
def scenario_file(variant: str, tmp_path_factory: pytest.TempPathFactory) -> Path | None:
    """The variant's scenario as a file (the nodes' `scenario` parameter), None without one."""
    text = VARIANTS[variant][1]
    if text is None:
        return None
    path = tmp_path_factory.mktemp("scenario") / "scenario.yaml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def fast_run(
    tmp_path_factory: pytest.TempPathFactory, overrides: tuple[str, ...], scenario_file: Path | None
) -> dict[str, Any]:
    """The pipeline run once in fast mode, everything the collector saw, the node summaries."""
    dds_helpers.ensure_interfaces_built()
    out = tmp_path_factory.mktemp("fast")
    domain = dds_helpers.private_domain_id()
    params: dict[str, Any] = {"mode": "fast", "duration": DURATION, "seed": SEED, "extra_subscribers": 1,
                              "wait_timeout": 60.0}
    if overrides:
        params["overrides"] = "[" + ", ".join(f"'{o}'" for o in overrides) + "]"
    if scenario_file is not None:
        params["scenario"] = str(scenario_file)
    with pipeline_helpers.collector(domain, list(pipeline_helpers.TOPIC_TYPES), fast=True) as c:
        results = pipeline_helpers.run_pipeline(domain, params, out)
        summaries = {n: json.loads(Path(out, f"{n}.json").read_text()) for n in pipeline_helpers.NODES}
        c.settle(pipeline_helpers.published_counts(summaries, c.received), SETTLE_S)
        messages = c.snapshot()
    return {"results": results, "messages": messages, "summaries": summaries}


@pytest.fixture(scope="module")
def offline(overrides: tuple[str, ...], scenario_file: Path | None) -> SimulationResult:
    """`roadheader-twin simulate` of the same condition, overrides, scenario, seed and duration."""
    scenario = read_scenario(scenario_file) if scenario_file is not None else ()
    return run(load_config("fp6", overrides), SEED, DURATION, scenario=scenario)


def test_nodes_exit_cleanly(fast_run: dict[str, Any]) -> None:
    """Every node ends by itself with exit code 0 after the end-of-run marker."""
    for node, (code, output) in fast_run["results"].items():
        assert code == 0, f"{node} exited {code}:\n{output}"
        assert "end of run" in output, output


def test_rotor_states_bit_identical(fast_run: dict[str, Any], offline: SimulationResult) -> None:
    """q, qd, qdd (and bearing forces, head loads, Newton iterations) equal run()'s to the last bit."""
    blocks = [state_block_from_msg(m) for m in fast_run["messages"][topics.ROTOR_STATE]]
    assert len(blocks[-1]) == 0, "the last RotorState is the end-of-run marker"
    ros: StateBlock = concat_blocks([b for b in blocks if len(b)])
    ref = offline.state()
    assert len(ros) == len(ref) == 20001
    assert ros.q.shape[1] == (11 if offline.config.shell.enabled else 9)
    for name in ("q", "qd", "qdd", "bearing_force", "head_load", "newton_iterations"):
        a, b = getattr(ros, name), getattr(ref, name)
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert a.tobytes() == b.tobytes(), f"{name} differs"


def test_one_block_per_message(fast_run: dict[str, Any], offline: SimulationResult) -> None:
    """The nodes cut the run as the offline driver does: same blocks, one per message, plus a marker."""
    loads = [load_block_from_msg(m) for m in fast_run["messages"][topics.CUTTING_LOAD]]
    assert [len(b) for b in loads] == [len(b) for b in offline.loads] + [0]
    for got, ref in zip(loads, offline.loads, strict=False):
        assert got.first_index == ref.first_index
        assert got.z_factor.tobytes() == ref.z_factor.tobytes()
        assert got.m.tobytes() == ref.m.tobytes()
    states = [state_block_from_msg(m) for m in fast_run["messages"][topics.ROTOR_STATE]]
    assert [len(b) for b in states] == [len(b) for b in offline.states] + [0]


def test_sensor_samples_identical(
    fast_run: dict[str, Any], offline: SimulationResult, overrides: tuple[str, ...]
) -> None:
    """AccelerationBlocks equal the offline VirtualAccelerometer applied to the received states, and run()'s."""
    blocks = [sensor_block_from_msg(m) for m in fast_run["messages"][topics.ACCELERATION]]
    assert len(blocks[-1]) == 0, "the last AccelerationBlock is the end-of-run marker"
    ros: SensorBlock = concat_blocks([b for b in blocks if len(b)])
    states = [state_block_from_msg(m) for m in fast_run["messages"][topics.ROTOR_STATE]]
    config = load_config("fp6", overrides)
    period = config.integrator.dt * config.integrator.output_every
    sensor = VirtualAccelerometer(config.sensor, SEED, period, sensor_channels(config))
    replay: list[SensorBlock] = []
    for block in states:
        replay.extend(sensor.feed(block))
    replay.extend(sensor.flush())
    assert [len(b) for b in blocks[:-1]] == [len(b) for b in replay] == [len(b) for b in offline.sensor]
    assert ros.data.tobytes() == concatenate_sensor(replay).data.tobytes()
    assert ros.data.tobytes() == concatenate_sensor(offline.sensor).data.tobytes()
    assert ros.channels == offline.sensor[0].channels
    names = [c.name for c in ros.channels]
    assert names == [c.name for c in sensor_channels(config)]
    if config.shell.enabled:
        assert names[-4:] == ["shell.ax", "shell.ay", "cutting_arm.ay", "mid.ax"]
    assert ros.sample_rate == 2048.0


def test_mirrors_match_blocks(fast_run: dict[str, Any], offline: SimulationResult) -> None:
    """WrenchStamped and Imu mirrors carry exactly the decimated samples of the blocks, in the REP 103 frames."""
    wrench = fast_run["messages"][topics.CUTTING_LOAD_WRENCH]
    expected = [f for b in offline.loads for _, f in wrench_fields(b, 50.0)]
    assert len(wrench) == len(expected)
    assert [w.wrench.force.y for w in wrench] == [f["wrench"]["force"]["y"] for f in expected]
    points = [("head", "cutting_head"), ("spindle2", "spindle_front"), ("spindle1", "spindle_rear")]
    if offline.config.shell.enabled:
        points += [("shell", "cantilever_shell"), ("cutting_arm", "cutting_arm")]
    for point, frame in points:
        imu = fast_run["messages"][topics.imu_topic(point)]
        ref = [f for b in offline.sensor for p, _, f in imu_fields(b, 50.0) if p == point]
        assert len(imu) == len(ref) > 0
        assert {m.header.frame_id for m in imu} == {frame}
        assert [m.linear_acceleration.x for m in imu] == [f["linear_acceleration"]["x"] for f in ref]
        assert imu[0].orientation_covariance[0] == -1.0


def test_clock_is_sim_time(fast_run: dict[str, Any]) -> None:
    """/clock ticks every 10 ms of sim time from 0 to the last state (2.0 s), in order."""
    ticks = [m.clock.sec * 10**9 + m.clock.nanosec for m in fast_run["messages"][topics.CLOCK]]
    assert ticks == [k * 10_000_000 for k in range(201)]


def test_summaries(fast_run: dict[str, Any]) -> None:
    """The nodes' summary files count what the collector received, with no lost sample."""
    messages = fast_run["messages"]
    for node, summary in fast_run["summaries"].items():
        assert summary["lost_samples"] == 0, node
        for topic, count in summary["published"].items():
            assert count == len(messages.get(topic, [])), (node, topic)  # fault_events: 0 published, none taken
    assert fast_run["summaries"]["rotor_simulator"]["sim_time_s"] == pytest.approx(2.0)


def test_summaries_time_the_start_up_in_order(fast_run: dict[str, Any]) -> None:
    """Each node's start-up phases (bench_pipeline.py splits start-up with them): imports done, node created, set
    up, first and last message, end; a node publishes nothing before every reader confirmed it."""
    phases = ("wall_imported", "wall_start", "wall_ready", "wall_first_publish", "wall_last_publish", "wall_end")
    for node, summary in fast_run["summaries"].items():
        times = [summary[p] for p in phases]
        assert all(isinstance(t, float) for t in times), (node, times)
        assert times == sorted(times), (node, dict(zip(phases, times, strict=True)))
    first = {node: s["wall_first_publish"] for node, s in fast_run["summaries"].items()}
    assert min(first, key=first.__getitem__) == "load_generator"  # the source starts the stream


def test_concatenate_empty_marker_is_harmless() -> None:
    """An end-of-run marker (empty block at the next index) joins a record without changing it."""
    empty = concatenate_states([], 1e-4, 5)
    assert len(empty) == 0 and empty.first_index == 5


def test_scenario_changes_are_announced(fast_run: dict[str, Any], offline: SimulationResult, variant: str) -> None:
    """Each scenario change is an accepted event on operating_point/applied, stamped at its load sample."""
    events = fast_run["messages"].get(topics.OPERATING_POINT_APPLIED, [])
    schedule = operating_schedule(offline.config)
    changes = apply_scenario(schedule, offline.scenario)
    assert len(changes) == (2 if variant == "scenario" else 0)
    assert [(e.first_load_index, e.accepted, e.source, e.speed_rpm, e.rock_f) for e in events] == [
        (c.first_index, True, "scenario", c.target.speed_rpm, c.target.rock_f) for c in changes
    ]
    dt = offline.config.load.dt
    assert [e.header.stamp.sec * 10**9 + e.header.stamp.nanosec for e in events] == [
        round(c.first_index * dt * 1e9) for c in changes
    ]
