"""A team against the paper's force law and against a learned evader, on the same held-out episodes.

Why: docs/evasion.md reports how much a best-response evader (`aerosurv train --side ufv`) takes from a
team; this prints that comparison as a markdown table with 95 % Wilson intervals, from the same calls
`aerosurv evaluate --policy P [--ufv-policy RUN]` makes, so every row is reproducible by either.

    .venv/bin/python tools/evasion_table.py paper-cond2 --policy intercept --ufv-policy runs/ev \
        [--figure docs/figures/evader-episode.png --episode 11]

--figure draws episode --episode of the same seed twice, side by side: the force-law UFV and the evader.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rates import rate, shown  # noqa: E402  (tools/rates.py beside this file)

from aerosurv_fdm import api, seeds  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mission")
    p.add_argument("--policy", required=True)
    p.add_argument("--ufv-policy", required=True)
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--seed", type=int, default=seeds.held_out(1),
                   help="root seed of the episodes (default: the held-out episodes of a mission seeded 1)")
    p.add_argument("--figure", default=None, help="PNG of one episode against both UFVs")
    p.add_argument("--episode", type=int, default=0, help="the episode --figure draws")
    args = p.parse_args()
    mission = api.load_mission(args.mission)
    print(f"mission {args.mission}, team {args.policy}, {args.episodes} episodes of seed {args.seed}\n")
    print("| UFV | success % | reached % | escaped % | timeout % |\n|---|---|---|---|---|")
    drawn = []
    for name, ufv in (("force law", None), (f"evader `{args.ufv_policy}`", args.ufv_policy)):
        result = api.evaluate_policy(mission, args.policy, episodes=args.episodes, seed=args.seed, ufv_policy=ufv,
                                     greedy=True,
                                     record=args.episode + 1 if args.figure else 0)
        drawn.append((name.split(" `")[0], result))
        cells = [shown(rate(result.outcomes == o)) for o in (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED,
                                                    Outcome.TIMEOUT)]
        print(f"| {name} | " + " | ".join(cells) + " |")
    if args.figure:
        figure(args.figure, drawn, args.episode, mission)


def figure(path: str, drawn: list, episode: int, mission: object) -> None:
    """Episode `episode` of each result, side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import draw_trajectory

    fig, axes = plt.subplots(1, len(drawn), figsize=(5 * len(drawn), 5), dpi=100)
    for ax, (name, result) in zip(axes, drawn):
        track = result.trajectories[episode]
        draw_trajectory(ax, track, mission.detection.radius_km,
                        f"UFV: the {name}; {Outcome(track.outcome).label} at step {len(track.ufv_xy) - 1}")
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(f"{mission.name}, team {drawn[0][1].policy}, episode {episode} of seed {drawn[0][1].seed}")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    main()
