"""The figure of docs/baselines.md: encircle's net on one episode of an evading UFV, and how it ends.

    .venv/bin/python tools/encircle_figure.py [--mission paper-calibrated-cond2] [--seed 11] [--episode 0]
        [--step 2] [--out docs/figures/encircle-geometry.png]

Left: the plan the team computes at decision --step (read back from searcher 1's state; every searcher
computes the same one): the UFV's heading, the destination bearing read back from the force law, the
net's centre C on that path, each searcher's slot and the line it flies toward it. Right: the whole
episode as flown, with the step at which the UFV first had searchers on all sides (the attack).
Default episode: the first success of the seed whose UFV crosses the middle of the area.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from aerosurv_fdm.mission import Mission, load  # noqa: E402
from aerosurv_fdm.plots import SEARCHER_COLOURS, draw_area, plt  # noqa: E402
from aerosurv_fdm.policies.encircle import EncirclePolicy, destination_bearing, largest_gap, team_picture  # noqa: E402
from aerosurv_fdm.sentinel import Sentinel  # noqa: E402
from aerosurv_fdm.world.base import Episodes, Truth  # noqa: E402
from aerosurv_fdm.world.episodes import draw_episodes, rng  # noqa: E402
from aerosurv_fdm.world.kinematic import KinematicWorld  # noqa: E402

Frame = dict[str, np.ndarray]  # one decision's truth of the whole batch


def fly(mission: Mission, policy: EncirclePolicy, episodes: Episodes) -> list[Frame]:
    """Every decision's truth of a batch of episodes (a list, index = step)."""
    world, sentinel = KinematicWorld(mission), Sentinel.for_mission(mission)
    truth = world.reset(episodes)
    frames = [_copy(truth)]
    while truth.running.any():
        truth = world.step(policy.act(sentinel.observe(truth), None))
        frames.append(_copy(truth))
    return frames


def _copy(truth: Truth) -> Frame:
    return {"s": truth.searcher_xy.copy(), "h": truth.searcher_heading.copy(), "u": truth.ufv_xy.copy(),
            "uh": truth.ufv_heading.copy(), "out": truth.outcome.copy(), "dest": truth.dest_xy.copy(),
            "entry": truth.entry_xy.copy(), "t": truth.t.copy()}


def to_world(local: np.ndarray, xy: np.ndarray, heading: float) -> np.ndarray:
    c, s = np.cos(heading), np.sin(heading)
    return xy + np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])


def pick(frames: list[Frame], episodes: Episodes) -> int:
    """The first success whose entry and destination are at least 120 deg apart."""
    final = frames[-1]["out"]
    apart = np.abs(np.angle(np.exp(1j * (episodes.dest_angle - episodes.entry_angle))))
    hits = np.flatnonzero((final == 1) & (apart > np.radians(120)))
    return int(hits[0]) if hits.size else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="paper-calibrated-cond2")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--episode", type=int, default=None)
    ap.add_argument("--step", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / "encircle-geometry.png")
    args = ap.parse_args()
    mission = load(args.mission)
    policy, sentinel = EncirclePolicy(mission), Sentinel.for_mission(mission)
    episodes = draw_episodes(rng(args.seed, "episodes"), 200)
    frames = fly(mission, policy, episodes)
    e = pick(frames, episodes) if args.episode is None else args.episode
    steps = int(frames[-1]["t"][e])
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.4))
    attack_step = _plan(left, mission, policy, sentinel, frames, e, min(args.step, steps - 1))
    _episode(right, mission, frames, e, steps, attack_step)
    fig.suptitle(f"encircle on {mission.name}, seed {args.seed}, episode {e}", fontsize=11)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=72)
    print(f"{args.out} ({args.out.stat().st_size // 1024} kB), episode {e}")
    return 0


def _states(sentinel: Sentinel, f: Frame, e: int) -> np.ndarray:
    truth = Truth(f["s"][e:e + 1], f["h"][e:e + 1], f["u"][e:e + 1], f["uh"][e:e + 1], f["dest"][e:e + 1],
                  f["entry"][e:e + 1], f["t"][e:e + 1], np.zeros(1, np.int8), 300.0,
                  np.ones((1, f["s"].shape[1]), np.bool_), np.zeros(1, np.int64), 0)
    return sentinel.observe(truth)


