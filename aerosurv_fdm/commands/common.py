"""What every episode-running command shares: --seed/--episodes/--json/--quiet/--set and output."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mission import Mission

RUNS_DIR = Path("runs")


def add_mission_argument(p: argparse.ArgumentParser, optional: bool = False) -> None:
    p.add_argument("mission", nargs="?" if optional else None, default=None,
                   help="mission YAML file or preset name (default: missions/quickstart.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a mission field, e.g. --set ufv.far_field=continuous (repeatable)")


def add_episode_options(p: argparse.ArgumentParser, episodes: int | None) -> None:
    """The options of every command that runs episodes."""
    p.add_argument("--seed", type=int, default=None, help="root seed (default: the mission's seed)")
    default = f"default {episodes}" if episodes is not None else "default: the mission's plan"
    p.add_argument("--episodes", type=int, default=episodes, help=f"episodes to run ({default})")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last stdout line")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def load_mission(args: argparse.Namespace) -> Mission:
    return mission_mod.load(args.mission, tuple(args.overrides))


def seed_of(args: argparse.Namespace, mission: Mission) -> int:
    return mission.seed if args.seed is None else args.seed


def emit(args: argparse.Namespace, result: dict[str, Any], text: str) -> None:
    """Human text, or (with --json) the text on stderr and one JSON object as the last stdout line."""
    if getattr(args, "json", False):
        if text and not args.quiet:
            print(text, file=sys.stderr)
        print(json.dumps(result, sort_keys=False))
    else:
        print(text)


def rates_table(rows: dict[str, dict[str, Any]]) -> str:
    """A readable table of outcome rates, one row per policy or backend."""
    cols = ("success_rate", "reached_rate", "escaped_rate", "timeout_rate", "mean_steps", "episodes_per_s")
    head = f"{'':<12}" + "".join(f"{c.replace('_rate', ''):>15}" for c in cols)
    lines = [head]
    for name, r in rows.items():
        cells = "".join(
            f"{100 * r[c]:>14.2f}%" if c.endswith("_rate") else f"{r[c]:>15,.1f}" for c in cols
        )
        lines.append(f"{name:<12}{cells}")
    return "\n".join(lines)
