"""`aerosurv export MISSION --plan FILE`: the mission as a QGroundControl .plan file.

Why: planners open missions in QGroundControl; the file holds the fence, the rally points and every
searcher's mission items, the same the vehicles hand out over the mission protocol (flightfiles/qgc_plan.py).
"""

from __future__ import annotations

import argparse

from aerosurv_fdm import api
from aerosurv_fdm.commands.common import add_mission_argument, load_mission, out_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="write a mission for other tools: a QGroundControl .plan")
    add_mission_argument(p, optional=True)
    p.add_argument("--plan", type=out_file, required=True, metavar="FILE", help="QGroundControl .plan file to write")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    path = api.write_plan(mission, api.check_path(args.plan))
    print(f"wrote {path}: {mission.name}, fence, rally points and mission items of "
          f"{mission.searchers.count} searchers")
    return 0
