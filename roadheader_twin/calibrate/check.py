"""A condition set against the paper's Table 2 the way a calibration measures it (docs/calibration.md).

`table2_check(condition, seeds, duration)` runs the condition once per seed (the sweep's accelerated step,
`integrator.step_control=period_error`, as the calibration ran it), measures every channel paired with
Table 2 with the calibration's own features (calibrate.features: statistics after resampling to the
reference's rate, maxima over windows as long as the shorter record) and gives per channel the RMS over the
seeds (root of the mean of the runs' mean squares), the mean of the runs' maxima, and their seed scatter:
`sem_ln_rms` is the standard error of ln RMS from the seeds (s / sqrt(N) of the runs' ln RMS), the
uncertainty a check against a tolerance has to allow for. Used by the shipped condition's test and by
benchmarks/check_condition.py (the figures in docs/calibration.md, "The shipped condition").

`table3_check(condition, seeds, duration)` does the same for Table 3: the seed-mean Welch PSD (A-N8, 0.25 Hz)
of every channel paired with Table 3, its peaks (analysis.peaks, prominence 3 dB) and which Table 3 points have
a twin peak within one E-T8 bin (0.6514 Hz; each twin peak explains one point), as the calibration reports it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from roadheader_twin.analysis.peaks import PeakMatch, find_psd_peaks, match_peaks
from roadheader_twin.analysis.spectra import DEFAULT_RESOLUTION_HZ
from roadheader_twin.calibrate.features import measure_channel, record_psd
from roadheader_twin.calibrate.targets import PAPER, load_targets
from roadheader_twin.core.channels import Channel, Spectrum, sensor_channels
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import run
from roadheader_twin.sweep.design import STEP_DEFAULT


@dataclass(frozen=True)
class ChannelCheck:
    """One Table 2 channel of a condition over N seeds, against the paper (m/s^2)."""

    channel: str
    label: str
    paper_rms: float
    paper_max: float
    rms: float  # sqrt(mean over the seeds of each run's RMS^2)
    max_abs: float  # mean over the seeds of each run's (windowed) maximum
    sem_ln_rms: float  # standard error of ln RMS from the seed scatter

    @property
    def rms_error(self) -> float:
        """Relative RMS deviation from the paper (twin / paper - 1)."""
        return self.rms / self.paper_rms - 1.0

    @property
    def max_error(self) -> float:
        """Relative deviation of the maximum from the paper."""
        return self.max_abs / self.paper_max - 1.0


def channel_records(config: TwinConfig, seeds: Sequence[int], duration: float,
                    names: Iterable[str]) -> dict[str, list[Channel]]:
    """The records of the channels `names`, one per seed (`duration` s analysed), or RuntimeError if a run diverges."""
    out: dict[str, list[Channel]] = {name: [] for name in names}
    for seed in seeds:
        result = run(config, seed, duration)
        if result.diverged is not None:
            raise RuntimeError(f"{config.condition}, seed {seed}: diverged ({result.diverged})")
        for channel in acceleration_channels(result.state(), result.warmup, sensor_channels(result.config)):
            if channel.name in out:
                out[channel.name].append(channel)
    return out


def check_config(condition: str, overrides: Sequence[str] = ()) -> TwinConfig:
    """The condition at the calibration's accelerated step, with `--set` overrides."""
    return load_config(condition, [STEP_DEFAULT, *overrides])


def table2_check(condition: str, seeds: Sequence[int], duration: float, overrides: Sequence[str] = (),
                 records: dict[str, list[Channel]] | None = None) -> list[ChannelCheck]:
    """Run `condition` for each seed (`duration` s analysed, accelerated step) and set it against Table 2
    (`records`: the runs of channel_records, to reuse them)."""
    config = check_config(condition, overrides)
    targets = load_targets(config, PAPER, {}, duration)
    wanted = {t.channel: t for t in targets.channels if t.rms is not None and t.max_abs is not None}
    if records is None:
        records = channel_records(config, seeds, duration, wanted)
    checks = []
    for name, target in wanted.items():
        rows = [measure_channel(channel, target.features(), 0.5) for channel in records[name]]
        rms, peak = np.array([(float(r["rms"]), float(r["max"])) for r in rows]).T  # type: ignore[arg-type]
        sem = float(np.std(np.log(rms), ddof=1) / math.sqrt(len(rms))) if len(rms) > 1 else math.inf
        checks.append(ChannelCheck(name, target.label, float(target.rms), float(target.max_abs),  # type: ignore[arg-type]
                                   float(np.sqrt(np.mean(rms**2))), float(np.mean(peak)), sem))
    return checks

MAX_TWIN_PEAKS = 20  # as the calibration report (calibrate/outputs/summary.py)


@dataclass(frozen=True)
class Table3Check:
    """One Table 3 channel of a condition: its points and the twin peak within one bin of each (or None)."""

    channel: str
    label: str
    matches: tuple[PeakMatch, ...]

    @property
    def explained_hz(self) -> list[float]:
        """The Table 3 frequencies with a twin peak within one bin."""
        return [m.reference.frequency for m in self.matches if m.twin is not None]

    @property
    def unexplained_hz(self) -> list[float]:
        """The Table 3 frequencies without one."""
        return [m.reference.frequency for m in self.matches if m.twin is None]


def table3_check(condition: str, seeds: Sequence[int], duration: float, overrides: Sequence[str] = (),
                 records: dict[str, list[Channel]] | None = None) -> list[Table3Check]:
    """Run `condition` for each seed and match the seed-mean PSD's peaks of each Table 3 channel (one bin)."""
    config = check_config(condition, overrides)
    targets = load_targets(config, PAPER, {}, duration)
    wanted = {t.channel: t for t in targets.channels if t.peaks}
    if records is None:
        records = channel_records(config, seeds, duration, wanted)
    out = []
    for name, target in wanted.items():
        psds = [record_psd(channel, DEFAULT_RESOLUTION_HZ) for channel in records[name]]
        first = psds[0]
        mean = Spectrum(name, first.point, first.direction, first.unit, first.frequencies,
                        np.mean([p.values for p in psds], axis=0), first.kind)
        peaks = find_psd_peaks(mean, max_peaks=MAX_TWIN_PEAKS)
        matches = match_peaks(target.peaks, peaks, float(targets.bin_hz or 0.0))
        out.append(Table3Check(name, target.label, tuple(matches)))
    return out