def _plan(ax: plt.Axes, mission: Mission, policy: EncirclePolicy, sentinel: Sentinel, frames: list[Frame], e: int,
          k: int) -> int | None:
    f = frames[k]
    states = _states(sentinel, f, e)
    p, u, team = team_picture(states, sentinel.scale)
    centre, slot = policy.slots(p, u, team)
    bearing = destination_bearing(p, u, team, policy.step, policy.law)
    draw_area(ax, mission.area.radius_km, f["entry"][e], f["dest"][e])
    ufv, host_xy, host_h = f["u"][e], f["s"][e, 0], f["h"][e, 0]
    c = to_world(centre[0, 0], host_xy, host_h)
    path_dir = to_world(bearing[0, 0], np.zeros(2), host_h)
    ax.plot(*np.stack([ufv, ufv + 600 * path_dir]).T, ":", color="tab:red", lw=1, label="predicted path")
    ax.plot(*c, "kx", ms=9, mew=2, label="net centre C")
    ax.add_patch(plt.Circle(tuple(c), policy.ring, fill=False, color="grey", ls="--", lw=0.8))
    for i in range(f["s"].shape[1]):
        col = SEARCHER_COLOURS[i]
        s_xy, s_h = f["s"][e, i], f["h"][e, i]
        target = to_world(slot[0, i], s_xy, s_h)
        ax.plot(*s_xy, "o", color=col, ms=7, label=f"searcher {i + 1}")
        ax.annotate("", xy=tuple(target), xytext=tuple(s_xy), arrowprops={"arrowstyle": "->", "color": col,
                                                                           "lw": 1, "ls": "--"})
        ax.plot(*target, "s", color=col, ms=6, mfc="none")
    ax.plot(*ufv, "^", color="tab:red", ms=8, label="UFV")
    ax.annotate("", xy=tuple(ufv + 60 * np.array([np.cos(f["uh"][e]), np.sin(f["uh"][e])])), xytext=tuple(ufv),
                arrowprops={"arrowstyle": "->", "color": "tab:red"})
    lim = 1.15 * mission.area.radius_km + policy.ring
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_title(f"step {k}: slots (squares) on the net, leaning to the team's side", fontsize=10)
    ax.legend(fontsize=7, loc="lower left")
    for step, g in enumerate(frames[:int(frames[-1]["t"][e]) + 1]):
        p, _, team = team_picture(_states(sentinel, g, e), sentinel.scale)
        if largest_gap(p, team)[0, 0] < policy.gap:
            return step
    return None


def _episode(ax: plt.Axes, mission: Mission, frames: list[Frame], e: int, steps: int, attack_step: int | None) -> None:
    f0 = frames[0]
    draw_area(ax, mission.area.radius_km, f0["entry"][e], f0["dest"][e])
    track = np.stack([g["s"][e] for g in frames[:steps + 1]])
    ufv = np.stack([g["u"][e] for g in frames[:steps + 1]])
    for i in range(track.shape[1]):
        ax.plot(track[:, i, 0], track[:, i, 1], "-o", color=SEARCHER_COLOURS[i], ms=3, lw=1.2)
        ax.add_patch(plt.Circle(tuple(track[-1, i]), mission.detection.radius_km, fill=False,
                                color=SEARCHER_COLOURS[i], ls="--", lw=0.8))
    ax.plot(ufv[:, 0], ufv[:, 1], "-^", color="tab:red", ms=3, lw=1.5)
    if attack_step is not None:
        ax.plot(*ufv[attack_step], "o", ms=14, mfc="none", color="black", label=f"attack from step {attack_step}")
        ax.legend(fontsize=7, loc="lower left")
    outcome = {1: "success", 2: "reached", 3: "escaped", 4: "timeout"}.get(int(frames[-1]["out"][e]), "?")
    ax.set_title(f"as flown: {outcome} after {steps} steps", fontsize=10)


if __name__ == "__main__":
    sys.exit(main())
