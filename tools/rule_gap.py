"""How much of a sim-to-sim gap the detection rule makes: a compare_backends record's JSBSim outcomes against
the kinematic world under each `detection.rule`, on the same episodes.

Why: a policy trained and scored on the paper's rule is credited with detections an aircraft cannot make in
time. The record already holds the JSBSim outcomes of its episodes (flown with the mission's rule); this
replays the same episodes and policy on the kinematic world under both rules (instant and arc turns) and
prints the paired JSBSim - kinematic success difference for each, without flying JSBSim again.

Run: .venv/bin/python tools/rule_gap.py runs/study/flight-cond2-pursuit-instant.json [more records...]
"""

from __future__ import annotations

import argparse
import json
import sys
from functools import partial
from pathlib import Path

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.errors import AerosurvError, run_tool
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_backends import paired_difference  # noqa: E402  (the same interval as the comparison itself)


def gaps(record: dict) -> list[dict]:
    base = mission_mod.load(record.get("source", record["mission"]), tuple(record["overrides"]))
    policy = make_policy(record["policy"], base, greedy=record.get("greedy", False))
    episodes = draw_episodes(rng(record["seed"], "episodes"), record["episodes"])
    jsb = np.asarray(record["outcomes"]["jsbsim"])
    ok = jsb >= 0  # flight errors (-1) are left out, as in the comparison
    rows = []
    for rule in ("simultaneous", "paper"):
        for turn in ("instant", "arc"):
            m = mission_mod.loads(mission_mod.dumps(base), overrides=(f"detection.rule={rule}",
                                                                      f"searchers.turn={turn}"))
            kin = evaluate(partial(KinematicWorld, m), policy, Sentinel.for_mission(m), episodes,
                           record["seed"]).outcomes
            d = paired_difference(jsb[ok] == Outcome.SUCCESS, kin[ok] == Outcome.SUCCESS)
            rows.append({"rule": rule, "turn": turn, "kinematic_success": float(np.mean(kin == Outcome.SUCCESS)),
                         "jsbsim_success": float(np.mean(jsb == Outcome.SUCCESS)),
                         "diff_points": [round(100 * x, 2) for x in d],
                         "same_outcome": float(np.mean(kin[ok] == jsb[ok]))})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("records", nargs="+", type=Path, help="JSON files written by compare_backends.py")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    out = {}
    for path in args.records:
        try:
            record = json.loads(path.read_text())
        except ValueError as exc:
            raise AerosurvError(f"{path}: not a compare_backends record ({exc})") from None
        out[str(path)] = rows = gaps(record)
        if not args.json:
            print(f"\n{record['mission']} {' '.join(record['overrides'])} policy {record['policy']} "
                  f"({record['episodes']} episodes, seed {record['seed']}); JSBSim flown with the mission's rule")
            print("| kinematic rule | turns | kinematic success | JSBSim success | JSBSim - kinematic (points) | "
                  "same outcome |")
            print("|---|---|---|---|---|---|")
            for r in rows:
                lo, hi = r["diff_points"][1:]
                print(f"| {r['rule']} | {r['turn']} | {100 * r['kinematic_success']:.1f} % | "
                      f"{100 * r['jsbsim_success']:.1f} % | {r['diff_points'][0]:+.1f} [{lo:+.1f}, {hi:+.1f}] | "
                      f"{100 * r['same_outcome']:.1f} % |")
    if args.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    run_tool("rule_gap", main)
