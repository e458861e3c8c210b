"""Calibration study: which reading of the paper's open choices comes closest to its published table.

Why: the printed Eq. 6 (far-field attraction 210 > the three repulsions' 180) gives an untrained
(random) team ~29 % success where the paper reports ~1.5 %. This tool measures, for a grid of readings
the text allows, the cheap baselines first (random / pursuit / intercept, in-process, same seeded
episodes for every reading), scores them against the paper, and then trains the learner (the `aerosurv
train` CLI, one process per run, sequentially) on a few chosen candidates for all three conditions.

Run (the exact commands behind docs/calibration.md are listed there):
  .venv/bin/python tools/calibrate.py probe [--episodes 3000] [--seed 1] [--out runs/calibrate]
  .venv/bin/python tools/calibrate.py sweep [--episodes 3000]      # far-field magnitude, outside the text
  .venv/bin/python tools/calibrate.py learn --candidates printed,cont-esc [--episodes 20000] [--seed 1]
      [--conds 1,2,3] [--set learner.eta=...] [--tag=-eta300]
All write JSON into --out and print a markdown table.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

# The paper's numbers (Sec. 6.3), in %.
PAPER = {
    "random": 1.5,  # first block of cond 2 ~ untrained (uniform) searchers
    "intercept": 13.4,  # stand-in for the "optimal approaching strategy" of [8]
    "random_200": 8.2,  # first block of cond 3 (1000 episodes in the 200 km area, nearly untrained)
    "final": (5.4, 22.6, 32.2),
    "reached": (70.1, 43.1, 37.4),
}

# Probe grid: every combination of these readings (mission-field overrides on paper-cond2).
GRID: dict[str, list[tuple[str, tuple[str, ...]]]] = {
    "far": [("printed", ("ufv.far_field=printed",)), ("cont", ("ufv.far_field=continuous",))],
    "fail": [
        ("esc+t50", ("failures.escaped=true", "failures.t_max=50")),
        ("esc+t30", ("failures.escaped=true", "failures.t_max=30")),
        ("esc+t20", ("failures.escaped=true", "failures.t_max=20")),
        ("noesc+t50", ("failures.escaped=false", "failures.t_max=50")),
        ("noesc+t30", ("failures.escaped=false", "failures.t_max=30")),
        ("noesc+t20", ("failures.escaped=false", "failures.t_max=20")),
    ],
    "start": [
        (f"r{r}{h[0]}", (f"searchers.start_radius_km={r}", f"searchers.start_heading={h}"))
        for r in (0, 50, 100, 125, 150, 175) for h in ("outward", "inward")
        if not (r == 0 and h == "inward")
    ],
    "detect": [("point", ("detection.mode=point",)), ("swept", ("detection.mode=swept",))],
}

# Sensitivity sweep, outside what the text allows: the far-field attraction |F_a| (= b1 with the printed far
# field; with the snap onto the destination the near field inside dth1 = 30 km < one UFV step is never used).
SWEEP_FAR = (30, 33, 36, 39, 42, 45, 60, 90, 120, 150, 180, 210)
SWEEP_REST = {"fail": ("esc+t50", "noesc+t50"), "start": ("r100o", "r150i", "r150o"), "detect": ("point",)}

# Named candidates for the learner stage (overrides on top of each paper-condN preset).
CANDIDATES: dict[str, tuple[str, ...]] = {
    "printed": (),
    "cont-esc": ("ufv.far_field=continuous",),
    "cont-esc-r150i": ("ufv.far_field=continuous", "searchers.start_radius_km=150", "searchers.start_heading=inward"),
    "cont-noesc-r150i": ("ufv.far_field=continuous", "failures.escaped=false", "searchers.start_radius_km=150",
                         "searchers.start_heading=inward"),
}


def reading_overrides(parts: dict[str, str]) -> tuple[str, ...]:
    """The --set overrides of a grid reading given by its part labels."""
    out: list[str] = []
    for axis, label in parts.items():
        out += dict(GRID[axis])[label]
    return tuple(out)


def rates(mission: mission_mod.Mission, policy_name: str, episodes: int, seed: int,
          radius_km: float | None = None) -> dict[str, float]:
    """Outcome rates (%) of a baseline on `episodes` seeded episodes (same draw for every reading)."""
    eps = draw_episodes(rng(seed, "episodes"), episodes)
    res = evaluate(lambda: KinematicWorld(mission, radius_km), BASELINES[policy_name](mission),
                   Sentinel.for_mission(mission), eps, seed)
    r = res.rates()
    return {k.removesuffix("_rate"): round(100.0 * v, 2) for k, v in r.items()} | {
        "steps": round(float(res.steps.mean()), 2)}


def score(row: dict[str, Any]) -> float:
    """Distance to the paper: squared log-ratio of the three success-rate anchors (0 = exact).

    Log ratios because the anchors span an order of magnitude (1.5 % vs 13.4 %); +0.5 % keeps a 0 finite.
    """
    pairs = [(row["random"]["success"], PAPER["random"]), (row["intercept"]["success"], PAPER["intercept"]),
             (row["random_200"]["success"], PAPER["random_200"])]
    return round(sum(math.log((m + 0.5) / (p + 0.5)) ** 2 for m, p in pairs), 4)


def probe(args: argparse.Namespace) -> None:
    """Baselines over every reading of GRID; writes probe.json and prints the best rows."""
    base = mission_mod.load("paper-cond2")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    axes = list(GRID)
    started = time.perf_counter()
    for labels in itertools.product(*(tuple(lbl for lbl, _ in GRID[a]) for a in axes)):
        parts = dict(zip(axes, labels))
        overrides = reading_overrides(parts)
        m = mission_mod.load("paper-cond2", overrides)
        row: dict[str, Any] = {"reading": "/".join(labels), "overrides": list(overrides)}
        for name in ("random", "pursuit", "intercept"):
            row[name] = rates(m, name, args.episodes, args.seed)
        row["random_200"] = rates(m, "random", args.episodes, args.seed, radius_km=200.0)
        row["score"] = score(row)
        rows.append(row)
    rows.sort(key=lambda r: r["score"])
    printed = next(r for r in rows if r["overrides"] == list(reading_overrides(
        {"far": "printed", "fail": "esc+t50", "start": "r100o", "detect": "point"})))
    payload = {"command": " ".join(["tools/calibrate.py", *sys.argv[1:]]), "episodes": args.episodes,
               "seed": args.seed, "base": base.name, "paper": PAPER, "wall_s": round(time.perf_counter() - started, 1),
               "printed_default": printed, "rows": rows}
    (out / "probe.json").write_text(json.dumps(payload, indent=1), encoding="utf-8")
    print(probe_table([printed] + rows[: args.top]))


def sweep(args: argparse.Namespace) -> None:
    """Baselines against the far-field attraction magnitude (a sensitivity, not a reading); writes sweep.json."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for far in SWEEP_FAR:
        for labels in itertools.product(*SWEEP_REST.values()):
            parts = dict(zip(SWEEP_REST, labels))
            overrides = ("ufv.far_field=printed", f"ufv.b1={far}", *reading_overrides(parts))
            m = mission_mod.load("paper-cond2", overrides)
            row: dict[str, Any] = {"reading": f"Fa={far}/" + "/".join(labels), "overrides": list(overrides)}
            for name in ("random", "pursuit", "intercept"):
                row[name] = rates(m, name, args.episodes, args.seed)
            row["random_200"] = rates(m, "random", args.episodes, args.seed, radius_km=200.0)
            row["score"] = score(row)
            rows.append(row)
    payload = {"command": " ".join(["tools/calibrate.py", *sys.argv[1:]]), "episodes": args.episodes,
               "seed": args.seed, "paper": PAPER, "rows": rows}
    (out / "sweep.json").write_text(json.dumps(payload, indent=1), encoding="utf-8")
    print(probe_table(rows))


