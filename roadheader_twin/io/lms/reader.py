"""LMS-style measurement files in and out: one entry point for UFF 58/58b, Test.Lab .mat and CSV.

`read_lms(path)` picks the reader by extension (.uff .unv .58 .txt-with-UFF -> UFF; .mat -> Test.Lab;
.csv -> CSV) and returns a `Measurement` (channels and spectra, SI units). `write_uff` writes UFF 58
(time channels and the spectra it is given).
Every defect raises `roadheader_twin.errors.DataFormatError` with a one-line "<file>: <what>" message.
"""

from __future__ import annotations

import stat
from pathlib import Path

from roadheader_twin.checks import probe
from roadheader_twin.core.channels import Channel, Spectrum
from roadheader_twin.io.lms.common import Measurement, fail
from roadheader_twin.io.lms.csv_file import read_csv_channels, write_csv_channels
from roadheader_twin.io.lms.testlab_mat import read_testlab_mat
from roadheader_twin.io.lms.uff import read_uff, write_uff

__all__ = [
    "Measurement",
    "Spectrum",
    "read_channels",
    "read_csv_channels",
    "read_lms",
    "read_testlab_mat",
    "read_uff",
    "write_csv_channels",
    "write_uff",
]

UFF_SUFFIXES = (".uff", ".unv", ".58", ".bunv", ".ufb")


def read_lms(path: Path | str) -> Measurement:
    """Read any supported measurement file by its extension; DataFormatError otherwise."""
    p = Path(path)
    found = probe(p, "measurement file")  # a name too long or a symbolic-link loop: one line
    if found is None:
        raise fail(p, "file not found")
    if not stat.S_ISREG(found.st_mode):  # a FIFO or a device would block the read
        raise fail(p, "not a regular file")
    suffix = p.suffix.lower()
    if suffix in UFF_SUFFIXES:
        return read_uff(p)
    if suffix == ".mat":
        return read_testlab_mat(p)
    if suffix in (".csv", ".tsv"):
        return read_csv_channels(p)
    if suffix == ".txt":
        head = p.read_bytes()[:200]
        return read_uff(p) if head.lstrip().startswith(b"-1") else read_csv_channels(p)
    raise fail(p, f"unknown file type {suffix!r} (expected {', '.join(UFF_SUFFIXES)}, .mat, .csv)")


def read_channels(path: Path | str) -> list[Channel]:
    """Only the time channels of a measurement file; DataFormatError if it holds none."""
    m = read_lms(path)
    if not m.channels:
        raise fail(m.path, "holds spectra only, no time channels")
    return m.channels
