"""Progress of long work on stderr: a tqdm bar on a terminal, a plain line every ten seconds
(and at the end) otherwise, or a callback; nothing when quiet.

The sweeps, the stiffening map and the animations report through one :class:`Progress`, so
their lines read alike (``spinbeam sweep: 120/400 cases, 31.2 cases/s, ETA 9 s``).

Examples
--------
>>> seen = []
>>> p = Progress("demo", 3, unit="case", callback=lambda done, total: seen.append(done))
>>> for _ in range(3):
...     p.update(1)
>>> p.close(); seen
[1, 2, 3]
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from typing import Any

__all__ = ["Progress"]

#: Seconds between two plain progress lines.
INTERVAL = 10.0


class Progress:
    """Counts ``total`` items of work done, ``already`` of them before this run.

    Parameters
    ----------
    label
        What is working, e.g. ``"spinbeam sweep"``.
    total, already
        Items in all, and those done before (a resumed study).
    unit
        The item's name in the lines (``"case"``, ``"frame"``).
    quiet
        Report nothing (a callback is still called).
    callback
        ``callback(done, total)`` after each update, instead of the lines.
    """

    def __init__(
        self,
        label: str,
        total: int,
        *,
        unit: str = "case",
        already: int = 0,
        quiet: bool = False,
        callback: Callable[[int, int], Any] | None = None,
    ) -> None:
        self.label, self.unit = label, unit
        self.total, self.done, self.already = total, already, already
        self.callback = callback
        self.quiet = quiet
        self.start = time.perf_counter()
        self.last = self.start
        self.bar: Any = None
        if not quiet and callback is None and _terminal():
            try:
                from tqdm import tqdm  # optional (the sweep extra)

                self.bar = tqdm(
                    total=total, initial=already, unit=unit, file=sys.stderr, desc=label
                )
            except ImportError:
                self.bar = None

    def update(self, count: int) -> None:
        """``count`` more items done."""
        self.done += count
        if self.callback is not None:
            self.callback(self.done, self.total)
        elif self.bar is not None:
            self.bar.update(count)
        elif not self.quiet:
            now = time.perf_counter()
            if now - self.last >= INTERVAL or self.done == self.total:
                rate = (self.done - self.already) / max(now - self.start, 1e-9)
                eta = (self.total - self.done) / rate if rate > 0 else math.inf
                print(
                    f"{self.label}: {self.done}/{self.total} {self.unit}s, {rate:.1f} "
                    f"{self.unit}s/s, ETA {eta:.0f} s",
                    file=sys.stderr,
                    flush=True,
                )
                self.last = now

    def close(self) -> None:
        """End the bar (plain lines need no end)."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _terminal() -> bool:
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, ValueError):  # a closed or replaced stream
        return False
