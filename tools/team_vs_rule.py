"""Does the learned team earn its place? MAPPO from a mission's own settings against the strongest rule.

Why a tool: the claim "the team beats encircle by 5 points" is only as good as the seeds behind it. For
each training seed s it trains `aerosurv train MISSION --learner mappo --seed s` (the mission's own
`mappo:` settings; a finished run folder is reused), then evaluates the team (greedy) and each rule on
the same EPISODES held-out episodes of seed s + 2^32 (the bench's seeds, which training never draws).
It prints per seed and pooled success with 95 % Wilson intervals, the gap and the training times.

Run (figures quoted in docs/mappo.md):
  .venv/bin/python tools/team_vs_rule.py quickstart paper-calibrated-cond2 flight-cond2 --seeds 1,2,3 \\
      --episodes 3000 --out docs/figures/team_vs_rule.json
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from rates import markdown, rate, shown  # noqa: E402  (tools/rates.py beside this file)

from aerosurv_fdm import api  # noqa: E402
from aerosurv_fdm import seeds as root_seeds  # noqa: E402
from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402


def trained_team(mission: api.Mission, seed: int, runs: Path) -> tuple[Path, dict[str, float]]:
    """The run folder of seed `seed` (trained now unless finished before) and its training times."""
    mission = api.with_seed(mission, seed)
    run_dir = runs / f"{mission.name}__mappo__s{seed}"
    card = run_dir / "training_time.json"
    if not card.is_file():
        summary = api.train(mission, run_dir, resume=True).summary
        card.write_text(json.dumps({"wall_s": summary.wall_s, "cpu_s": summary.cpu_s,
                                    "episodes": summary.episodes}))
    return run_dir, json.loads(card.read_text())


def successes(mission: api.Mission, policy: str, seed: int, episodes: int, greedy: bool) -> np.ndarray:
    result = api.evaluate_policy(mission, policy, episodes=episodes, seed=seed, greedy=greedy)
    return np.asarray(result.outcomes) == int(Outcome.SUCCESS)


def compare(name: str, seeds: list[int], episodes: int, rules: list[str], runs: Path) -> dict:
    """Per seed and pooled rates of the team and each rule on the same held-out episodes."""
    mission = api.load_mission(name, ["training.learner=mappo"])
    rows, pooled = [], {"team": [], **{r: [] for r in rules}}
    for seed in seeds:
        run_dir, times = trained_team(mission, seed, runs)
        eval_seed = root_seeds.held_out(seed)
        row = {"seed": seed, "eval_seed": eval_seed, "run": str(run_dir.relative_to(runs.parent)), **times}
        for who, spec, greedy in [("team", str(run_dir), True)] + [(r, r, False) for r in rules]:
            hits = successes(mission, spec, eval_seed, episodes, greedy)
            pooled[who].append(hits)
            row[who] = rate(hits)
        rows.append(row)
    total = {who: rate(np.concatenate(h)) for who, h in pooled.items()}
    best = max(rules, key=lambda r: total[r]["rate"])
    return {"mission": name, "episodes_per_seed": episodes, "seeds": rows, "pooled": total, "strongest_rule": best,
            "gap_points": round(total["team"]["rate"] - total[best]["rate"], 2),
            "intervals_apart": total["team"]["lo"] > total[best]["hi"]}


def table(results: list[dict], rules: list[str]) -> str:
    head = ["mission", "MAPPO (mission's settings)", *(f"`{r}`" for r in rules), "gap", "training per seed (CPU s)"]
    return markdown(head, [[f"`{res['mission']}`", shown(res["pooled"]["team"]),
                            *(shown(res["pooled"][r]) for r in rules), f"{res['gap_points']:+.2f}",
                            ", ".join(f"{row['cpu_s']:.0f}" for row in res["seeds"])] for res in results])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("missions", nargs="+")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--episodes", type=int, default=3000)
    ap.add_argument("--rules", default="encircle,intercept")
    ap.add_argument("--runs", type=Path, default=ROOT / "runs" / "team-vs-rule")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    seeds, rules = [int(s) for s in args.seeds.split(",")], args.rules.split(",")
    args.runs.mkdir(parents=True, exist_ok=True)
    results = [compare(m, seeds, args.episodes, rules, args.runs.resolve()) for m in args.missions]
    print(table(results, rules))
    if args.out:
        args.out.write_text(json.dumps(results, indent=1) + "\n")
        args.out.with_suffix(".md").write_text(table(results, rules) + "\n")


if __name__ == "__main__":
    run_tool("team_vs_rule", main)
