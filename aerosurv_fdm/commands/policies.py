"""`aerosurv policies [NAME] [--json]`: the shipped pretrained teams, each with what trained it and how it plays.

Why: a user picks a team by what it was trained on and what it measured, and reproduces either from the
card's commands; `--policy pretrained:NAME` then plays it in any command. With NAME: that team's whole card.
"""

from __future__ import annotations

import argparse
from typing import Any

import yaml

from aerosurv_fdm import api
from aerosurv_fdm.commands import common


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("policies", help="list the shipped pretrained teams (--policy pretrained:NAME) and their cards")
    p.add_argument("name", nargs="?", default=None, help="show this team's whole model card")
    common.add_output_options(p)
    p.set_defaults(func=main)


def table(rows: list[dict[str, Any]]) -> str:
    """The rows as aligned text: name, mission, success [95 %], the other rates, training, commit, command."""
    if not rows:
        return "no pretrained teams are shipped"
    heads = ("policy", "mission", "success [95 %]", "reached", "escaped", "timeout", "eval", "trained", "commit",
             "training command")
    cells = [(r["policy"], r["mission"],
              f"{100 * r['success_rate']:.2f} [{100 * r['success_wilson95'][0]:.1f}, "
              f"{100 * r['success_wilson95'][1]:.1f}]",
              *(f"{100 * r[k]:.2f}" for k in ("reached_rate", "escaped_rate", "timeout_rate")),
              f"{r['eval_episodes']} eps, seed {r['eval_seed']}",
              f"{r['training_episodes']:,} eps, {r['training_wall_s'] / 60:.1f} min wall / "
              f"{r['training_cpu_s'] / 60:.1f} min CPU", r["commit"][:10], r["command"])
             for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(heads)]
    lines = ["  ".join(f"{c:<{w}}" for c, w in zip(line, widths)).rstrip() for line in [heads, *cells]]
    return "\n".join([*lines, "", "rates in % (kinematic, greedy); 2 cores shared with other jobs; "
                      "`aerosurv policies NAME` shows a team's whole card"])


def main(args: argparse.Namespace) -> int:
    if args.name:
        card = api.pretrained_card(args.name)
        common.emit(args, card, yaml.safe_dump(card, sort_keys=False, width=200).rstrip())
        return 0
    rows = api.pretrained_teams()
    common.emit(args, {"policies": rows}, table(rows))
    return 0
