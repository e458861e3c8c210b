"""Sim-to-sim: the same seeded episodes and policy on the kinematic model and in JSBSim.

Why: the policy is trained on straight 0.1 h legs with instant turns; this measures what that
costs once real aircraft fly it. For each backend: success / reached / escaped / timeout with
Wilson 95 % intervals, and the paired JSBSim - kinematic difference (same episodes, so a paired
interval) with its 95 % interval. Along the JSBSim flights it also re-anchors a kinematic
searcher at every decision (JSBSim position, commanded heading, the same action) and reports
how far the JSBSim endpoint lands from the kinematic one, per action, for the instant-turn
model and for the arc turn model (searchers.turn=arc).

Run (numbers quoted in docs/sim-to-sim.md):
  .venv/bin/python tools/compare_backends.py paper-cond3 --policy pursuit --episodes 1000 --seed 1 [--workers 2]
  options: --set KEY=VALUE (both backends), --jsbsim-set KEY=VALUE (JSBSim only), --out DIR,
  --workers N / --ray-address ADDR (the JSBSim flights on Ray workers: the same per-episode results)
It writes DIR/<mission>-<policy>-<tag>.json (per-episode outcomes and deviations) and prints markdown.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import parallel
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.errors import run_tool
from aerosurv_fdm.evaluate import EvalTask, evaluate
from aerosurv_fdm.evaluate import run as run_evaluation
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.recorders import DecisionLog
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import airmass, physics
from aerosurv_fdm.world.base import ENDINGS, Episodes, Outcome
from aerosurv_fdm.world.chance import wind_velocity_ms
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld
from aerosurv_fdm.world.params import physics_params

OUTCOMES = list(ENDINGS)
Z95 = 1.959964


def wilson(k: int, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion k/n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    return centre - half, centre + half


def paired_difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """Mean of a - b (0/1 indicators of the same episodes) and its normal 95 % interval."""
    d = a.astype(float) - b.astype(float)
    half = Z95 * d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else float("nan")
    return d.mean(), d.mean() - half, d.mean() + half


def kinematic_outcomes(mission: mission_mod.Mission, policy: Policy, episodes: Episodes,
                       seed: int) -> np.ndarray:
    """Outcome per episode on the kinematic backend (the evaluation loop every command uses)."""
    result = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episodes, seed)
    return result.outcomes.astype(np.int64)


class Every:
    """A progress line on stderr every `n` finished episodes (the tool usually runs unattended)."""

    def __init__(self, n: int, total: int) -> None:
        self.n, self.total, self.last, self.start = n, total, 0, time.perf_counter()

    def update(self, done: int, note: str = "") -> None:
        if done // self.n > self.last // self.n or done == self.total:
            print(f"jsbsim {done}/{self.total} episodes, {time.perf_counter() - self.start:.0f} s",
                  file=sys.stderr, flush=True)
        self.last = done


def jsbsim_flights(mission: mission_mod.Mission, policy: Policy, episodes: Episodes, seed: int,
                   workers: parallel.Workers) -> tuple[np.ndarray, list[dict], dict]:
    """Outcomes (Outcome.FLIGHT_ERROR for a failed flight), per-decision records (start xy, commanded heading,
    action, JSBSim end xy) of every whole step (not the one a detection cut short) and the speed: wall s
    (Ray start-up included), simulated s, Ray's share."""
    task = EvalTask(mission, "jsbsim", policy, episodes, seed, recorder=DecisionLog)
    result, runner = run_evaluation(task, workers, progress=Every(50, len(episodes)))
    for e, message in sorted(result.errors.items()):
        print(f"episode {e}: {message}", file=sys.stderr)
    decisions = [{**d, "episode": int(episodes.index[e])} for e, rec in enumerate(result.records)
                 for d in rec["decisions"]]
    speed = {"wall_s": result.wall_s, "sim_s": sum(rec["sim_s"] for rec in result.records),
             "workers": workers.count}
    if workers.uses_ray:
        speed["ray"] = {"address": workers.address or "local", "startup_s": round(runner.startup_s, 3),
                        **runner.placement.summary()}
    return result.outcomes.astype(np.int64), decisions, speed


