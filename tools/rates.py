"""Success rates as the tools' tables print them: percent with its 95 % Wilson interval, in markdown.

Why a module: every comparison tool pools per-episode hits and prints them the same way; one place
keeps the rounding and the interval identical across their tables.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from aerosurv_fdm.bench.report import wilson  # noqa: E402


def rate(hits: np.ndarray) -> dict[str, float]:
    """{'rate', 'lo', 'hi'} in % of boolean per-episode hits."""
    lo, hi = wilson(int(hits.sum()), len(hits))
    return {"rate": round(100 * float(hits.mean()), 2), "lo": round(100 * lo, 2), "hi": round(100 * hi, 2)}


def shown(v: dict[str, float]) -> str:
    """'p [lo, hi]' of a `rate`."""
    return f"{v['rate']:.2f} [{v['lo']:.2f}, {v['hi']:.2f}]"


def markdown(head: list[str], rows: list[list[str]]) -> str:
    """A markdown table of `head` and `rows` (cells already formatted)."""
    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] +
                     ["| " + " | ".join(row) + " |" for row in rows])
