"""A condition set against the paper's Table 2 the way a calibration measures it (docs/calibration.md).

`table2_check(condition, seeds, duration)` runs the condition once per seed (the sweep's accelerated step,
`integrator.step_control=period_error`, as the calibration ran it), measures every channel paired with
Table 2 with the calibration's own features (calibrate.features: statistics after resampling to the
reference's rate, maxima over windows as long as the shorter record) and gives per channel the RMS over the
seeds (root of the mean of the runs' mean squares), the mean of the runs' maxima, and their seed scatter:
`sem_ln_rms` is the standard error of ln RMS from the seeds (s / sqrt(N) of the runs' ln RMS), the
uncertainty a check against a tolerance has to allow for. Used by the shipped condition's test and by
benchmarks/check_condition.py (the figures in docs/calibration.md, "The shipped condition").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roadheader_twin.calibrate.features import measure_channel
from roadheader_twin.calibrate.targets import PAPER, load_targets
from roadheader_twin.core.channels import sensor_channels
from roadheader_twin.core.config import load_config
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


def table2_check(condition: str, seeds: Sequence[int], duration: float) -> list[ChannelCheck]:
    """Run `condition` for each seed (`duration` s analysed, accelerated step) and set it against Table 2."""
    config = load_config(condition, [STEP_DEFAULT])
    targets = load_targets(config, PAPER, {}, duration)
    wanted = {t.channel: t for t in targets.channels if t.rms is not None and t.max_abs is not None}
    per_seed: dict[str, list[tuple[float, float]]] = {name: [] for name in wanted}
    for seed in seeds:
        result = run(config, seed, duration)
        if result.diverged is not None:
            raise RuntimeError(f"{condition}, seed {seed}: diverged ({result.diverged})")
        for channel in acceleration_channels(result.state(), result.warmup, sensor_channels(result.config)):
            if channel.name in wanted:
                row = measure_channel(channel, wanted[channel.name].features(), 0.5)
                per_seed[channel.name].append((float(row["rms"]), float(row["max"])))  # type: ignore[arg-type]
    checks = []
    for name, target in wanted.items():
        rms, peak = np.array(per_seed[name]).T
        sem = float(np.std(np.log(rms), ddof=1) / math.sqrt(len(rms))) if len(rms) > 1 else math.inf
        checks.append(ChannelCheck(name, target.label, float(target.rms), float(target.max_abs),  # type: ignore[arg-type]
                                   float(np.sqrt(np.mean(rms**2))), float(np.mean(peak)), sem))
    return checks
