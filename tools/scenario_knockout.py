"""What each degradation of `scenarios/all` costs a team: `all` again with one group of knobs set neutral.

Why: `all` stacks every degradation, and a team's loss there is only understood piece by piece. For each
group (wind and turbulence, the radar, the searchers' detection probability, the link, attrition) it
evaluates the team on `all` with that group neutral, on the same SEEDS x EPISODES kinematic episodes
(trained teams greedy), beside `all` itself and `all` with every group neutral (calm air). The rise
over `all` is what that group cost. Run (figures quoted in docs/scenarios.md):

  .venv/bin/python tools/scenario_knockout.py --policy runs/mappo-calm --seeds 1001,1002,1003 --episodes 1000
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from scenario_table import cell, mission_of, outcomes, rate  # noqa: E402

from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

GROUPS = {
    "wind and turbulence": ("weather.wind_speed_ms=0", "weather.turbulence=none"),
    "radar": ("sensing.radar_pd=1", "sensing.radar_sigma_km=0", "sensing.radar_heading_sigma_deg=0",
              "sensing.radar_period_steps=1", "sensing.radar_latency_steps=0"),
    "searcher detection": ("sensing.searcher_pd=1",),
    "link": ("comms.command_loss=0",),
    "attrition": ("attrition.rate_per_h=0",),
}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", required=True, help="a policy spec or run folder")
    p.add_argument("--seeds", default="1001,1002,1003", help="comma-separated evaluation root seeds")
    p.add_argument("--episodes", type=int, default=1000, help="kinematic episodes per seed")
    args = p.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    rows = {"`all`": (), **{f"`all` without {k}": v for k, v in GROUPS.items()},
            "`all` without any (calm)": tuple(x for v in GROUPS.values() for x in v)}
    base = None
    print(f"| {args.policy} on | success % (95 %) | rise over `all` |\n|---|---|---|")
    for label, sets in rows.items():
        mission = mission_of("all", args.policy, sets)
        pooled = np.concatenate([outcomes(mission, args.policy, s, args.episodes) for s in seeds])
        r = rate(pooled == Outcome.SUCCESS)
        base = r["rate"] if base is None else base
        print(f"| {label} | {cell(r)} | {r['rate'] - base:+.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    run_tool("scenario_knockout", main)
