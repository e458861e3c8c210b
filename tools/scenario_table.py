"""The figures of docs/scenarios.md: each policy's success on each scenario preset, and the same in JSBSim.

Why: a degradation is only understood by what it costs each kind of team, measured on the same
episodes. Per preset (calm = flight-cond2, then every preset of missions/scenarios/) it evaluates
random, pursuit, intercept, a PSw/EV run folder and two MAPPO run folders (trained in calm air and
across the presets) over SEEDS x EPISODES kinematic episodes, pooled, with 95 % Wilson intervals;
trained policies play greedy (docs/mappo.md's convention). With --jsbsim it also flies intercept and
the MAPPO teams over the first JSBSIM_EPISODES episodes of the first seed on windy and gusty, beside the
kinematic figure on the same episodes and the share of episodes with the same outcome.

Run (figures quoted in docs/scenarios.md):
  .venv/bin/python tools/scenario_table.py --psev runs/flight-cond2__s1 --mappo-calm runs/mappo-calm \\
      --mappo-all runs/all-weather --seeds 1001,1002,1003 --episodes 1000 --jsbsim --workers 2 \\
      --out docs/figures/scenarios.json
A run-folder option left out leaves its column out. It prints the markdown table; --out writes the JSON record
of every rate and interval, and the table beside it (the same name, ending .md).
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

from compare_backends import wilson  # noqa: E402  (tools/compare_backends.py beside this file)

from aerosurv_fdm import api, scenario_rules  # noqa: E402
from aerosurv_fdm.errors import run_tool  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

PRESETS = ("calm", "windy", "gusty", "storm", "noisy-radar", "late-radar", "lossy-link", "attrition", "all")
BASELINES = ("random", "pursuit", "intercept")
JSBSIM_PRESETS = ("windy", "gusty")


def mission_of(preset: str, spec: str = "intercept", sets: tuple[str, ...] = ()) -> api.Mission:
    """Calm is the base mission itself; every other preset is its scenario file. A run folder's team reads
    the observation it was trained with (a `state.observation: rich` team sees the same world richer)."""
    run_mission = Path(spec) / "mission.yaml"
    if run_mission.is_file():
        sets = (f"state.observation={api.load_mission(str(run_mission)).state.observation}", *sets)
    return api.load_mission("flight-cond2" if preset == scenario_rules.CALM else f"scenarios/{preset}", list(sets))


def outcomes(mission: api.Mission, spec: str, seed: int, episodes: int, backend: str = "kinematic",
             workers: int = 1) -> np.ndarray:
    """Outcome per episode of one seeded evaluation (trained policies greedy)."""
    greedy = spec not in BASELINES
    result = api.evaluate_policy(mission, spec, episodes=episodes, seed=seed, backend=backend, greedy=greedy,
                                 workers=workers)
    return np.asarray(result.outcomes)


def rate(success: np.ndarray) -> dict[str, float]:
    """Success in % with its 95 % Wilson interval (the episodes pooled)."""
    k, n = int(success.sum()), len(success)
    lo, hi = wilson(k, n)
    return {"rate": 100 * k / n, "lo": 100 * lo, "hi": 100 * hi, "episodes": n}


def cell(r: dict[str, float] | None) -> str:
    return "-" if r is None else f"{r['rate']:.2f} ({r['lo']:.2f}-{r['hi']:.2f})"


def kinematic_table(policies: dict[str, str], presets: list[str], seeds: list[int], episodes: int) -> dict:
    table: dict[str, dict[str, dict]] = {}
    for preset in presets:
        table[preset] = {}
        for label, spec in policies.items():
            pooled = np.concatenate([outcomes(mission_of(preset, spec), spec, s, episodes) for s in seeds])
            table[preset][label] = rate(pooled == Outcome.SUCCESS)
            print(f"{preset} {label}: {cell(table[preset][label])}", file=sys.stderr, flush=True)
    return table


def jsbsim_table(policies: dict[str, str], seed: int, episodes: int, workers: int) -> list[dict]:
    rows = []
    for preset in JSBSIM_PRESETS:
        for label, spec in policies.items():
            mission = mission_of(preset, spec)
            kin = outcomes(mission, spec, seed, episodes)
            jsb = outcomes(mission, spec, seed, episodes, "jsbsim", workers)
            rows.append({"preset": preset, "policy": label, "kinematic": rate(kin == Outcome.SUCCESS),
                         "jsbsim": rate(jsb == Outcome.SUCCESS), "same_outcome": 100 * float(np.mean(kin == jsb)),
                         "flight_errors": int(np.sum(jsb == Outcome.FLIGHT_ERROR))})
            print(f"jsbsim {preset} {label}: {cell(rows[-1]['jsbsim'])}", file=sys.stderr, flush=True)
    return rows


def criteria(table: dict) -> list[str]:
    """Issue 17's bar for the all-weather team against the calm-trained one (point estimates)."""
    if not all("MAPPO calm" in row and "MAPPO all-weather" in row for row in table.values()):
        return []
    calm = {p: row["MAPPO calm"]["rate"] for p, row in table.items()}
    every = {p: row["MAPPO all-weather"]["rate"] for p, row in table.items()}
    below = [p for p in table if every[p] < calm[p]]
    worst_calm, worst_all = min(calm, key=calm.get), min(every, key=every.get)
    verdict = "met" if not below else "not met on " + ", ".join(below)
    lines = [f"- all-weather >= calm-trained on every preset: {verdict}",
             f"- worst preset: all-weather {every[worst_all]:.2f} ({worst_all}) vs calm-trained {calm[worst_calm]:.2f} "
             f"({worst_calm}): {every[worst_all] - calm[worst_calm]:+.2f} points (bar: +5)"]
    if scenario_rules.CALM in table:
        loss = calm[scenario_rules.CALM] - every[scenario_rules.CALM]
        lines.append(f"- calm air: all-weather loses {loss:.2f} points (bar: at most 2)")
    return lines


