"""The types a comparison returns (analysis.compare computes them, analysis.report writes them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from roadheader_twin.analysis.envelope import EnvelopeAnalysis
from roadheader_twin.analysis.peaks import Peak
from roadheader_twin.analysis.poincare import PhaseSection
from roadheader_twin.core.channels import Channel, Spectrum


@dataclass(frozen=True)
class ChannelComparison:
    """Everything computed for one twin channel (and its reference, when mapped)."""

    twin: Channel
    twin_spectrum: Spectrum
    twin_peaks: list[Peak]
    ref_channel: Channel | None
    ref_spectrum: Spectrum | None
    ref_peaks: list[Peak]
    envelope: EnvelopeAnalysis | None = None  # kurtogram band, squared-envelope spectrum, defect-line levels


@dataclass(frozen=True)
class ComparisonResult:
    """A whole comparison: `summary` is the content of stats.json (strict JSON: NaN is None) without the
    figure names; `channels` and `sections` carry the arrays the figures are drawn from."""

    summary: dict[str, Any]
    channels: tuple[ChannelComparison, ...]
    sections: tuple[tuple[str, PhaseSection], ...]
