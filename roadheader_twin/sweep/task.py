"""The worker side of a sweep: one run -> one row of plain values. Nothing here holds a time series longer
than the run that made it.

A row holds the run's identity (run_id, point, seed, run_key), its parameters (`param.KEY`), per acceleration
channel the Table-2 statistics over the analysed record (`CH.max`, `CH.variance`, `CH.rms`; E-T7: RMS is the
"valid value") and the top PSD peaks (`CH.peak1_hz`, `CH.peak1_db`, ...: A-N8 Welch PSD and peak picking,
highest level first, dB re 1 unit^2/Hz), its status (`ok`, `diverged`, `failed`) with a one-line `reason`,
and timings (`wall_s` integration, `jit_s` compilation or cache load, `task_s` the whole task). A diverged run
keeps the statistics of what it computed until it stopped. Timings are measurements: every other column is
a deterministic function of the run's settings.

Numba compiles each kernel once per process; `CompileKernels` does it when a worker starts, so no run pays it.
"""

from __future__ import annotations

import asyncio
import functools
import math
import signal
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from roadheader_twin.analysis.peaks import find_psd_peaks
from roadheader_twin.analysis.spectra import welch_psd
from roadheader_twin.core.channels import Channel, sensor_channels
from roadheader_twin.core.config import TwinConfig, load_config
from roadheader_twin.core.model.rotor import Rotor, build_rotor
from roadheader_twin.core.records import acceleration_channels
from roadheader_twin.core.simulate import SimulationResult, run
from roadheader_twin.errors import TwinError
from roadheader_twin.output import channel_statistics
from roadheader_twin.sweep.design import STEP_DEFAULT, RunSpec, SweepSettings

if TYPE_CHECKING:
    from distributed import Worker

from distributed.diagnostics.plugin import WorkerPlugin

Row = dict[str, Any]

STATISTICS = ("max", "variance", "rms")
N_PEAKS = 3
STATUSES = ("ok", "diverged", "failed")
REASON_CHARS = 300
MIN_PSD_SAMPLES = 64


def param_column(key: str) -> str:
    """Column of a configuration key's value."""
    return f"param.{key}"


def stat_column(channel: str, statistic: str) -> str:
    """Column of one channel statistic, e.g. head.ax.rms."""
    return f"{channel}.{statistic}"


def peak_columns(channel: str, rank: int) -> tuple[str, str]:
    """(frequency in Hz, level in dB) columns of a channel's rank-th PSD peak (1 = highest)."""
    return f"{channel}.peak{rank}_hz", f"{channel}.peak{rank}_db"


def result_columns(channels: Sequence[str]) -> list[str]:
    """Every measured column of `channels` (a sweep's Design.channel_names) in table order."""
    columns = []
    for channel in channels:
        columns += [stat_column(channel, s) for s in STATISTICS]
        for rank in range(1, N_PEAKS + 1):
            columns += list(peak_columns(channel, rank))
    return columns


RUN_COLUMNS = ("simulated_s", "analysed_s", "dt", "wall_s", "jit_s", "task_s")  # after the channels' columns


def float_columns(channels: Sequence[str]) -> tuple[str, ...]:
    """Every float column of a sweep's rows: the channels' statistics and peaks, then RUN_COLUMNS."""
    return (*result_columns(channels), *RUN_COLUMNS)


TIMING_COLUMNS = ("wall_s", "jit_s", "task_s")


@functools.lru_cache(maxsize=128)
def _config(condition: str, overrides: tuple[str, ...]) -> TwinConfig:
    return load_config(condition, overrides)


@functools.lru_cache(maxsize=8)
def _rotor(condition: str, overrides: tuple[str, ...]) -> Rotor:
    """The model of one point, built once per worker process: the seeds of a sweep point or of a calibration
    evaluation share it (its static equilibrium is 0.1-0.5 s of CPU, ~10 % of a 20 s run). Its matrices are
    read-only: a run that wrote into them would fail, not change the next seed's model."""
    rotor = build_rotor(_config(condition, overrides))
    for matrix in (rotor.mass, rotor.stiffness, rotor.damping):
        matrix.setflags(write=False)
    return rotor


