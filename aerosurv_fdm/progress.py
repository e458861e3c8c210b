"""A dependency-free progress bar on stderr (silent with --quiet or when stderr is not a terminal)."""

from __future__ import annotations

import sys
import time


class Progress:
    """Redraws at most 10 times a second; `note` carries a live figure such as the success rate."""

    def __init__(self, total: int, label: str, quiet: bool = False) -> None:
        self.total, self.label = max(total, 1), label
        self.enabled = not quiet and sys.stderr.isatty()
        self.start = self.last = time.perf_counter()
        self.done = 0

    def update(self, done: int, note: str = "") -> None:
        self.done = done
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 0.1 and done < self.total):
            return
        self.last = now
        frac = min(done / self.total, 1.0)
        rate = done / max(now - self.start, 1e-9)
        eta = (self.total - done) / rate if rate > 0 else 0.0
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r{self.label} [{bar:<30}] {done}/{self.total} {rate:,.0f}/s eta {eta:4.0f}s {note}")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()
