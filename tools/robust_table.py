"""Teams against the force law and against their own best-response evader, greedy, on the same held-out episodes.

Why: docs/robust.md asks whether the pool-trained team keeps more of its success against a fresh best
response than plain MAPPO keeps against its own; this evaluates each TEAM=EVADER pair with the calls
`aerosurv evaluate --policy TEAM --greedy [--ufv-policy EVADER]` makes and prints a markdown table with
95 % Wilson intervals and the drop in points.

    .venv/bin/python tools/robust_table.py paper-calibrated-cond2 runs/plain=runs/plain_br runs/pool=runs/pool_br
"""

from __future__ import annotations

import argparse

import numpy as np

from aerosurv_fdm import api
from aerosurv_fdm.bench.report import wilson
from aerosurv_fdm.world.base import Outcome

HELD_OUT = 4294967297  # seeds.held_out(1): `aerosurv evaluate`'s default seed for a mission seeded 1


def success(mission: object, team: str, evader: str | None, episodes: int, seed: int) -> tuple[float, str]:
    """The success rate of `team` (greedy) against `evader` (None: the force law), and 'p [lo, hi]' in %."""
    result = api.evaluate_policy(mission, team, episodes=episodes, seed=seed, ufv_policy=evader, greedy=True)
    k = int(np.sum(result.outcomes == Outcome.SUCCESS))
    lo, hi = wilson(k, episodes)
    return 100 * k / episodes, f"{100 * k / episodes:.2f} [{100 * lo:.2f}, {100 * hi:.2f}]"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mission")
    p.add_argument("pairs", nargs="+", metavar="TEAM=EVADER", help="a team and the evader trained against it")
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--seed", type=int, default=HELD_OUT)
    args = p.parse_args()
    mission = api.load_mission(args.mission)
    print(f"mission {args.mission}, {args.episodes} episodes of seed {args.seed}, teams greedy\n")
    print("| team | success % vs the force law | success % vs its best response | drop (points) |\n"
          "|---|---|---|---|")
    for pair in args.pairs:
        team, _, evader = pair.partition("=")
        law, law_text = success(mission, team, None, args.episodes, args.seed)
        br, br_text = success(mission, team, evader, args.episodes, args.seed)
        print(f"| `{team}` | {law_text} | {br_text} | {law - br:.2f} |")


if __name__ == "__main__":
    main()
