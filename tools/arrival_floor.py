"""The arrival floor: the arrivals no team can deny a UFV that flies straight at its destination.

Why: against a best-response evader a team's success is at most 100 % minus the evader's arrivals, and a
best response arrives at least where flying straight would (it could fly straight). The episodes that
tools/reachability.py calls unreachable are those in which no searcher, flying any course at its speed,
can come within detection range of the straight path in time; there a straight-flying UFV arrives whatever
the team does. So their share bounds from below the arrivals of any best response against any team, and
100 minus it bounds from above the success any team can keep. This tool flies that straight evader against
each team on the held-out episodes of tools/exploitability.py (seeds s + 2^32), checks the floor episode
by episode (every unreachable episode must end in an arrival, or the yardstick is wrong), and prints:

    .venv/bin/python tools/arrival_floor.py paper-calibrated-cond2 --teams intercept,pretrained:paper-calibrated-cond2
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from exploitability import held_out  # noqa: E402  (tools/exploitability.py, rates.py, reachability.py beside this file)
from rates import markdown, rate, shown  # noqa: E402
from reachability import reachable  # noqa: E402

from aerosurv_fdm import api, seeds  # noqa: E402
from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.evasion import view  # noqa: E402
from aerosurv_fdm.world.base import Outcome, Truth  # noqa: E402
from aerosurv_fdm.world.params import PhysicsParams  # noqa: E402


class Straight:
    """An evader that always heads for its destination (offset 0 of `evasion.view`: in every evader's reach)."""

    def headings(self, truth: Truth, params: PhysicsParams) -> np.ndarray:
        return view.bearing(truth)


def floor(mission: api.Mission, team: str, training_seeds: list[int], episodes: int) -> dict:
    """The floor, the straight evader's arrivals against `team` and the unreachable episodes it missed, on the
    held-out episodes of each training seed."""
    out = np.concatenate([~reachable(mission, episodes, seeds.held_out(s)) for s in training_seeds])
    got = np.concatenate([r.outcomes for r in held_out(mission, team, training_seeds, episodes, Straight())]
                         ) == Outcome.REACHED
    return {"team": team, "floor": rate(out), "straight_reached": rate(got),
            "unreachable_not_reached": int(np.sum(out & ~got))}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mission")
    p.add_argument("--teams", default="intercept", help="comma-separated policy specs (greedy)")
    p.add_argument("--seeds", default=[1, 2, 3], type=lambda t: [int(s) for s in t.split(",")],
                   help="comma-separated seeds s; the episodes are those of s + 2^32")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    mission = api.load_mission(args.mission)
    rows = [floor(mission, team, args.seeds, args.episodes) for team in args.teams.split(",")]
    if args.json:
        print(json.dumps({"mission": mission.name, "seeds": args.seeds, "episodes": args.episodes, "rows": rows}))
        return
    print(f"mission {mission.name}, {len(args.seeds)} x {args.episodes} held-out episodes, teams greedy\n")
    print(markdown(["team", "arrival floor % (unreachable)", "straight UFV reached %", "unreachable, not reached"],
                   [[f"`{r['team']}`", shown(r["floor"]), shown(r["straight_reached"]),
                     str(r["unreachable_not_reached"])] for r in rows]))


if __name__ == "__main__":
    run_tool("arrival_floor", main)
