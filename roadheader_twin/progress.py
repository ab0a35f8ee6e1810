"""Progress of long runs on stderr: a tqdm bar on a terminal, a line every 10 % in a log.

`ProgressBase` is what every reporter shares (this one, sweep.progress, calibrate.progress): the optional bar,
closing it, and the every-tenth rule of the log lines.
"""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Self

from tqdm import tqdm


class ProgressBase:
    """A reporter's tqdm bar (None off a terminal or when disabled), closed by close() or on leaving `with`."""

    def __init__(self, bar: tqdm[None] | None) -> None:
        self._bar = bar
        self._next_tenth = 0.1

    def _tenth_reached(self, fraction: float) -> bool:
        """True when `fraction` (done / total) has reached a tenth not yet reported (it then counts as reported)."""
        if fraction < self._next_tenth:
            return False
        while self._next_tenth <= fraction:
            self._next_tenth += 0.1
        return True

    def close(self, failed: bool = False) -> None:
        """Close the bar, if there is one; `failed` erases it, so that the error is the only line left."""
        if self._bar is not None:
            if failed:
                self._bar.leave = False
            self._bar.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close(failed=exc_type is not None)


class Progress(ProgressBase):
    """Call update(done, total) as work proceeds (units of sim seconds); use as a context manager."""

    def __init__(self, label: str, total: float, enabled: bool = True) -> None:
        self.label = label
        self.total = total
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        bar: tqdm[None] | None = None
        if enabled and self.tty:
            bar = tqdm(
                total=round(total, 3),
                desc=label,
                unit="s sim",
                file=sys.stderr,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s sim "
                "[{elapsed}<{remaining}]",
            )
        super().__init__(bar)

    def update(self, done: float, total: float) -> None:
        """Report that `done` of `total` is finished."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.n = round(min(done, total), 3)
            self._bar.refresh()
        elif total > 0 and self._tenth_reached(done / total):
            print(
                f"{self.label}: {100 * done / total:3.0f} % ({done:.1f} of {total:.1f} s sim)",
                file=sys.stderr,
                flush=True,
            )