def probe_table(rows: list[dict[str, Any]]) -> str:
    """Markdown table of probe rows: success (and reached for random) in %, with the score."""
    head = ("| reading (far/fail/start/detect) | random succ | random reached | random esc | random timeout "
            "| pursuit succ | intercept succ | random succ @200 km | score |\n|" + "---|" * 9)
    lines = [head]
    for r in rows:
        rd = r["random"]
        lines.append(f"| {r['reading']} | {rd['success']:.2f} | {rd['reached']:.2f} | {rd['escaped']:.2f} | "
                     f"{rd['timeout']:.2f} | {r['pursuit']['success']:.2f} | {r['intercept']['success']:.2f} | "
                     f"{r['random_200']['success']:.2f} | {r['score']:.3f} |")
    return "\n".join(lines)


def train_one(cond: int, overrides: tuple[str, ...], episodes: int, seed: int, run_dir: Path) -> dict[str, Any]:
    """One `aerosurv train` run (CLI subprocess); first-block and final-block rates from its metrics.csv."""
    aerosurv = Path(sys.executable).with_name("aerosurv")
    cmd = [str(aerosurv), "train", f"paper-cond{cond}", "--episodes", str(episodes), "--seed", str(seed),
           "--json", "--quiet", "--out", str(run_dir)]
    for o in overrides:
        cmd += ["--set", o]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    with open(run_dir / "metrics.csv", encoding="utf-8") as fh:
        metrics = list(csv.DictReader(fh))
    first, last = metrics[0], metrics[-1]
    pct = lambda row, k: round(100.0 * float(row[k]), 1)  # noqa: E731
    return {"cond": cond, "command": " ".join(["aerosurv", *cmd[1:]]), "wall_s": round(time.perf_counter() - t0, 1),
            "first_success": pct(first, "success_rate"), "final_success": pct(last, "success_rate"),
            "final_reached": pct(last, "reached_rate"), "final_escaped": pct(last, "escaped_rate"),
            "final_timeout": pct(last, "timeout_rate"), "first_reached": pct(first, "reached_rate"),
            "blocks": [pct(r, "success_rate") for r in metrics]}


