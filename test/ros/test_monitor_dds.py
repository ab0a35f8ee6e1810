"""The monitor node over real DDS gives what ConditionMonitor gives on the same blocks.

The test process publishes 6 s of a known two-channel signal as AccelerationBlocks (and one RotorState for
the head speed) to a monitor node process (reliable_input:=true, so nothing is dropped), collects
ConditionIndicators, Spectrum and DiagnosticArray, and replays the same blocks through the core. It also
changes a threshold while the node runs, calls ~/reset_alarms, and sees the statuses turn STALE.
"""

from __future__ import annotations

import os
import time
from typing import Any

import dds_helpers
import numpy as np
import pipeline_helpers
import pytest
from dds_peer import DdsPeer
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from roadheader_twin_msgs.msg import AccelerationBlock, ConditionIndicators, RotorState, Spectrum
from std_srvs.srv import Trigger

from roadheader_twin.core.blocks import SensorBlock, SensorChannelInfo, StateBlock
from roadheader_twin.io.wire.messages import acceleration_block_fields, rotor_state_fields
from roadheader_twin.monitor.core import ConditionMonitor, MonitorSettings
from roadheader_twin.ros import qos
from roadheader_twin.ros.convert import to_msg

pytestmark = pytest.mark.dds

FS, BLOCK, SECONDS = 2048.0, 128, 6.0
CHANNELS = (
    SensorChannelInfo("head.ax", "head", "+X", "m/s^2", 0.01, 1e-3, 800.0),
    SensorChannelInfo("head.alpha", "head", "+RZ", "rad/s^2", 0.01, 1e-3, 800.0),
)
PHI_H_RATE = -0.05  # rad/s: the head runs 0.8 % slow


def make_blocks() -> list[SensorBlock]:
    t = np.arange(round(SECONDS * FS)) / FS
    rng = np.random.default_rng(3)
    data = np.vstack([3 * np.sin(2 * np.pi * 40 * t) + rng.standard_normal(t.size), np.sin(2 * np.pi * 1.8 * t)])
    return [SensorBlock(k, FS, CHANNELS, data[:, k : k + BLOCK]) for k in range(0, t.size, BLOCK)]


def double(value: float) -> ParameterValue:
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)


class Peer(DdsPeer):
    """The test's own node: publishes the inputs, collects the outputs, calls the services."""

    def __init__(self, domain: int) -> None:
        super().__init__(domain, f"test_monitor_peer_{os.getpid()}", {
            "/roadheader/condition": ConditionIndicators,
            "/roadheader/spectrum": Spectrum,
            "/diagnostics": DiagnosticArray,
        })
        reliable = qos.keep_all_reliable()
        self.pub_acc = self.node.create_publisher(AccelerationBlock, "/roadheader/acceleration", reliable)
        self.pub_state = self.node.create_publisher(RotorState, "/roadheader/rotor_state", reliable)
        self.set_params = self.node.create_client(SetParameters, "/roadheader/monitor/set_parameters")
        self.reset = self.node.create_client(Trigger, "/roadheader/monitor/reset_alarms")


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """One monitor process fed 6 s of blocks; what it published, and what the services answered."""
    dds_helpers.ensure_interfaces_built()
    domain = dds_helpers.private_domain_id()
    out = tmp_path_factory.mktemp("monitor")
    params = {"reliable_input": True, "envelope": True, "stale_after_s": 1.0, "diagnostic_period_s": 0.25,
              "summary_file": str(out / "monitor.json")}
    args = pipeline_helpers.node_args("monitor", params)
    proc = dds_helpers.spawn_node_process(args, pipeline_helpers.node_env(domain))
    peer = Peer(domain)
    blocks = make_blocks()
    try:
        dds_helpers.wait_for_subscribers(peer.pub_acc, timeout=30)
        dds_helpers.wait_for_subscribers(peer.pub_state, timeout=30)
        dds_helpers.wait_until(lambda: peer.node.count_subscribers("/roadheader/condition") >= 1, 30, "matching")
        time.sleep(1.0)  # reader-side discovery (docs/ros.md: settle)
        qd = np.zeros((1000, 9))
        qd[:, 8] = PHI_H_RATE
        state = StateBlock(0, 1e-4, qd, qd, qd, np.zeros((1000, 4)), np.zeros((1000, 4)), np.zeros(1000, np.uint8))
        peer.pub_state.publish(to_msg(RotorState, rotor_state_fields(state)))
        time.sleep(0.5)
        for block in blocks:
            peer.pub_acc.publish(to_msg(AccelerationBlock, acceleration_block_fields(block)))
            time.sleep(0.005)
        expected = len(blocks) * len(CHANNELS)
        dds_helpers.wait_until(lambda: peer.count("/roadheader/condition") >= expected, 30, "every condition")
        set_reply = peer.call(peer.set_params, SetParameters.Request(parameters=[  # one by one: trip first
            ParameterMsg(name="trip_mm_s", value=double(900.0)),
            ParameterMsg(name="alert_mm_s", value=double(500.0)),
        ]))
        bad_reply = peer.call(peer.set_params, SetParameters.Request(parameters=[
            ParameterMsg(name="trip_mm_s", value=double(1.0)),
        ]))
        reset_reply = peer.call(peer.reset, Trigger.Request())
        n_diag = peer.count("/diagnostics")
        dds_helpers.wait_until(
            lambda: any(s.level == b"\x03" for m in peer.got("/diagnostics")[n_diag:] for s in m.status), 20, "STALE"
        )
        got = peer.snapshot()
    finally:
        output = dds_helpers.stop_process_group(proc)
        peer.close()
    return {"blocks": blocks, "got": got, "set": set_reply, "bad": bad_reply, "reset": reset_reply,
            "output": output, "summary": (out / "monitor.json")}


