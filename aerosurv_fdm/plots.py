"""Pictures: episode trajectories in the style of the paper's Fig. 8, flown-over-kinematic tracks, tlog replays
(headless matplotlib)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from aerosurv_fdm.results import Trajectory, outcome_name  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

if TYPE_CHECKING:
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mavlink.tlog_episodes import Episode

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


def draw_flown(path: Path, kin: Trajectory, rows: list[list[dict]], ufv: np.ndarray | list[np.ndarray], outcome: int,
               detect_km: float, flown: str = "JSBSim", heading: str = "") -> None:
    """The flown tracks (solid: JSBSim per sample, or `flown`) over the kinematic tracks (dashed, per decision);
    `heading` (mission, policy, episode) tops the title."""
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_area(ax, kin.radius_km, kin.entry_xy, kin.dest_xy)
    for i, track in enumerate(rows):
        c = SEARCHER_COLOURS[i % len(SEARCHER_COLOURS)]
        k = kin.searcher_xy[:, i]
        ax.plot(k[:, 0], k[:, 1], "--o", color=c, ms=3, lw=1.0, alpha=0.6,
                label=f"searcher {i + 1} kinematic")
        xy = np.array([(s["x_km"], s["y_km"]) for s in track])
        ax.plot(xy[:, 0], xy[:, 1], "-", color=c, lw=1.6, label=f"searcher {i + 1} {flown}")
        ax.add_patch(plt.Circle(tuple(xy[-1]), detect_km, fill=False, color=c, ls=":", lw=0.8))
    ax.plot(kin.ufv_xy[:, 0], kin.ufv_xy[:, 1], "--^", color="tab:red", ms=3, lw=1.0, alpha=0.6,
            label="UFV kinematic")
    u = np.asarray(ufv)
    ax.plot(u[:, 0], u[:, 1], "-^", color="darkred", ms=3, lw=1.6, label=f"UFV ({flown} episode)")
    ax.set_title((f"{heading}\n" if heading else "") + f"{flown}: {outcome_name(outcome)} after {len(u) - 1} "
                 f"steps; kinematic: {outcome_name(kin.outcome)} after {len(kin.ufv_xy) - 1} steps", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def draw_replay(episodes: list[Episode], cfg: MavlinkConfig, heading: str, out: Path) -> None:
    """One panel per episode of a tlog: every vehicle's track as a line, the UFV in red, the end points marked."""
    from aerosurv_fdm.mavlink.tlog_episodes import vehicle_name

    cols = min(3, len(episodes))
    rows = math.ceil(len(episodes) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 5.5 * rows), squeeze=False)
    for ax, ep in zip(axes.flat, episodes):
        for sysid, pts in sorted(ep.vehicles.items()):
            name = vehicle_name(sysid, cfg)
            colour = "grey" if name == "sentinel" else SEARCHER_COLOURS[(sysid - 1) % len(SEARCHER_COLOURS)]
            xs, ys = zip(*pts)
            ax.plot(xs, ys, "-", color=colour, lw=1.4, label=name)
            ax.plot(xs[-1], ys[-1], "o", color=colour, ms=4)
        if ep.ufv:
            xs, ys = zip(*ep.ufv)
            ax.plot(xs, ys, "-", color="tab:red", lw=1.6, label=ep.ufv_name)
            ax.plot(xs[-1], ys[-1], "^", color="tab:red", ms=6)
        ax.set_title(ep.title, fontsize=10)
        ax.set_xlabel("longitude (deg)")
        ax.set_ylabel("latitude (deg)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    for ax in list(axes.flat)[len(episodes):]:
        ax.set_visible(False)
    fig.suptitle(heading, fontsize=12)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