def learn(args: argparse.Namespace) -> None:
    """The learner on each named candidate, conditions 1-3; writes learn-<candidate>.json."""
    out = Path(args.out)
    for cand in args.candidates.split(","):
        overrides = CANDIDATES[cand] + tuple(args.set)
        rows = []
        for cond in (int(c) for c in args.conds.split(",")):
            run_dir = out / "learn" / f"{cand}{args.tag}-c{cond}-s{args.seed}-e{args.episodes}"
            if run_dir.exists():
                import shutil

                shutil.rmtree(run_dir)
            rows.append(train_one(cond, overrides, args.episodes, args.seed, run_dir))
            print(json.dumps(rows[-1]), flush=True)
        payload = {"candidate": cand, "overrides": list(overrides), "seed": args.seed, "rows": rows}
        (out / f"learn-{cand}{args.tag}-s{args.seed}.json").write_text(json.dumps(payload, indent=1), encoding="utf-8")
        print(learn_table(cand + args.tag, rows))


def learn_table(cand: str, rows: list[dict[str, Any]]) -> str:
    """Markdown rows: first block / final block success and final reached per condition."""
    cells = " | ".join(f"{r['first_success']:.1f} / {r['final_success']:.1f} / {r['final_reached']:.1f}" for r in rows)
    return f"| {cand} | {cells} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("probe", help="baselines over the grid of readings")
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--top", type=int, default=15)
    p.add_argument("--out", default="runs/calibrate")
    p.set_defaults(func=probe)
    w = sub.add_parser("sweep", help="baselines against the far-field attraction (sensitivity)")
    w.add_argument("--episodes", type=int, default=3000)
    w.add_argument("--seed", type=int, default=1)
    w.add_argument("--out", default="runs/calibrate")
    w.set_defaults(func=sweep)
    q = sub.add_parser("learn", help="the learner on named candidates, conditions 1-3")
    q.add_argument("--candidates", default="printed")
    q.add_argument("--episodes", type=int, default=20000)
    q.add_argument("--seed", type=int, default=1)
    q.add_argument("--set", action="append", default=[], help="extra override for every run (repeatable)")
    q.add_argument("--conds", default="1,2,3", help="conditions to train (comma list)")
    q.add_argument("--tag", default="", help="suffix of the run folders and JSON (e.g. an eta variant)")
    q.add_argument("--out", default="runs/calibrate")
    q.set_defaults(func=learn)
    args = ap.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
