"""Teams against the force law and against their own best-response evader, greedy, on the same held-out episodes.

Why: docs/robust.md asks whether the pool-trained team keeps more of its success against a fresh best
response than plain MAPPO keeps against its own; this evaluates each TEAM=EVADER pair with the calls
`aerosurv evaluate --policy TEAM --greedy [--ufv-policy EVADER]` makes and prints a markdown table of success
and reached rates with 95 % Wilson intervals.

    .venv/bin/python tools/robust_table.py paper-calibrated-cond2 runs/plain=runs/plain_br runs/pool=runs/pool_br
"""

from __future__ import annotations

import argparse

import numpy as np

from aerosurv_fdm import api
from aerosurv_fdm.bench.report import wilson
from aerosurv_fdm.world.base import Outcome

HELD_OUT = 4294967297  # seeds.held_out(1): `aerosurv evaluate`'s default seed for a mission seeded 1


def rates(mission: object, team: str, evader: str | None, episodes: int, seed: int) -> dict[Outcome, tuple]:
    """Success and reached rates of `team` (greedy) against `evader` (None: the force law): (%, 'p [lo, hi]')."""
    result = api.evaluate_policy(mission, team, episodes=episodes, seed=seed, ufv_policy=evader, greedy=True)
    out = {}
    for outcome in (Outcome.SUCCESS, Outcome.REACHED):
        k = int(np.sum(result.outcomes == outcome))
        lo, hi = wilson(k, episodes)
        out[outcome] = 100 * k / episodes, f"{100 * k / episodes:.2f} [{100 * lo:.2f}, {100 * hi:.2f}]"
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mission")
    p.add_argument("pairs", nargs="+", metavar="TEAM=EVADER", help="a team and the evader trained against it")
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--seed", type=int, default=HELD_OUT)
    args = p.parse_args()
    mission = api.load_mission(args.mission)
    print(f"mission {args.mission}, {args.episodes} episodes of seed {args.seed}, teams greedy\n")
    print("| team | UFV | success % | reached % |\n|---|---|---|---|")
    for pair in args.pairs:
        team, _, evader = pair.partition("=")
        for name, ufv in (("force law", None), (f"`{evader}`", evader)):
            got = rates(mission, team, ufv, args.episodes, args.seed)
            print(f"| `{team}` | {name} | {got[Outcome.SUCCESS][1]} | {got[Outcome.REACHED][1]} |")

if __name__ == "__main__":
    main()