def markdown(table: dict, jsb: list[dict], command: str) -> str:
    labels = list(next(iter(table.values())))
    lines = [f"Command: `{command}`", "", "| preset | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    lines += [f"| `{p}` | " + " | ".join(cell(row.get(lab)) for lab in labels) + " |" for p, row in table.items()]
    lines += ["", *criteria(table)]
    if jsb:
        lines += ["", "| preset | policy | kinematic | JSBSim | same outcome | flight errors |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| `{r['preset']}` | {r['policy']} | {cell(r['kinematic'])} | {cell(r['jsbsim'])} | "
                  f"{r['same_outcome']:.1f} % | {r['flight_errors']} |" for r in jsb]
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--psev", help="PSw/EV run folder (trained on flight-cond2)")
    p.add_argument("--mappo-calm", help="MAPPO run folder trained in calm air (flight-cond2)")
    p.add_argument("--mappo-all", help="MAPPO run folder trained across the presets (all-weather-training)")
    p.add_argument("--presets", default=",".join(PRESETS), help="comma-separated presets (calm = flight-cond2)")
    p.add_argument("--seeds", default="1001,1002,1003", help="comma-separated evaluation root seeds")
    p.add_argument("--episodes", type=int, default=1000, help="kinematic episodes per seed")
    p.add_argument("--jsbsim", action="store_true",
                   help="also fly intercept and the all-weather MAPPO team on windy and gusty in JSBSim")
    p.add_argument("--jsbsim-episodes", type=int, default=200)
    p.add_argument("--workers", type=int, default=1, help="Ray workers for the JSBSim flights")
    p.add_argument("--out", type=Path, help="write the JSON record here (and the markdown table beside it)")
    args = p.parse_args()
    trained = {"PSw/EV": args.psev, "MAPPO calm": args.mappo_calm, "MAPPO all-weather": args.mappo_all}
    policies = {**{b: b for b in BASELINES}, **{k: v for k, v in trained.items() if v}}
    seeds = [int(s) for s in args.seeds.split(",")]
    presets = args.presets.split(",")
    unknown = [x for x in presets if x not in scenario_rules.known()]
    if unknown:
        p.error(f"unknown preset {unknown[0]!r}; known: {', '.join(scenario_rules.known())}")
    table = kinematic_table(policies, presets, seeds, args.episodes)
    jsb = []
    if args.jsbsim:
        flown = {k: v for k, v in policies.items() if k in ("intercept", "MAPPO all-weather")}
        jsb = jsbsim_table(flown, seeds[0], args.jsbsim_episodes, args.workers)
    text = markdown(table, jsb, f".venv/bin/python tools/scenario_table.py {' '.join(sys.argv[1:])}")
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        record = {"seeds": seeds, "episodes": args.episodes, "policies": policies, "kinematic": table, "jsbsim": jsb}
        args.out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
        args.out.with_suffix(".md").write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    run_tool("scenario_table", main)
