"""Envelope indicators of the monitor: per channel, the levels of the bearing defect lines in the squared-envelope
spectrum of the band the fast kurtogram picks (analysis/envelope.py, docs/faults.md "Envelope analysis").

Every spectrum period (with the Welch PSDs) the monitor analyses its last `spectrum_record_s` of each channel:
kurtogram (or the fixed `envelope_band_hz`) -> squared-envelope spectrum (0.25 Hz) -> the level in dB of each
line (BPFO, BPFI, BPFI +- f_r, BSF, FTF of b1 and b2 at the measured f_r) over the spectrum's median within
+-5 Hz. `envelope_db`, the largest of those levels, is the channel's envelope indicator; its alarm level follows
the envelope limits (dB; the baseline's `envelope_db` alert/trip when the baseline holds them). No ROS.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from roadheader_twin.analysis.condition import BearingLine
from roadheader_twin.analysis.envelope import EnvelopeLine, analyse_envelope, envelope_lines
from roadheader_twin.core.channels import FloatArray

ENVELOPE_INDICATOR = "envelope_db"  # the baseline indicator whose alert/trip judge the envelope (dB)
# the XTR260's bearings (T1, A-B1): 24 rollers r/(R + r) = 124/280, 31 rollers 136.5/300 (config/xtr260.yaml)
XTR260_BEARINGS = (BearingLine("b1", 24, 0.124 / 0.280), BearingLine("b2", 31, 0.1365 / 0.300))


@dataclass(frozen=True)
class EnvelopeCondition:
    """One channel's envelope indicators over one record: band (Hz), its kurtosis and kurtogram level (NaN
    for a fixed band), envelope resolution (Hz) and averages, the lines and their levels (dB over the median),
    `envelope_db` = the largest level (NaN if none is defined) and its alarm level."""

    channel: str
    point: str
    t_s: float
    record_s: float
    band_hz: tuple[float, float]
    kurtosis: float
    kurtogram_level: float
    resolution_hz: float
    averages: int
    labels: tuple[str, ...]
    frequencies_hz: tuple[float, ...]
    levels_db: tuple[float, ...]
    envelope_db: float
    level: int = 0


def defect_lines(bearings: Sequence[BearingLine], rotation_hz: float) -> tuple[EnvelopeLine, ...]:
    """The lines the monitor judges: BPFO, BPFI +- f_r, BSF, FTF of every bearing (none while f_r is unknown)."""
    return envelope_lines(bearings, rotation_hz)


def channel_envelope(
    x: FloatArray,
    sample_rate: float,
    channel: str,
    point: str,
    t_s: float,
    lines: Sequence[EnvelopeLine],
    band_hz: tuple[float, float] | None,
) -> EnvelopeCondition:
    """The envelope indicators of one channel's record `x` (its last sample at sim time `t_s`)."""
    analysis = analyse_envelope(x, sample_rate, lines, band_hz=band_hz)
    f = analysis.spectrum.freq_hz
    levels = tuple(lv.level_db for lv in analysis.levels)
    finite = [v for v in levels if math.isfinite(v)]
    return EnvelopeCondition(
        channel=channel,
        point=point,
        t_s=t_s,
        record_s=x.size / sample_rate,
        band_hz=analysis.band.band_hz,
        kurtosis=analysis.band.kurtosis,
        kurtogram_level=analysis.band.level,
        resolution_hz=float(f[1] - f[0]) if f.size > 1 else math.nan,
        averages=analysis.averages,
        labels=tuple(lv.line.label for lv in analysis.levels),
        frequencies_hz=tuple(lv.line.frequency_hz for lv in analysis.levels),
        levels_db=levels,
        envelope_db=max(finite) if finite else math.nan,
    )
