"""Progress of long runs on stderr: a tqdm bar on a terminal, a line every 10 % in a log."""

from __future__ import annotations

import sys
from types import TracebackType

from tqdm import tqdm


class Progress:
    """Call update(done, total) as work proceeds (units of sim seconds); use as a context manager."""

    def __init__(self, label: str, total: float, enabled: bool = True) -> None:
        self.label = label
        self.total = total
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self._bar: tqdm[None] | None = None
        self._next_report = 0.1
        if enabled and self.tty:
            self._bar = tqdm(
                total=round(total, 3),
                desc=label,
                unit="s sim",
                file=sys.stderr,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s sim "
                "[{elapsed}<{remaining}]",
            )

    def update(self, done: float, total: float) -> None:
        """Report that `done` of `total` is finished."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.n = round(min(done, total), 3)
            self._bar.refresh()
        elif total > 0 and done / total >= self._next_report:
            print(
                f"{self.label}: {100 * done / total:3.0f} % ({done:.1f} of {total:.1f} s sim)",
                file=sys.stderr,
                flush=True,
            )
            while self._next_report <= done / total:
                self._next_report += 0.1

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._bar is not None:
            self._bar.close()
