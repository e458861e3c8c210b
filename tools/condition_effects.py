"""What each operating condition does to a policy on the kinematic world: success against calm air, paired.

Why: issue 17 asks that searcher_pd below 1, command loss, latency and attrition each lower intercept's
success by more than the 95 % interval; the same seeded episodes are flown in calm air and with one
condition set at a time, so the difference is paired (its interval is the normal one of the per-episode
differences) and each rate has its Wilson interval.

Run: .venv/bin/python tools/condition_effects.py flight-cond2 --policy intercept --episodes 3000 --seed 1
     [--condition NAME=KEY=VALUE[,KEY=VALUE] ...]   (default: the `all` scenario's settings one by one)
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from compare_backends import paired_difference, wilson

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.errors import run_tool
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes, Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

DEFAULT = ("wind=weather.wind_speed_ms=15,weather.wind_from=random", "searcher_pd=sensing.searcher_pd=0.8",
           "command_loss=comms.command_loss=0.1", "latency=sensing.radar_latency_steps=1",
           "attrition=attrition.rate_per_h=0.2")


def success(source: str, overrides: tuple[str, ...], policy: str, episodes: Episodes, seed: int) -> np.ndarray:
    m = mission_mod.load(source, overrides)
    res = evaluate(lambda: KinematicWorld(m), make_policy(policy, m), Sentinel.for_mission(m), episodes, seed)
    return res.outcomes == Outcome.SUCCESS


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mission")
    ap.add_argument("--policy", default="intercept")
    ap.add_argument("--episodes", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--condition", action="append", default=None, help="NAME=KEY=VALUE[,KEY=VALUE]")
    args = ap.parse_args(argv)
    episodes = draw_episodes(rng(args.seed, "episodes"), args.episodes, args.seed)
    calm = success(args.mission, (), args.policy, episodes, args.seed)
    rows = {"calm": {"success": (calm.mean(), *wilson(int(calm.sum()), len(calm)))}}
    for spec in args.condition or DEFAULT:
        name, _, sets = spec.partition("=")
        hit = success(args.mission, tuple(sets.split(",")), args.policy, episodes, args.seed)
        rows[name] = {"set": sets, "success": (hit.mean(), *wilson(int(hit.sum()), len(hit))),
                      "minus_calm": paired_difference(hit, calm)}
    print("| condition | success [95 %] | minus calm, paired [95 %] |\n|---|---|---|")
    for name, r in rows.items():
        s = r["success"]
        d = r.get("minus_calm")
        diff = f"{100 * d[0]:+.1f} [{100 * d[1]:+.1f}, {100 * d[2]:+.1f}]" if d else "-"
        print(f"| {name} {r.get('set', '')} | {100 * s[0]:.1f} % [{100 * s[1]:.1f}, {100 * s[2]:.1f}] | {diff} |")
    print(json.dumps(rows, default=float))
    return 0


if __name__ == "__main__":
    run_tool("condition_effects", main)
