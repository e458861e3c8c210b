"""Benchmark of the compiled learner: episodes/s and peak RSS per mission, and the cut-off's error.

Each measurement runs in a fresh child process (so peak RSS is its own), after a 200-episode warm-up
child that fills numba's on-disk cache (the timed child then only loads the compiled kernels). Usage:

    python tools/bench_learner.py                      # paper-cond1/2/3, 20 000 episodes each
    python tools/bench_learner.py paper-cond1 --episodes 5000 --set searchers.count=4
    python tools/bench_learner.py --truncation RUN_DIR # dense vs truncated W on the full 10^7 grid
    python tools/bench_learner.py flight-cond2 --rules --repeat 3  # simultaneous vs paper rule, best of 3
                                                                   # interleaved runs of each
"""

from __future__ import annotations

import argparse
import csv
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def child(mission_name: str, episodes: int, overrides: list[str]) -> dict:
    """One timed training run; the summary plus checkpoint size and the whole call's time."""
    from aerosurv_fdm import mission as mission_mod
    from aerosurv_fdm.learn import checkpoint
    from aerosurv_fdm.learn.trainer import Trainer

    mission = mission_mod.load(mission_name, tuple(overrides))
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        summary = Trainer(mission, Path(tmp) / "run", episodes=episodes).run().to_dict()
        total = time.perf_counter() - start
        ckpt = Path(tmp) / "run" / checkpoint.FILENAME
        with (Path(tmp) / "run" / "metrics.csv").open() as f:
            decisions = sum(float(r["mean_steps"]) * int(r["episodes"]) for r in csv.DictReader(f))
        summary.update(decisions=round(decisions), checkpoint_mb=round(checkpoint.size(ckpt) / 1e6, 2),
                       checkpoint_form=checkpoint.read_meta(ckpt)["weights"], total_s=round(total, 3),
                       peak_rss_mb=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1))
    return summary


def _spawn(mission_name: str, episodes: int, overrides: list[str]) -> tuple[int, str, str]:
    cmd = [sys.executable, __file__, "--child", mission_name, "--episodes", str(episodes)]
    for o in overrides:
        cmd += ["--set", o]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    return proc.returncode, proc.stdout, proc.stderr


def measure(mission_name: str, episodes: int, overrides: list[str], warm_up: bool = True) -> dict:
    if warm_up:
        _spawn(mission_name, 200, overrides)  # compile into numba's cache
    code, out, err = _spawn(mission_name, episodes, overrides)
    if code != 0:
        return {"mission": mission_name, "overrides": overrides, "error": err.strip().splitlines()[-1:]}
    result = json.loads(out.strip().splitlines()[-1])
    return {"mission": mission_name, "overrides": overrides, "episodes": result["episodes"],
            "wall_s": result["wall_s"], "cpu_s": result["cpu_s"], "episodes_per_s": result["episodes_per_s"],
            "peak_rss_mb": result["peak_rss_mb"], "checkpoint_mb": result["checkpoint_mb"],
            "checkpoint_form": result["checkpoint_form"], "final_success_rate": result["final_success_rate"],
            "eta": result["eta"], "decisions": result["decisions"],
            "us_per_decision": round(1e6 * result["wall_s"] / result["decisions"], 2)}


def rules(mission_name: str, episodes: int, overrides: list[str], repeat: int = 1) -> dict:
    """The same mission trained under both detection rules: wall time and time per decision, and their ratios
    (episodes last longer under one rule than the other, so the per-decision ratio is the like-for-like one).
    The runs of the two rules alternate and each keeps its fastest, so a slow moment of the machine does
    not land on one rule only."""
    sets = {rule: [*overrides, f"detection.rule={rule}"] for rule in ("paper", "simultaneous")}
    runs: dict[str, list[dict]] = {rule: [] for rule in sets}
    for i in range(repeat):
        for rule, rule_overrides in sets.items():
            runs[rule].append(measure(mission_name, episodes, rule_overrides, warm_up=i == 0))
    rows = {rule: min(found, key=lambda row: row["wall_s"]) for rule, found in runs.items()}
    sim, pap = rows["simultaneous"], rows["paper"]
    return {"mission": mission_name, "repeat": repeat, "rows": rows,
            "wall_s": {rule: [row["wall_s"] for row in found] for rule, found in runs.items()},
            "wall_ratio": round(sim["wall_s"] / pap["wall_s"], 3),
            "per_decision_ratio": round(sim["us_per_decision"] / pap["us_per_decision"], 3)}


def truncation(run_dir: Path, states: int) -> list[dict]:
    """|W_truncated - W_dense| and the change of the Boltzmann probabilities, on the full grid, for a few
    random states, with the run's trained weights."""
    from aerosurv_fdm import mission as mission_mod
    from aerosurv_fdm.learn import checkpoint
    from aerosurv_fdm.learn.policy import RbfPolicy, final_temperature
    from aerosurv_fdm.learn.rbf import RbfGrid, dense_phi

    mission = mission_mod.load(run_dir / "mission.yaml")
    grid = RbfGrid.from_mission(mission)
    tables, _ = checkpoint.load(run_dir, grid, mission)
    policy = RbfPolicy(grid, tables.w, 0.0)
    temp = final_temperature(mission)
    rows = []
    probe = np.random.default_rng(11).random((states, grid.inputs))
    for s in probe:
        phi = dense_phi(s, grid)
        dense = phi @ tables.w.astype(np.float64)
        sparse = policy.weights(s[None])[0]
        rows.append({"state": [round(float(x), 3) for x in s], "kept_units": int((phi >= grid.eps).sum()),
                     "dropped_phi_sum": float(phi[phi < grid.eps].sum()),
                     "max_abs_err": float(np.abs(sparse - dense).max()),
                     "max_abs_W": float(np.abs(dense).max()),
                     "max_abs_dp": float(np.abs(_boltzmann(sparse, temp) - _boltzmann(dense, temp)).max())})
    return rows


def _boltzmann(w: np.ndarray, temperature: float) -> np.ndarray:
    e = np.exp((w - w.max()) / temperature)
    return e / e.sum()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("missions", nargs="*", default=["paper-cond1", "paper-cond2", "paper-cond3"])
    p.add_argument("--episodes", type=int, default=20_000)
    p.add_argument("--set", dest="overrides", action="append", default=[])
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--truncation", type=Path, default=None, metavar="RUN_DIR")
    p.add_argument("--states", type=int, default=5)
    p.add_argument("--rules", action="store_true", help="compare the two detection rules on each mission")
    p.add_argument("--repeat", type=int, default=1, help="with --rules: runs per rule, the fastest kept")
    args = p.parse_args()
    if args.child:
        print(json.dumps(child(args.missions[0], args.episodes, args.overrides)))
        return
    if args.truncation:
        for row in truncation(args.truncation, args.states):
            print(json.dumps(row))
        return
    for name in args.missions:
        row = (rules(name, args.episodes, args.overrides, args.repeat) if args.rules
               else measure(name, args.episodes, args.overrides))
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
