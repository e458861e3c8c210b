"""What a trained MAPPO team does: other team sizes, agreement with intercept, trajectory pictures.

    # a policy trained with 3 searchers, evaluated with 2..5 beside intercept (and one trained with 5)
    .venv/bin/python tools/mappo_behaviour.py teams paper-cond2 RUN_DIR [--also RUN_DIR_5] [--sizes 2 3 4 5]
    # how often its greedy action is intercept's action, per decision, and how often the outcomes agree
    .venv/bin/python tools/mappo_behaviour.py agreement paper-cond2 RUN_DIR
    # how the team stands when it detects the UFV, beside intercept
    .venv/bin/python tools/mappo_behaviour.py formation paper-calibrated-cond2 RUN_DIR
    # Fig. 8-style pictures: the team and intercept on the same episodes
    .venv/bin/python tools/mappo_behaviour.py pictures paper-cond2 RUN_DIR --out docs/figures --count 3

All evaluations are greedy, on the episodes of root seed --eval-seed (default 1001, the benchmark's),
--eval-episodes of them (default 20 000).
"""

from __future__ import annotations

import argparse
import json
import sys
from functools import partial
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from reachability import share  # noqa: E402  (tools/reachability.py beside this file)

from aerosurv_fdm import mission as mission_mod  # noqa: E402
from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.evaluate import evaluate  # noqa: E402
from aerosurv_fdm.mission import Mission  # noqa: E402
from aerosurv_fdm.policies import Policy  # noqa: E402
from aerosurv_fdm.policies.resolve import make_policy  # noqa: E402
from aerosurv_fdm.results import Evaluation  # noqa: E402
from aerosurv_fdm.sentinel import Sentinel  # noqa: E402
from aerosurv_fdm.world.backends import make_world  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402
from aerosurv_fdm.world.episodes import draw_episodes, rng  # noqa: E402


def run(mission: Mission, policy: Policy, episodes: int, seed: int, record: int = 0) -> Evaluation:
    return evaluate(partial(make_world, mission), policy, Sentinel.for_mission(mission),
                    draw_episodes(rng(seed, "episodes"), episodes), seed, record=record)


def rate(result: Evaluation) -> float:
    return round(100.0 * result.rates()["success_rate"], 2)


class Agreement:
    """Plays `policy`, and counts the running searchers' decisions where `reference` would have chosen the same."""

    def __init__(self, policy: Policy, reference: Policy) -> None:
        self.policy, self.reference = policy, reference
        self.same = self.total = 0

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        a = self.policy.act(states, uniforms)
        live = states.any(axis=2)  # the sentinel gives zeros for episodes that have ended
        self.same += int(((a == self.reference.act(states, uniforms)) & live).sum())
        self.total += int(live.sum())
        return a


def teams(args: argparse.Namespace) -> dict:
    rows = []
    for n in args.sizes:
        mission = mission_mod.load(args.mission, (f"searchers.count={n}",))
        row = {"searchers": n, "reachability": round(100 * share(mission, args.eval_episodes, args.eval_seed), 2),
               "intercept": rate(run(mission, make_policy("intercept", mission), args.eval_episodes, args.eval_seed))}
        for label, folder in (("trained_3", args.run), *((("trained_other", args.also),) if args.also else ())):
            row[label] = rate(run(mission, make_policy(folder, mission, greedy=True), args.eval_episodes,
                                  args.eval_seed))
        rows.append(row)
        print(json.dumps(row), file=sys.stderr)
    lines = ["| searchers | reachability | intercept | MAPPO trained with 3 | minus intercept |"
             + (" MAPPO trained with --also |" if args.also else ""),
             "|---|---|---|---|---|" + ("---|" if args.also else "")]
    for r in rows:
        other = f" {r['trained_other']:.2f} |" if args.also else ""
        lines.append(f"| {r['searchers']} | {r['reachability']:.2f} | {r['intercept']:.2f} | {r['trained_3']:.2f} | "
                     f"{r['trained_3'] - r['intercept']:+.2f} |{other}")
    print("\n".join(lines))
    return {"rows": rows}


