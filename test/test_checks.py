"""roadheader_twin.checks: every unusable output or input place is one PathError line before any work, and the
memory estimate of a run bounds what a run really allocates (issue 15 §2)."""

from __future__ import annotations

import os
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import pytest

from roadheader_twin.checks import (
    MIN_ANALYSED_SAMPLES,
    NAME_MARGIN,
    NAME_MAX,
    check_input_file,
    check_out_dir,
    check_out_file,
    check_run_size,
    prepare_out_dir,
)
from roadheader_twin.core.config import load_config, output_period
from roadheader_twin.core.simulate import run, run_memory_bytes
from roadheader_twin.errors import ArgumentError, PathError

Place = Callable[[Path], Path]


def _file(tmp: Path) -> Path:
    path = tmp / "a_file"
    path.write_text("x")
    return path


def _loop(tmp: Path) -> Path:
    (tmp / "loop_a").symlink_to(tmp / "loop_b")
    (tmp / "loop_b").symlink_to(tmp / "loop_a")
    return tmp / "loop_a"


def _dangling(tmp: Path) -> Path:
    (tmp / "dangling").symlink_to(tmp / "nowhere")
    return tmp / "dangling"


DIR_CASES: list[tuple[str, Place, str]] = [
    ("a file", _file, "exists and is not a folder"),
    ("below a file", lambda t: _file(t) / "run", "a_file is not a folder"),
    ("deep below a file", lambda t: _file(t) / "a" / "b" / "c", "a_file is not a folder"),
    ("a symlink loop", _loop, "a loop of symbolic links"),
    ("below a symlink loop", lambda t: _loop(t) / "run", "a loop of symbolic links"),
    ("a dangling link", _dangling, "a symbolic link to a missing target"),
    ("300 characters", lambda t: t / ("n" * 300), "more than the file system's 255"),
    ("a name without room for .tmp", lambda t: t / ("n" * (NAME_MAX - NAME_MARGIN + 1)), "bytes, more than"),
]


@pytest.mark.parametrize(("place", "text"), [(p, t) for _, p, t in DIR_CASES], ids=[i for i, _, _ in DIR_CASES])
def test_unusable_output_folders(tmp_path: Path, place: Place, text: str) -> None:
    path = place(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    for check in (check_out_dir, prepare_out_dir):
        with pytest.raises(PathError) as caught:
            check(path, "--out")
        assert text in str(caught.value) and "--out" in str(caught.value) and "\n" not in str(caught.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing was created


def test_a_folder_where_the_command_writes_a_file(tmp_path: Path) -> None:
    (tmp_path / "run" / "timeseries.npz").mkdir(parents=True)
    with pytest.raises(PathError, match=r"a folder where the command writes its file timeseries\.npz"):
        check_out_dir(tmp_path / "run", "--out", outputs=("summary.json", "timeseries.npz"))
    assert check_out_dir(tmp_path / "run", "--out", outputs=("summary.json",)) == tmp_path / "run"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_an_unwritable_folder(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(PathError, match="is not writable"):
        check_out_dir(locked / "run")
    with pytest.raises(PathError, match="is not writable"):
        check_out_file(locked / "x.uff")


FILE_CASES: list[tuple[str, Place, str]] = [
    ("a folder", lambda t: t, "is a folder, expected a file name"),
    ("in a missing folder", lambda t: t / "missing" / "x.uff", "missing does not exist (create it first)"),
    ("below a file", lambda t: _file(t) / "x.uff", "a_file is not a folder"),
    ("a symlink loop", _loop, "a loop of symbolic links"),
    ("300 characters", lambda t: t / ("n" * 300 + ".uff"), "more than the file system's 255"),
]


@pytest.mark.parametrize(("place", "text"), [(p, t) for _, p, t in FILE_CASES], ids=[i for i, _, _ in FILE_CASES])
def test_unusable_output_files(tmp_path: Path, place: Place, text: str) -> None:
    with pytest.raises(PathError) as caught:
        check_out_file(place(tmp_path), "--out")
    assert text in str(caught.value) and "\n" not in str(caught.value)
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize(
    ("place", "text"),
    [(lambda t: t / "absent.uff", "--reference: not found"), (lambda t: t, "--reference: not a regular file"),
     (_loop, "a loop of symbolic links"), (lambda t: t / ("n" * 300), "name too long for the file system")],
    ids=["absent", "a folder", "a symlink loop", "300 characters"],
)
def test_unusable_input_files(tmp_path: Path, place: Place, text: str) -> None:
    with pytest.raises(PathError, match=text):
        check_input_file(place(tmp_path), "--reference")


@pytest.mark.parametrize(
    ("duration", "processes", "text"),
    [
        (1e308, 1, "--duration 1e+308 would need more than any machine has of memory"),
        (1e9, 1, "--duration 1e+09 would need about 1."),
        (1e-300, 1, f"shorter than {MIN_ANALYSED_SAMPLES} rotor output samples"),
        (1.0, 1_000_000, "1000000 workers with --duration 1 would need about"),
    ],
)
def test_runs_too_large_or_too_short(duration: float, processes: int, text: str) -> None:
    with pytest.raises(ArgumentError) as caught:
        check_run_size(load_config("fp6"), duration, processes=processes)
    assert text in str(caught.value)


def test_a_remote_scheduler_is_not_held_to_this_machine_s_memory() -> None:
    check_run_size(load_config("fp6"), 1e5, processes=None)  # 1e5 s: ~1 TB here, somebody else's memory there
    with pytest.raises(ArgumentError, match="shorter than"):
        check_run_size(load_config("fp6"), 1e-3, processes=None)


def test_the_shortest_run_accepted_has_the_minimum_of_samples() -> None:
    config = load_config("fp6")
    shortest = MIN_ANALYSED_SAMPLES * output_period(config)
    check_run_size(config, shortest)
    with pytest.raises(ArgumentError):
        check_run_size(config, 0.999 * shortest)


def test_the_memory_estimate_bounds_a_real_run() -> None:
    """run_memory_bytes is an upper estimate of what a run allocates (traced by numpy), not a wild one."""
    config = load_config("fp6")
    run(config, 1, 0.2)  # compile or load the kernels outside the trace
    duration = 1.5
    tracemalloc.start()
    try:
        result = run(config, 1, duration)
        result.state()  # the concatenation summary.json and timeseries.npz are written from
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    estimate = run_memory_bytes(config, duration)
    assert peak < estimate < 4.0 * peak, (peak, estimate)


@pytest.mark.parametrize("address", ["garbage", "", " ", "inproc://nothing", "tcp://host:99999", "tcp://:8786",
                                     "tcp://a b:8786", "http://host:8786"])
def test_a_malformed_scheduler_is_refused_by_the_engine_itself(address: str) -> None:
    """The Python API (sweep.api.evaluate, calibrate) refuses it before distributed parses it."""
    from roadheader_twin.sweep.engine import EngineError, SweepEngine

    with pytest.raises(EngineError, match="expected the address of a running Dask scheduler"):
        SweepEngine(scheduler=address)


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "tls://scheduler.lan:8786", "tcp://[::1]:8786"])
def test_well_formed_scheduler_addresses(address: str) -> None:
    from roadheader_twin.checks import scheduler_problem

    assert scheduler_problem(address) is None
