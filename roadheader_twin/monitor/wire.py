"""The monitor's results as message field values (plain nested dicts, like io.wire.messages; no ROS import):
roadheader_twin_msgs/ConditionIndicators, roadheader_twin_msgs/Spectrum and diagnostic_msgs/DiagnosticArray."""

from __future__ import annotations

import numpy as np

from roadheader_twin.core.channels import Spectrum
from roadheader_twin.io.wire.messages import Fields, header_fields, time_ns
from roadheader_twin.monitor.alarms import LEVEL_NAMES, STALE, AlarmLimits
from roadheader_twin.monitor.core import ChannelCondition, SpectrumSet
from roadheader_twin.monitor.envelope import EnvelopeCondition
from roadheader_twin.topics import frame_of


def condition_fields(c: ChannelCondition) -> Fields:
    """ChannelCondition -> ConditionIndicators fields (stamp: sim time of the window's last sample)."""
    return {
        "header": header_fields(time_ns(c.t_s), frame_of(c.point)),
        "channel": c.channel,
        "unit": c.unit,
        "window_s": c.window_s,
        "first_sample_index": c.first_sample_index,
        "samples": c.samples,
        "rms": c.rms,
        "peak": c.peak,
        "crest_factor": c.crest_factor,
        "kurtosis": c.kurtosis,
        "velocity_rms": c.velocity_rms,
        "velocity_unit": c.velocity_unit,
        "velocity_band_lo_hz": c.velocity_band_hz[0],
        "velocity_band_hi_hz": c.velocity_band_hz[1],
        "band_edges_hz": np.asarray(c.band_edges_hz, dtype=np.float64),
        "band_rms": np.asarray(c.band_rms, dtype=np.float64),
        "rotation_hz": c.rotation_hz,
        "mesh_hz": c.mesh_hz,
        "order_labels": list(c.order_labels),
        "order_frequencies_hz": np.asarray(c.order_frequencies_hz, dtype=np.float64),
        "order_amplitude": np.asarray(c.order_amplitude, dtype=np.float64),
        "zone": c.zone,
        "level": c.level,
    }


def spectrum_fields(spectrum: Spectrum, spectra: SpectrumSet) -> Fields:
    """One channel's Welch PSD -> Spectrum fields (stamp: sim time of the record's last sample)."""
    return {
        "header": header_fields(time_ns(spectra.t_s), frame_of(spectrum.point)),
        "channel": spectrum.name,
        "unit": spectrum.unit,
        "record_s": spectra.record_s,
        "averages": spectra.averages,
        "first_frequency_hz": float(spectrum.frequencies[0]),
        "resolution_hz": spectrum.resolution,
        "psd": np.asarray(spectrum.values, dtype=np.float64),
    }


def status_fields(
    node: str, c: ChannelCondition, level: int, limits: AlarmLimits | None, zone_table: str, stale_s: float | None,
    levels_from: str = "",
) -> Fields:
    """diagnostic_msgs/DiagnosticStatus of one channel; `stale_s` = s without data (then level is STALE);
    `limits` None: the channel is not judged; `levels_from` says where the limits come from (a baseline file)."""
    if stale_s is not None:
        level, message = STALE, f"no data for {stale_s:.1f} s"
    elif limits is not None:
        zone = f", zone {c.zone} ({zone_table}, a convention)" if c.zone else ""
        source = f" (baseline {levels_from})" if levels_from else ""
        message = (
            f"{LEVEL_NAMES[level]}: velocity {c.velocity_rms:.3g} {c.velocity_unit}{zone}; "
            f"alert {limits.alert:.4g}, trip {limits.trip:.4g} {c.velocity_unit}{source}"
        )
    else:
        message = f"no velocity thresholds for {c.unit} channels (velocity {c.velocity_rms:.3g} {c.velocity_unit})"
    values = {
        "velocity_rms": f"{c.velocity_rms:.6g} {c.velocity_unit}",
        "zone": c.zone,
        "rms": f"{c.rms:.6g} {c.unit}",
        "peak": f"{c.peak:.6g} {c.unit}",
        "crest_factor": f"{c.crest_factor:.4g}",
        "kurtosis": f"{c.kurtosis:.4g}",
        "rotation_hz": f"{c.rotation_hz:.6g}",
        "sim_time_s": f"{c.t_s:.4f}",
    }
    return {
        "level": level,  # a `byte`: rclpy wants bytes([level]), rosbags an int
        "name": f"{node}: {c.channel}",
        "message": message,
        "hardware_id": frame_of(c.point),
        "values": [{"key": k, "value": v} for k, v in values.items()],
    }


def envelope_status_fields(
    node: str, e: EnvelopeCondition, limits: AlarmLimits, stale_s: float | None, levels_from: str = ""
) -> Fields:
    """diagnostic_msgs/DiagnosticStatus `<node>: <channel> envelope`: the envelope alarm level with the band,
    its kurtosis and every defect line's level (dB over the envelope median) as key/values."""
    if stale_s is not None:
        level, message = STALE, f"no data for {stale_s:.1f} s"
    else:
        level = e.level
        top = int(np.nanargmax(e.levels_db)) if any(np.isfinite(e.levels_db)) else None
        line = f" at {e.labels[top]} ({e.frequencies_hz[top]:.3f} Hz)" if top is not None else ""
        source = f" (baseline {levels_from})" if levels_from else ""
        message = (
            f"{LEVEL_NAMES[level]}: envelope {e.envelope_db:.1f} dB{line}, band {e.band_hz[0]:.0f}-{e.band_hz[1]:.0f}"
            f" Hz; alert {limits.alert:.3g}, trip {limits.trip:.3g} dB{source}"
        )
    values = {
        "envelope_db": f"{e.envelope_db:.2f} dB",
        "band_hz": f"{e.band_hz[0]:.6g} {e.band_hz[1]:.6g}",
        "band_kurtosis": f"{e.kurtosis:.4g}",
        "record_s": f"{e.record_s:.4g}",
        "averages": str(e.averages),
        **{f"{label} ({f:.3f} Hz)": f"{db:.2f} dB" for label, f, db in zip(e.labels, e.frequencies_hz, e.levels_db,
                                                                          strict=True)},
        "sim_time_s": f"{e.t_s:.4f}",
    }
    return {
        "level": level,
        "name": f"{node}: {e.channel} envelope",
        "message": message,
        "hardware_id": frame_of(e.point),
        "values": [{"key": k, "value": v} for k, v in values.items()],
    }


def diagnostic_array_fields(t_s: float, statuses: list[Fields]) -> Fields:
    """DiagnosticArray fields (stamp: sim time of the newest data)."""
    return {"header": header_fields(time_ns(t_s), ""), "status": statuses}
