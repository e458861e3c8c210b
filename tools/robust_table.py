"""Teams against the force law and against best-response evaders, greedy, on the same held-out episodes.

Why: docs/robust.md asks whether the pool-trained team keeps more of its success against a fresh best
response than plain MAPPO keeps against its own. Against such an evader, success and "reached" are two
different questions (an evader that cannot get through is indifferent between being detected and leaving),
so the table gives success, reached and escaped side by side. Each TEAM=EVADER pair is evaluated with the
calls `aerosurv evaluate --policy TEAM --greedy [--ufv-policy EVADER]` makes, on SEEDS x EPISODES held-out
episodes (seeds s + 2^32, tools/exploitability.py's `held_out`), pooled, 95 % Wilson intervals:

    .venv/bin/python tools/robust_table.py quickstart pretrained:quickstart=runs/br/plain RUN=runs/br/robust
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from exploitability import held_out  # noqa: E402  (tools/exploitability.py beside this file)
from rates import markdown, rate, shown  # noqa: E402

from aerosurv_fdm import api  # noqa: E402
from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

SHOWN = (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED)


def row(mission: api.Mission, team: str, evader: str | None, seeds: list[int], episodes: int) -> list[str]:
    """Success, reached and escaped of `team` (greedy) against `evader` (None: the force law)."""
    outcomes = np.concatenate([r.outcomes for r in held_out(mission, team, seeds, episodes, evader)])
    return [f"`{team}`", "force law" if evader is None else f"`{evader}`",
            *(shown(rate(outcomes == o)) for o in SHOWN)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mission")
    p.add_argument("pairs", nargs="+", metavar="TEAM=EVADER", help="a team and an evader trained against it")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--episodes", type=int, default=1000, help="per seed")
    args = p.parse_args()
    mission = api.load_mission(args.mission)
    seeds = [int(s) for s in args.seeds.split(",")]
    rows, teams = [], []
    for pair in args.pairs:
        team, _, evader = pair.partition("=")
        if team not in teams:
            teams.append(team)
            rows.append(row(mission, team, None, seeds, args.episodes))
        rows.append(row(mission, team, evader, seeds, args.episodes))
    print(f"mission {args.mission}, {len(seeds)} x {args.episodes} episodes (seeds {args.seeds} + 2^32), "
          "teams greedy\n")
    print(markdown(["team", "UFV", "success %", "reached %", "escaped %"], rows))


if __name__ == "__main__":
    run_tool("robust_table", main)
