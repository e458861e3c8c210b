"""A run's learning curve.

Why: the paper's Fig. 7 is the success rate per block of 1000 episodes; every run plots its metrics
table (`run_folder.write_metrics`, one row per block) the same way, with the curriculum stages marked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def plot_curve(path: Path, rows: list[dict[str, Any]], title: str, baselines: dict[str, float] | None = None) -> None:
    """Every outcome's rate per block against episodes (PNG), a dotted line where a new stage begins, and
    the success rate of each of `baselines` (name -> rate) as a horizontal line."""
    if not rows:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ends = [r["episode_end"] for r in rows]
    ax.plot(ends, [100.0 * r["success_rate"] for r in rows], "o-", label="success (UFV detected)")
    ax.plot(ends, [100.0 * r["reached_rate"] for r in rows], "s--", ms=3, label="UFV reached its destination")
    ax.plot(ends, [100.0 * r["escaped_rate"] for r in rows], "v--", ms=3, label="UFV left the area")
    if any(r["timeout_rate"] > 0 for r in rows):
        ax.plot(ends, [100.0 * r["timeout_rate"] for r in rows], "x:", ms=3, label="time limit")
    for prev, row in zip(rows, rows[1:]):
        if row["stage"] != prev["stage"]:
            ax.axvline(prev["episode_end"], color="grey", ls=":", lw=1)
    for (name, rate), style in zip((baselines or {}).items(), (":", "-.", "--", (0, (1, 3)))):
        ax.axhline(100.0 * rate, color="black", ls=style, lw=1.0, label=f"{name} success (evaluation)")
    ax.set_xlabel("episodes")
    ax.set_ylabel("rate per block [%]")
    ax.set_title(title)
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
