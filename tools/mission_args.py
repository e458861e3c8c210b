"""The command line of a yardstick tool that measures one mission on seeded episodes.

Why a module: tools/reachability.py and tools/headroom.py take the same MISSION, --episodes, --seed,
--set and --json, and read them the same way; one place keeps their flags and meaning alike.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from aerosurv_fdm import mission as mission_io  # noqa: E402
from aerosurv_fdm.mission import Mission  # noqa: E402


def parser(doc: str, episodes: int, seed: int, seed_help: str) -> argparse.ArgumentParser:
    """MISSION, --episodes (default `episodes`), --seed (default `seed`), --set KEY=VALUE, --json."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("mission")
    p.add_argument("--episodes", type=int, default=episodes)
    p.add_argument("--seed", type=int, default=seed, help=seed_help)
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true")
    return p


def mission(args: argparse.Namespace) -> Mission:
    """The mission the parsed arguments name, with their --set overrides."""
    return mission_io.load(args.mission, tuple(args.overrides))