def deviations(mission: mission_mod.Mission, decisions: list[dict], turn: str, seed: int) -> dict[float, np.ndarray]:
    """|JSBSim end - kinematic end| (km) per action; the kinematic searcher re-anchored at each decision
    (the kinematic world's own leg: instant or arc, in the episode's wind when there is one)."""
    m = mission_mod.loads(mission_mod.dumps(mission), overrides=(f"searchers.turn={turn}",))
    p = physics_params(m)
    deltas = np.radians(np.asarray(m.actions.deltas_deg, dtype=float))
    path, tt = np.empty((physics.TRACK_POINTS, 2)), np.empty(physics.TRACK_POINTS)
    wind = wind_velocity_ms(m.weather, seed, np.array([rec["episode"] for rec in decisions])) * 3.6 * m.dt_h
    out: dict[float, list[float]] = {float(d): [] for d in m.actions.deltas_deg}
    for rec, (wx, wy) in zip(decisions, wind):
        for i, a in enumerate(rec["a"]):
            x0, y0, h0 = rec["xy0"][i, 0], rec["xy0"][i, 1], rec["h0"][i]
            if p.windy:
                x, y = airmass.wind_track(x0, y0, h0, deltas[a], wx, wy, p, tt, path, False)[1:3]
            else:
                x, y = physics.move_searcher(x0, y0, h0, deltas[a], p, path)[:2]
            out[float(m.actions.deltas_deg[a])].append(math.hypot(rec["xy1"][i, 0] - x, rec["xy1"][i, 1] - y))
    return {d: np.asarray(v) for d, v in out.items()}


def rate_rows(name: str, outcomes: np.ndarray) -> dict:
    n = len(outcomes)
    row = {"backend": name, "episodes": n}
    for o in OUTCOMES:
        k = int((outcomes == o).sum())
        row[o.name.lower()] = (k / n, *wilson(k, n))
    row["flight_error"] = int((outcomes == Outcome.FLIGHT_ERROR).sum())
    return row