def test_conditions_equal_the_core(session: dict[str, Any]) -> None:
    """Every ConditionIndicators equals the core's ChannelCondition for the same block, field for field."""
    msgs = session["got"]["/roadheader/condition"]
    monitor = ConditionMonitor(MonitorSettings())
    expected = []
    for block in session["blocks"]:
        monitor.set_rotation(msgs[0].rotation_hz)
        expected.extend(monitor.feed(block).conditions)
    assert len(msgs) == len(expected) == 96 * 2
    assert msgs[0].rotation_hz == pytest.approx(55 / 60 + PHI_H_RATE / (2 * np.pi), rel=1e-12)
    for msg, ref in zip(msgs, expected, strict=True):
        assert (msg.channel, msg.first_sample_index, msg.samples, msg.zone, msg.level) == (
            ref.channel, ref.first_sample_index, ref.samples, ref.zone, ref.level)
        assert (msg.rms, msg.peak, msg.kurtosis) == (ref.rms, ref.peak, ref.kurtosis)
        assert msg.velocity_rms == ref.velocity_rms
        assert list(msg.band_rms) == list(ref.band_rms)
        assert list(msg.order_amplitude) == pytest.approx(list(ref.order_amplitude), rel=1e-12)
        assert list(msg.order_labels) == list(ref.order_labels)
        assert msg.header.frame_id == "cutting_head"


def test_spectra_equal_the_core(session: dict[str, Any]) -> None:
    """Spectra after 4, 5 and 6 s, per channel, equal the core's Welch PSDs (0.25 Hz, report convention)."""
    msgs = session["got"]["/roadheader/spectrum"]
    monitor = ConditionMonitor(MonitorSettings())
    sets = [u.spectra for b in session["blocks"] if (u := monitor.feed(b)).spectra is not None]
    ref = [(s, spec) for s in sets for spec in s.spectra]
    assert len(msgs) == len(ref) == 3 * 2
    for msg, (sset, spec) in zip(msgs, ref, strict=True):
        assert msg.channel == spec.name and msg.resolution_hz == 0.25 and msg.averages == sset.averages
        assert np.array_equal(np.asarray(msg.psd), spec.values)


def test_diagnostics_parameters_reset_stale(session: dict[str, Any]) -> None:
    """Diagnostics carry one status per channel (ERROR at 34 mm/s vs trip 7.1); a good threshold change is
    taken, a bad one refused with its reason; reset answers; the statuses turn STALE when data stops."""
    diags = session["got"]["/diagnostics"]
    names = {s.name for m in diags for s in m.status}
    assert names == {"monitor: head.ax", "monitor: head.alpha", "monitor: head.ax envelope",
                     "monitor: head.alpha envelope"}
    assert any(s.level == b"\x02" and "zone D" in s.message for m in diags for s in m.status)
    assert [r.successful for r in session["set"].results] == [True, True]
    assert "alert_mm_s=500.0" in session["output"]
    bad = session["bad"].results[0]
    assert not bad.successful and "alert" in bad.reason
    assert session["reset"].success
    assert "alarms reset" in session["output"]


def test_envelope_statuses_carry_the_core_envelope_indicators(session: dict[str, Any]) -> None:
    """The last '<channel> envelope' status holds the core's envelope indicators of the last record (6 s): the
    line levels in dB and envelope_db, formatted as published."""
    rotation = session["got"]["/roadheader/condition"][0].rotation_hz
    monitor = ConditionMonitor(MonitorSettings())
    last = {}
    for block in session["blocks"]:
        monitor.set_rotation(rotation)
        for e in monitor.feed(block).envelopes:
            last[e.channel] = e
    assert set(last) == {"head.ax", "head.alpha"}
    statuses = {s.name: s for m in session["got"]["/diagnostics"] for s in m.status}
    for channel, ref in last.items():
        values = {kv.key: kv.value for kv in statuses[f"monitor: {channel} envelope"].values}
        assert values["envelope_db"] == f"{ref.envelope_db:.2f} dB"
        assert values[f"BPFO b2 ({ref.frequencies_hz[ref.labels.index('BPFO b2')]:.3f} Hz)"] == (
            f"{ref.levels_db[ref.labels.index('BPFO b2')]:.2f} dB")
        assert values["sim_time_s"] == f"{ref.t_s:.4f}"
