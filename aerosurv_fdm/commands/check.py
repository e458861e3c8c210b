"""`aerosurv check MISSION`: validate a mission and print it fully resolved."""

from __future__ import annotations

import argparse

from aerosurv_fdm import api
from aerosurv_fdm.commands.common import add_mission_argument, load_mission


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("check", help="validate a mission file and print the resolved mission")
    add_mission_argument(p)
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    print(f"# {api.mission_path(args.mission)}: valid (schema_version {mission.schema_version})")
    print(f"# seeds (docs/seeds.md): training draws from {mission.seed}; evaluate and pilot without --seed "
          f"from {api.default_seed(mission)}")
    print(api.mission_yaml(mission), end="")
    return 0