def agreement(args: argparse.Namespace) -> dict:
    mission = mission_mod.load(args.mission)
    both = Agreement(make_policy(args.run, mission, greedy=True), make_policy("intercept", mission))
    team = run(mission, both, args.eval_episodes, args.eval_seed)
    alone = run(mission, make_policy("intercept", mission), args.eval_episodes, args.eval_seed)
    same_outcome = float(np.mean(team.outcomes == alone.outcomes))
    result = {"decisions": both.total, "same_action": round(100 * both.same / both.total, 2),
              "same_outcome": round(100 * same_outcome, 2), "mappo": rate(team), "intercept": rate(alone),
              "mappo_only": int(np.sum((team.outcomes == Outcome.SUCCESS) & (alone.outcomes != Outcome.SUCCESS))),
              "intercept_only": int(np.sum((team.outcomes != Outcome.SUCCESS) & (alone.outcomes == Outcome.SUCCESS)))}
    print(json.dumps(result))
    return result


def formation(args: argparse.Namespace) -> dict:
    """How the team stands when it detects the UFV, beside intercept: the first 2000 evaluation episodes.

    Closest searcher-UFV distance after two steps (holding back or rushing in); at a detection, how many
    searchers are within 100 km of the UFV and the angle they cover around it (360 deg minus the widest
    gap between their bearings from the UFV: near 0 = all on one side, above 180 = around it).
    """
    mission = mission_mod.load(args.mission)
    out = {}
    for label, spec in (("mappo", args.run), ("intercept", "intercept")):
        result = run(mission, make_policy(spec, mission, greedy=True), 2000, args.eval_seed, record=2000)
        early, near, cover = [], [], []
        for tr, outcome in zip(result.trajectories, result.outcomes):
            d = np.linalg.norm(tr.searcher_xy - tr.ufv_xy[:, None], axis=2)  # (steps + 1, n)
            early.append(d[min(2, len(d) - 1)].min())
            if outcome == Outcome.SUCCESS:
                near.append(int((d[-1] <= 100.0).sum()))
                rel = tr.searcher_xy[-1] - tr.ufv_xy[-1]
                bearings = np.sort(np.arctan2(rel[:, 1], rel[:, 0]))
                cover.append(2 * np.pi - np.diff(np.r_[bearings, bearings[0] + 2 * np.pi]).max())
        out[label] = {"success": rate(result), "closest_km_after_2_steps": round(float(np.mean(early)), 1),
                      "within_100_km_at_detection": round(float(np.mean(near)), 2),
                      "cover_deg_at_detection": round(float(np.degrees(np.mean(cover))), 1)}
    print(json.dumps(out))
    return out


def pictures(args: argparse.Namespace) -> dict:
    """The first episodes the team wins and intercept loses, then the first both win, side by side."""
    from aerosurv_fdm.plots import side_by_side

    mission = mission_mod.load(args.mission)
    k = 400
    team = run(mission, make_policy(args.run, mission, greedy=True), k, args.eval_seed, record=k)
    alone = run(mission, make_policy("intercept", mission), k, args.eval_seed, record=k)
    won = team.outcomes == Outcome.SUCCESS
    picks = [*np.flatnonzero(won & (alone.outcomes != Outcome.SUCCESS))[: args.count - 1],
             *np.flatnonzero(won & (alone.outcomes == Outcome.SUCCESS) & (team.steps != alone.steps))[:1]]
    paths = []
    for e in picks:
        path = Path(args.out) / f"mappo-fig8-{mission.name}-episode{e}.png"
        side_by_side([("MAPPO team", team.trajectories[e]), ("intercept", alone.trajectories[e])],
                     mission.detection.radius_km, path)
        paths.append(str(path))
    print(json.dumps({"episodes": [int(e) for e in picks], "pictures": paths}))
    return {"pictures": paths}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=("teams", "agreement", "formation", "pictures"))
    p.add_argument("mission")
    p.add_argument("run", help="MAPPO run folder")
    p.add_argument("--also", default=None, help="teams: a second run folder (e.g. trained with 5 searchers)")
    p.add_argument("--sizes", type=int, nargs="+", default=[2, 3, 4, 5])
    p.add_argument("--eval-episodes", type=int, default=20000)
    p.add_argument("--eval-seed", type=int, default=1001)
    p.add_argument("--out", default="runs/mappo-behaviour", help="pictures: folder")
    p.add_argument("--count", type=int, default=3, help="pictures: how many episodes")
    args = p.parse_args()
    {"teams": teams, "agreement": agreement, "formation": formation, "pictures": pictures}[args.what](args)


if __name__ == "__main__":
    run_tool("mappo_behaviour", main)