def agreement(jsb: np.ndarray, kin: np.ndarray) -> str:
    """Share of episodes with the same outcome, and the table of kinematic -> JSBSim outcomes."""
    names = [o.name.lower() for o in OUTCOMES] + ["flight error"]
    codes = [int(o) for o in OUTCOMES] + [Outcome.FLIGHT_ERROR]
    lines = [f"same outcome in {100 * np.mean(jsb == kin):.1f} % of the episodes", "",
             "| kinematic \\ JSBSim | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for name, k in zip(names[:-1], codes[:-1]):
        counts = [str(int(np.sum((kin == k) & (jsb == j)))) for j in codes]
        lines.append(f"| {name} | " + " | ".join(counts) + " |")
    return "\n".join(lines)


def markdown(rows: list[dict], diffs: dict, devs: dict, speed: dict) -> str:
    lines = ["| backend | " + " | ".join(o.name.lower() for o in OUTCOMES) + " | flight errors |",
             "|---|" + "---|" * (len(OUTCOMES) + 1)]
    for r in rows:
        cells = [f"{100 * r[o.name.lower()][0]:.1f} % [{100 * r[o.name.lower()][1]:.1f}, "
                 f"{100 * r[o.name.lower()][2]:.1f}]" for o in OUTCOMES]
        lines.append(f"| {r['backend']} | " + " | ".join(cells) + f" | {r['flight_error']} |")
    names = [o.name.lower() for o in OUTCOMES]
    lines += ["", "| JSBSim - kinematic (paired, points) | " + " | ".join(names) + " |",
              "|---|" + "---|" * len(OUTCOMES)]
    for ref, d in diffs.items():
        cells = [f"{100 * d[k][0]:+.1f} [{100 * d[k][1]:+.1f}, {100 * d[k][2]:+.1f}]" for k in names]
        lines.append(f"| vs {ref} | " + " | ".join(cells) + " |")
    lines += ["", "| action (deg) | decisions | instant: mean / p95 / max km | arc: mean / p95 / max km |",
              "|---|---|---|---|"]
    for delta in devs["instant"]:
        cells = []
        for turn in ("instant", "arc"):
            v = devs[turn][delta]
            cells.append(f"{v.mean():.3f} / {np.percentile(v, 95):.3f} / {v.max():.3f}" if v.size else "-")
        lines.append(f"| {delta:+.0f} | {devs['instant'][delta].size} | {cells[0]} | {cells[1]} |")
    workers = f" on {speed['workers']} workers" if speed["workers"] > 1 else ""
    lines += ["", f"JSBSim wall time {speed['wall_s']:.1f} s for {speed['episodes']} episodes{workers} "
              f"({speed['wall_s'] / speed['episodes']:.2f} s per episode, {speed['sim_h']:.1f} simulated h, "
              f"{speed['rtf_per_aircraft']:.0f}x real time per aircraft)"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mission")
    ap.add_argument("--policy", required=True)
    ap.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of a random draw")
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--jsbsim-set", dest="jsbsim_overrides", action="append", default=[])
    ap.add_argument("--tag", default="default", help="label of this comparison in the output file name")
    ap.add_argument("--out", default="runs/compare")
    ap.add_argument("--no-mission-check", action="store_true",
                    help="load a trained policy whose mission hash differs (e.g. a field since dropped)")
    add_worker_options(ap, "the JSBSim flights")
    args = ap.parse_args(argv)
    workers = workers_of(args)
    base = mission_mod.load(args.mission, tuple(args.overrides))
    flown = mission_mod.load(args.mission, tuple(args.overrides + args.jsbsim_overrides))
    seed = base.seed if args.seed is None else args.seed
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes, seed)

    policy = make_policy(args.policy, base, greedy=args.greedy, strict=not args.no_mission_check)
    arc = mission_mod.loads(mission_mod.dumps(base), overrides=("searchers.turn=arc",))
    kin = {"kinematic": kinematic_outcomes(base, policy, episodes, seed),
           "kinematic-arc": kinematic_outcomes(arc, policy, episodes, seed)}
    jsb, decisions, speed = jsbsim_flights(flown, policy, episodes, seed, workers)
    rows = [rate_rows(k, v) for k, v in kin.items()] + [rate_rows("jsbsim", jsb)]
    ok = jsb != Outcome.FLIGHT_ERROR
    diffs = {ref: {o.name.lower(): paired_difference(jsb[ok] == o, out[ok] == o) for o in OUTCOMES}
             for ref, out in kin.items()}
    devs = {turn: deviations(flown, decisions, turn, seed) for turn in ("instant", "arc")}
    speed |= {"episodes": args.episodes, "sim_h": speed["sim_s"] / 3600.0,
              "rtf_per_aircraft": speed["sim_s"] * base.searchers.count / speed["wall_s"]}
    print(markdown(rows, diffs, devs, speed))
    print("\n" + agreement(jsb, kin["kinematic"]))

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    record = {
        "mission": base.name, "source": args.mission, "policy": args.policy, "greedy": args.greedy, "seed": seed,
        "episodes": args.episodes,
        "overrides": args.overrides, "jsbsim_overrides": args.jsbsim_overrides, "rows": rows, "diffs": diffs,
        "deviation_km": {t: {str(d): v.tolist() for d, v in dv.items()} for t, dv in devs.items()},
        "outcomes": {**{k: v.tolist() for k, v in kin.items()}, "jsbsim": jsb.tolist()}, "speed": speed,
    }
    path = out / f"{base.name}-{Path(args.policy).name}-{args.tag}.json"
    path.write_text(json.dumps(record))
    print(f"\nwritten {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    run_tool("compare_backends", main)
