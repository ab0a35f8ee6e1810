"""Checks made before any work starts, shared by the commands and the core entry points (one line, exit 2).

Outputs (`check_out_dir`, `prepare_out_dir`, `check_out_file`): a file where a folder is wanted or the reverse,
a path below a file, a missing or unwritable folder, a name too long for the file system, a symbolic-link loop
or a dangling link, a folder where the command writes a file. Inputs (`check_input_file`, `probe`): found, a
regular file (a FIFO or a device would block the run), readable. The size of a run (`check_run_size`): long
enough to analyse, and within the memory available now.
"""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from roadheader_twin.errors import ArgumentError, PathError

if TYPE_CHECKING:
    from roadheader_twin.core.config import TwinConfig

NAME_MAX = 255  # bytes of one file name on Linux and macOS file systems (os.pathconf PC_NAME_MAX)
NAME_MARGIN = 24  # room for the suffixes the writers add (.tmp, .partial, .tmp.npz)


def os_reason(exc: OSError) -> str:
    """An OSError in words: a name too long, a loop of symbolic links, else the system's own text."""
    if exc.errno == errno.ENAMETOOLONG:
        return "name too long for the file system"
    if exc.errno == errno.ELOOP:
        return "a loop of symbolic links"
    return exc.strerror or str(exc)


def probe(path: Path, option: str) -> os.stat_result | None:
    """os.stat of `path`, None where nothing is (also below a file); a name too long, a symbolic-link loop or a
    dangling link is a PathError naming `option`."""
    try:
        return path.stat()
    except (FileNotFoundError, NotADirectoryError):
        if path.is_symlink():
            raise PathError(path, f"{option}: a symbolic link to a missing target") from None
        return None
    except OSError as exc:
        raise PathError(path, f"{option}: {os_reason(exc)}") from None


def _check_names(path: Path, option: str) -> None:
    """Every component of `path` fits a file name (with room for the writers' temporary suffixes)."""
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX - NAME_MARGIN:
            raise PathError(path, f"{option}: the name {part[:24]}... has {len(os.fsencode(part))} bytes, more than "
                                  f"the file system's {NAME_MAX} minus {NAME_MARGIN} for temporary suffixes")


def _first_existing(path: Path, option: str) -> tuple[Path, os.stat_result]:
    """`path` or its nearest existing ancestor, with its stat."""
    probe_path = path.absolute()
    while True:
        found = probe(probe_path, option)
        if found is not None or probe_path == probe_path.parent:
            return probe_path, found if found is not None else probe_path.stat()
        probe_path = probe_path.parent


def _check_parent(path: Path, option: str) -> None:
    """The folder that will hold `path` exists as a folder (or can be made) and is writable."""
    ancestor, found = _first_existing(path.parent, option)
    if not stat.S_ISDIR(found.st_mode):
        raise PathError(path, f"{option}: {ancestor} is not a folder")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise PathError(path, f"{option}: {ancestor} is not writable")


def check_out_dir(path: Path, option: str = "--out", outputs: Iterable[str] = ()) -> Path:
    """Check an output folder before the work, creating nothing: refuse a file, a path below a file, an
    unwritable place, a name too long, a symbolic-link loop, and a folder where one of `outputs` (the file
    names the command writes into it) should go."""
    _check_names(path, option)
    found = probe(path, option)
    if found is not None and not stat.S_ISDIR(found.st_mode):
        raise PathError(path, f"{option}: exists and is not a folder")
    _check_parent(path, option)
    if found is not None:
        if not os.access(path, os.W_OK | os.X_OK):
            raise PathError(path, f"{option}: folder is not writable")
        for name in outputs:
            inner = probe(path / name, option)
            if inner is not None and stat.S_ISDIR(inner.st_mode):
                raise PathError(path / name, f"{option}: a folder where the command writes its file {name}: "
                                             f"remove it or choose another {option}")
    return path


def prepare_out_dir(path: Path, option: str = "--out", outputs: Iterable[str] = ()) -> Path:
    """check_out_dir, then create the folder."""
    check_out_dir(path, option, outputs)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PathError(path, f"{option}: cannot create the folder ({os_reason(exc)})") from None
    return path


