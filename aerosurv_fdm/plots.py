"""Pictures: episode trajectories in the style of the paper's Fig. 8 (headless matplotlib)."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from aerosurv_fdm.evaluate import Trajectory  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

SEARCHER_COLOURS = ("tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink")


def draw_area(ax: plt.Axes, radius_km: float, entry_xy: np.ndarray, dest_xy: np.ndarray) -> None:
    """The surveillance circle, the UFV's entry and destination, and the plane's axes."""
    r = radius_km
    ax.add_patch(plt.Circle((0, 0), r, fill=False, color="tab:pink", lw=1.5))
    ax.plot(*entry_xy, "ks", ms=6, label="entry")
    ax.plot(*dest_xy, "k*", ms=10, label="destination")
    ax.set_xlim(-1.15 * r, 1.15 * r)
    ax.set_ylim(-1.15 * r, 1.15 * r)
    ax.set_aspect("equal")
    ax.set_xlabel("x (km, east)")
    ax.set_ylabel("y (km, north)")
    ax.grid(alpha=0.3)


def draw_trajectory(ax: plt.Axes, tr: Trajectory, detect_km: float, title: str = "") -> None:
    """Area, searcher tracks with detection circles at the end, UFV track."""
    draw_area(ax, tr.radius_km, tr.entry_xy, tr.dest_xy)
    for i in range(tr.searcher_xy.shape[1]):
        c = SEARCHER_COLOURS[i % len(SEARCHER_COLOURS)]
        path = tr.searcher_xy[:, i]
        ax.plot(path[:, 0], path[:, 1], "-o", color=c, ms=3, lw=1.2, label=f"searcher {i + 1}")
        ax.add_patch(plt.Circle(tuple(path[-1]), detect_km, fill=False, color=c, ls="--", lw=0.8))
        if len(path) > 1:
            d = path[-1] - path[-2]
            ax.annotate("", xy=tuple(path[-1] + 0.3 * d), xytext=tuple(path[-1]),
                        arrowprops={"arrowstyle": "->", "color": c})
    u = tr.ufv_xy
    ax.plot(u[:, 0], u[:, 1], "-^", color="tab:red", ms=3, lw=1.5, label="UFV")
    ax.set_title(title or outcome_title(tr), fontsize=10)


def safe_name(text: str) -> str:
    """`text` as one file-name component: a policy path such as runs/quickstart__s1 becomes runs_quickstart__s1."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "unnamed"


def outcome_title(tr: Trajectory) -> str:
    return f"{Outcome(tr.outcome).name.lower()} after {len(tr.ufv_xy) - 1} steps"


def plot_trajectories(trajectories: list[Trajectory], detect_km: float, out_dir: Path, prefix: str,
                      title: str = "") -> list[Path]:
    """One PNG per episode, named <prefix>-episode<k>.png (prefix made file-safe); returns the paths written.

    `title` (e.g. "quickstart, policy pursuit") heads every picture, followed by the episode and its outcome.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, tr in enumerate(trajectories):
        fig, ax = plt.subplots(figsize=(6, 6))
        draw_trajectory(ax, tr, detect_km, f"{title}, episode {k}: {outcome_title(tr)}" if title else "")
        ax.legend(loc="upper right", fontsize=8)
        path = out_dir / f"{safe_name(prefix)}-episode{k:03d}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        paths.append(path)
    return paths


def side_by_side(panels: list[tuple[str, Trajectory]], detect_km: float, path: Path) -> Path:
    """Several policies' flights of the same episode next to each other (Fig. 8)."""
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 6), squeeze=False)
    for ax, (title, tr) in zip(axes[0], panels):
        draw_trajectory(ax, tr, detect_km, f"{title}: {Outcome(tr.outcome).name.lower()}")
    axes[0][0].legend(loc="upper right", fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def rate_band(ax: plt.Axes, x: np.ndarray, runs: np.ndarray, label: str, marker: str) -> None:
    """Mean over seeds with a min-max band (runs: seeds x blocks, in %)."""
    mean = runs.mean(axis=0)
    ax.plot(x, mean, marker=marker, label=label)
    if len(runs) > 1:
        ax.fill_between(x, runs.min(axis=0), runs.max(axis=0), alpha=0.2)