@functools.cache
def warm_up() -> float:
    """Compile (or load from the cache) every kernel in this process, once; returns the seconds it took."""
    from roadheader_twin.core.model.step_control import resolve_step
    from roadheader_twin.core.model.warmup import compile_kernels

    config = _config("fp6", (STEP_DEFAULT,))
    rotor = build_rotor(config)
    return compile_kernels(resolve_step(config, rotor), rotor)


class CompileKernels(WorkerPlugin):
    """Dask worker plugin: compile the kernels when a worker joins, off its event loop.

    With `ignore_interrupt` (the embedded cluster, whose workers share the driver's terminal) the worker ignores
    SIGINT: Ctrl-C stops the driver, which writes its rows and then closes the workers itself."""

    name = "roadheader-twin-compile-kernels"

    def __init__(self, ignore_interrupt: bool = False) -> None:
        self.ignore_interrupt = ignore_interrupt

    async def setup(self, worker: Worker) -> None:
        """Called by the worker on start (and on registration for running workers)."""
        if self.ignore_interrupt and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        await asyncio.to_thread(warm_up)


def one_line(error: BaseException) -> str:
    """An exception as one line: type (unless a TwinError) and message, truncated."""
    text = " ".join(str(error).split()) or type(error).__name__
    if not isinstance(error, TwinError):
        text = f"{type(error).__name__}: {text}"
    return text[:REASON_CHARS]


def empty_row(spec: RunSpec, status: str, reason: str) -> Row:
    """A row with the run's identity and parameters and NaN run measurements; the channels' columns are added by
    `measure` (or NaN by the store, which knows the sweep's channel set)."""
    row: Row = {"run_id": spec.run_id, "point": spec.point, "seed": spec.seed, "run_key": spec.run_key}
    row.update({param_column(k): v for k, v in spec.params})
    row.update(dict.fromkeys(RUN_COLUMNS, math.nan))
    row.update({"newton_max": 0, "status": status, "reason": reason, "timeseries": ""})
    return row


def _peaks(channel: Channel) -> list[tuple[float, float]]:
    if channel.data.size < MIN_PSD_SAMPLES:
        return []
    try:
        spectrum = welch_psd(channel)
    except ValueError:  # a record too short for any Welch segment
        return []
    return [(p.frequency, p.level_db) for p in find_psd_peaks(spectrum, max_peaks=N_PEAKS)]


def measure(result: SimulationResult, row: Row) -> None:
    """Fill `row` with the statistics, peaks, status and timings of a finished (or diverged) run."""
    state = result.state()
    for channel in acceleration_channels(state, result.warmup, sensor_channels(result.config)):
        for statistic, value in channel_statistics(channel.data).items():
            row[stat_column(channel.name, statistic)] = value
        for rank, (freq, level) in enumerate(_peaks(channel), start=1):
            hz, db = peak_columns(channel.name, rank)
            row[hz], row[db] = freq, level
    simulated = result.simulated_time()
    iterations = state.newton_iterations[1:] if len(state) > 1 else state.newton_iterations
    row.update(
        simulated_s=simulated,
        analysed_s=max(simulated - result.warmup, 0.0),
        dt=result.config.integrator.dt,
        wall_s=result.wall_s,
        jit_s=result.jit_s,
        newton_max=int(iterations.max()) if iterations.size else 0,
    )
    if result.diverged is not None:
        row.update(status="diverged", reason=one_line(result.diverged))


def evaluate_run(settings: SweepSettings, spec: RunSpec) -> Row:
    """Simulate one run and return its row; any error becomes a `failed` row, never an exception."""
    start = time.perf_counter()
    row = empty_row(spec, "ok", "")
    try:
        overrides = tuple(settings.run_overrides(spec.param_dict()))
        config = _config(settings.condition, overrides)
        result = run(config, spec.seed, settings.duration, random=settings.random, scenario=settings.scenario,
                     rotor=_rotor(settings.condition, overrides))
        measure(result, row)
        if settings.timeseries_dir is not None:
            from roadheader_twin.output import write_timeseries

            folder = Path(settings.timeseries_dir) / spec.run_key
            folder.mkdir(parents=True, exist_ok=True)
            write_timeseries(result, folder)
            row["timeseries"] = f"{Path(settings.timeseries_dir).name}/{spec.run_key}/timeseries.npz"
        del result
    except Exception as error:  # one bad run must not stop the sweep: it is recorded with its reason
        row = empty_row(spec, "failed", one_line(error))
    row["task_s"] = time.perf_counter() - start
    return row