def check_out_file(path: Path, option: str = "--out") -> Path:
    """Check an output file before the work (overwritten if it exists): refuse a folder, a path below a
    file, a folder that does not exist, an unwritable place, a name too long."""
    _check_names(path, option)
    found = probe(path, option)
    if found is not None and stat.S_ISDIR(found.st_mode):
        raise PathError(path, f"{option}: is a folder, expected a file name")
    if found is not None and not stat.S_ISREG(found.st_mode):
        raise PathError(path, f"{option}: exists and is not a regular file")
    if found is not None and not os.access(path, os.W_OK):
        raise PathError(path, f"{option}: file is not writable")
    _check_parent(path, option)
    if probe(path.parent, option) is None:
        raise PathError(path, f"{option}: the folder {path.parent} does not exist (create it first)")
    return path


def check_input_file(path: Path, option: str) -> Path:
    """An input file that must be a readable regular file (a FIFO or a device would block the run)."""
    found = probe(path, option)
    if found is None:
        raise PathError(path, f"{option}: not found")
    if not stat.S_ISREG(found.st_mode):
        raise PathError(path, f"{option}: not a regular file")
    if not os.access(path, os.R_OK):
        raise PathError(path, f"{option}: not readable")
    return path



MIN_ANALYSED_SAMPLES = 64  # an analysed record shorter than this has no meaningful statistics or spectrum
MEMORY_SHARE = 0.8  # of the memory available now that one command may plan to use
WORKER_BYTES = 0.5e9  # a Dask worker process with the twin's kernels loaded, before its run (measured ~0.35 GB)


def available_memory() -> float | None:
    """Bytes of memory available now (MemAvailable of /proc/meminfo, else the free pages); None if unknown."""
    try:
        with Path("/proc/meminfo").open(encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _gigabytes(n_bytes: float) -> str:
    return f"about {n_bytes / 1e9:.3g} GB" if n_bytes < 1e30 else "more than any machine has"


def check_memory(need_bytes: float, what: str, hint: str) -> None:
    """Refuse (one line, exit 2) a plan whose memory exceeds MEMORY_SHARE of what is available now."""
    available = available_memory()
    if available is not None and not need_bytes <= MEMORY_SHARE * available:
        raise ArgumentError(f"{what} would need {_gigabytes(need_bytes)} of memory, {available / 1e9:.3g} GB "
                            f"are available now: {hint}")


def check_run_size(config: TwinConfig, duration: float, option: str = "--duration",
                   processes: int | None = 1) -> None:
    """A run of `duration` s analysed: at least MIN_ANALYSED_SAMPLES rotor output samples, and `processes`
    such runs at once fit in this machine's memory (more than one: each in a worker process of WORKER_BYTES;
    None: the runs go to another machine's scheduler, whose memory is not known here)."""
    from roadheader_twin.core.config import output_period
    from roadheader_twin.core.simulate import run_memory_bytes

    period = output_period(config)
    if duration < MIN_ANALYSED_SAMPLES * period:
        raise ArgumentError(f"{option} {duration:g}: shorter than {MIN_ANALYSED_SAMPLES} rotor output samples "
                            f"({MIN_ANALYSED_SAMPLES * period:g} s at {1.0 / period:g} Hz)")
    one = run_memory_bytes(config, duration)
    if processes == 1:
        check_memory(one, f"{option} {duration:g}", "shorten the run (a long live run streams: up --record)")
    elif processes is not None:
        check_memory(processes * (WORKER_BYTES + one), f"{processes} workers with {option} {duration:g}",
                     "use fewer --workers or a shorter --duration")


SCHEDULER_SCHEMES = ("tcp", "tls", "ws", "wss")


def scheduler_problem(text: str) -> str | None:
    """Why `text` is not SCHEME://HOST:PORT of a Dask scheduler (tcp, tls, ws, wss; port 1-65535), or None."""
    scheme, sep, rest = text.strip().partition("://")
    host, colon, port = rest.rpartition(":")
    if not sep or scheme not in SCHEDULER_SCHEMES or not colon or not host or not port.isdigit() \
            or not 1 <= int(port) <= 65535 or any(c.isspace() or c in "/?#" for c in host):
        return (f"expected the address of a running Dask scheduler, {'|'.join(SCHEDULER_SCHEMES)}://HOST:PORT "
                f"(e.g. tcp://10.0.0.5:8786), got {text!r}")
    return None
