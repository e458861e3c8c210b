"""Fit the kinematic world's turbulence perturbations (world/turbulence.STATS) to what JSBSim aircraft fly.

Why: the kinematic world cannot fly JSBSim's MIL-F-8785C gusts, so it perturbs the end of each searcher's
leg by seeded Gaussian errors; their 1-sigma per severity must be what a JSBSim aircraft actually does.
The mission's aircraft (flight-cond2's by default) fly the same command sequence, a mix of straight and
turning decision steps, in calm air and at each severity. Since the JSBSim searchers hold the commanded
plane heading (not the measured track), a step's calm leg is known from the calm flight of that step;
per step and searcher the error is the turbulent leg (end - start) minus the calm leg, split along and
across the step's commanded heading, and the ground track at the step's end minus calm's. The value
written is the RMS (the 1-sigma of a zero-mean error with the same spread); the table also gives the mean,
so a bias shows. Episodes are flown one at a time: one that JSBSim cannot fly on (a FlightError) keeps its
legs flown so far and is counted.

Run: .venv/bin/python tools/fit_turbulence.py [--episodes 8] [--steps 10] [--seed 1] [--write]
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.jsbsim.errors import FlightError
from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

LEVELS = ("light", "moderate", "severe")
ACTIONS = (2, 4, 2, 0, 3, 2, 1, 2, 4, 0)  # flight-cond2's deltas: 2 straight, 0/4 = -/+90 deg, 1/3 = -/+45 deg
QUIET = ("detection.radius_km=0.001", "failures.reached=false", "failures.escaped=false", "failures.t_max=1000")
MODULE = Path(__file__).resolve().parents[1] / "aerosurv_fdm" / "world" / "turbulence.py"


def fly(mission: mission_mod.Mission, episode: Episodes, steps: int) -> tuple[list, bool]:
    """Per step (start xy (n, 2), end xy, end heading (n,), commanded heading (n,)); False if JSBSim failed."""
    w = JsbsimWorld(mission)
    tr = w.reset(episode)
    legs = []
    try:
        for k in range(steps):
            start = tr.searcher_xy[0].copy()
            a = ACTIONS[k % len(ACTIONS)]
            tr = w.step(np.full((1, tr.searcher_xy.shape[1]), a))
            legs.append((start, tr.searcher_xy[0].copy(), tr.searcher_heading[0].copy(), w.heading_cmd[0].copy()))
    except FlightError as exc:
        print(f"  {exc}".splitlines()[0][:160], file=sys.stderr)
        return legs, False
    return legs, True


def errors(calm: list, rough: list) -> np.ndarray:
    """(legs, 4): along km, cross km, track deg, and 1 for a turning step (0 straight)."""
    out = []
    for k, (s, e, h, cmd) in enumerate(rough):
        cs, ce, ch, _ = calm[k]
        d = (e - s) - (ce - cs)
        along = d[:, 0] * np.cos(cmd) + d[:, 1] * np.sin(cmd)
        cross = -d[:, 0] * np.sin(cmd) + d[:, 1] * np.cos(cmd)
        turn = np.full(len(h), float(ACTIONS[k % len(ACTIONS)] != 2))
        out.append(np.stack([along, cross, np.degrees(wrap_pi(h - ch)), turn], axis=1))
    return np.concatenate(out) if out else np.empty((0, 4))


def fit(mission_name: str, n_episodes: int, steps: int, seed: int) -> dict[str, dict]:
    base = mission_mod.load(mission_name, QUIET)
    calm, ok = fly(base, Episodes(np.array([0.0]), np.array([np.pi]), seed=seed), steps)
    if not ok:
        raise SystemExit("the calm flight failed: nothing to compare with")
    result = {}
    for level in LEVELS:
        m = mission_mod.load(mission_name, (*QUIET, f"weather.turbulence={level}"))
        errs, failed = [], 0
        for e in range(n_episodes):
            ep = Episodes(np.array([0.0]), np.array([np.pi]), np.array([e], dtype=np.int64), seed)
            legs, ok = fly(m, ep, steps)
            failed += not ok
            errs.append(errors(calm, legs))
        x = np.concatenate(errs)
        result[level] = {"legs": len(x), "failed_episodes": failed,
                         "rms": np.sqrt((x[:, :3] ** 2).mean(axis=0)), "mean": x[:, :3].mean(axis=0),
                         "rms_straight": np.sqrt((x[x[:, 3] == 0, :3] ** 2).mean(axis=0)),
                         "rms_turn": np.sqrt((x[x[:, 3] == 1, :3] ** 2).mean(axis=0))}
    return result


def table(result: dict[str, dict]) -> str:
    head = (f"{'level':9} {'legs':>5} {'fail':>4} | {'along km':>8} {'cross km':>8} {'track deg':>9} | "
            f"{'mean along/cross/track':>24} | {'straight rms':>20} | {'turning rms':>20}")
    rows = [head, "-" * len(head)]
    for level, r in result.items():
        f3 = " ".join(f"{v:6.3f}" for v in r["mean"])
        rows.append(f"{level:9} {r['legs']:5d} {r['failed_episodes']:4d} | {r['rms'][0]:8.3f} {r['rms'][1]:8.3f} "
                    f"{r['rms'][2]:9.3f} | {f3:>24} | {' '.join(f'{v:6.3f}' for v in r['rms_straight']):>20} | "
                    f"{' '.join(f'{v:6.3f}' for v in r['rms_turn']):>20}")
    return "\n".join(rows)


def stats_block(result: dict[str, dict]) -> str:
    lines = ["STATS = {", '    "none": TurbulenceStats(0.0, 0.0, 0.0),']
    for level, r in result.items():
        a, c, t = (round(float(v), 3) for v in r["rms"])
        lines.append(f'    "{level}": TurbulenceStats({a}, {c}, {t}),')
    return "\n".join(lines) + "\n}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="flight-cond2")
    ap.add_argument("--episodes", type=int, default=8, help="turbulent episodes per severity")
    ap.add_argument("--steps", type=int, default=10, help="decision steps per episode")
    ap.add_argument("--seed", type=int, default=1, help="root seed of the turbulence draws")
    ap.add_argument("--write", action="store_true", help="write the fitted STATS into world/turbulence.py")
    args = ap.parse_args()
    if args.episodes < 1 or args.steps < 1:
        print("fit_turbulence: --episodes and --steps must be at least 1", file=sys.stderr)
        return 2
    try:
        result = fit(args.mission, args.episodes, args.steps, args.seed)
    except mission_mod.MissionError as exc:
        print(f"fit_turbulence: {exc}", file=sys.stderr)
        return 2
    print(table(result))
    block = stats_block(result)
    print(block)
    if args.write:
        text = MODULE.read_text()
        new, count = re.subn(r"STATS = \{.*?\n\}", block, text, count=1, flags=re.S)
        if count != 1:
            print(f"fit_turbulence: no STATS block in {MODULE.name}", file=sys.stderr)
            return 2
        MODULE.write_text(new)
        print(f"written to {MODULE.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
