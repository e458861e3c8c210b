"""Benchmark of the MAPPO learner against PSw/EV and the baselines, with the reachability yardstick.

For each mission and seed it trains MAPPO (`aerosurv train --learner mappo`, one child process per run
so its peak memory is its own) and PSw/EV (the mission's own plan), reusing finished run folders
(an interrupted one is resumed). It then evaluates every policy greedily (MAPPO, PSw/EV) on the same
unseen episodes (root seed --eval-seed, which no training run draws), beside random, pursuit and
intercept, and prints the result table with the straight-line reachability (tools/reachability.py).
Per mission it draws the learning curve (MAPPO and PSw/EV success per block against training
episodes, mean and min-max over seeds, the baselines' evaluation as horizontal lines) and stores a
JSON record. Run (figures quoted in docs/mappo.md):

    .venv/bin/python tools/bench_mappo.py paper-cond2 flight-cond2 paper-calibrated-cond2 --seeds 3
    options: --episodes N (MAPPO budget; default the mission's mappo.episodes), --eval-episodes 20000,
    --eval-seed 1001, --set KEY=VALUE (every run of this call), --tag T (names the run folders and files),
    --out runs/bench-mappo, --docs (write the PNG and JSON into docs/figures/), --threads N (torch threads)
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from reachability import share  # noqa: E402  (tools/reachability.py beside this file)

from aerosurv_fdm import mission as mission_mod  # noqa: E402
from aerosurv_fdm.evaluate import evaluate  # noqa: E402
from aerosurv_fdm.learn.run_folder import read_metrics  # noqa: E402
from aerosurv_fdm.mission import Mission  # noqa: E402
from aerosurv_fdm.policies.resolve import make_policy  # noqa: E402
from aerosurv_fdm.sentinel import Sentinel  # noqa: E402
from aerosurv_fdm.world.backends import make_world  # noqa: E402
from aerosurv_fdm.world.episodes import draw_episodes, rng  # noqa: E402

BASELINES = ("random", "pursuit", "intercept")


def child(mission_name: str, seed: int, out: str, episodes: int | None, overrides: list[str],
          threads: int | None) -> dict[str, Any]:
    """One MAPPO training run in this process (resumed if its folder holds one); summary + peak RSS."""
    from aerosurv_fdm.learn.mappo import MappoTrainer

    mission = mission_mod.load(mission_name, ("training.learner=mappo", f"seed={seed}", *overrides))
    summary = MappoTrainer(mission, Path(out), episodes=episodes, threads=threads).run(resume=True).to_dict()
    summary["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    return summary


def train_mappo(mission_name: str, seed: int, out: Path, episodes: int | None, overrides: list[str],
                threads: int | None) -> dict:
    """Train (or finish) one MAPPO run in a child process; the summary of the run that trained it."""
    record = out / "bench.json"
    if record.exists():
        return json.loads(record.read_text())
    cmd = [sys.executable, __file__, "--child", mission_name, "--seed", str(seed), "--out", str(out)]
    cmd += ["--episodes", str(episodes)] if episodes else []
    cmd += ["--threads", str(threads)] if threads else []
    cmd += [a for o in overrides for a in ("--set", o)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    record.write_text(json.dumps(summary))
    return summary


def train_psev(mission_name: str, seed: int, out: Path, overrides: list[str]) -> dict:
    """PSw/EV on the mission's own plan (the paper's 20 000 episodes), through the CLI; finished runs reused."""
    aerosurv = Path(sys.executable).with_name("aerosurv")
    cmd = [str(aerosurv), "train", mission_name, "--learner", "psev", "--seed", str(seed), "--out", str(out),
           "--json", "--quiet", "--resume", *[a for o in overrides for a in ("--set", o)]]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def success(mission: Mission, policy: str, episodes: int, seed: int, greedy: bool = True) -> float:
    """Success rate in % of `policy` on the episodes of root seed `seed`."""
    result = evaluate(partial(make_world, mission), make_policy(policy, mission, greedy=greedy),
                      Sentinel.for_mission(mission), draw_episodes(rng(seed, "episodes"), episodes), seed)
    return 100.0 * result.rates()["success_rate"]


def spread(values: list[float]) -> dict[str, float]:
    a = np.asarray(values, dtype=float)
    return {"mean": round(float(a.mean()), 2), "min": round(float(a.min()), 2), "max": round(float(a.max()), 2)}


def fmt(s: dict[str, float]) -> str:
    return f"{s['mean']:.2f} ({s['min']:.2f}-{s['max']:.2f})"


def curve(record: dict[str, Any], path: Path) -> None:
    """MAPPO and PSw/EV success per block against training episodes; baselines as horizontal lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import rate_band

    fig, ax = plt.subplots(figsize=(7.2, 4.4))
    for learner, marker in (("mappo", None), ("psev", "o")):
        runs = record["curves"][learner]
        x = np.asarray(runs["episodes"])
        rate_band(ax, x, np.asarray(runs["success"]), f"{'MAPPO' if learner == 'mappo' else 'PSw/EV'} (training, "
                  f"{len(runs['success'])} seeds)", marker or "")
    for name, style in zip(BASELINES, (":", "-.", "--")):
        ax.axhline(record["baselines"][name], color="grey", ls=style, lw=1.2, label=f"{name} (evaluation)")
    ax.axhline(record["reachability"], color="black", lw=0.8, label="straight-line reachability")
    ax.set_xscale("log")
    ax.set_xlabel("training episodes")
    ax.set_ylabel("success per block [%]")
    ax.set_ylim(0, 100)
    ax.set_title(f"{record['mission']}: MAPPO vs PSw/EV")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def bench(name: str, seeds: list[int], args: argparse.Namespace) -> dict[str, Any]:
    """Every run of one mission, evaluated; the record behind its table row and curve."""
    mission = mission_mod.load(name, tuple(args.overrides))
    out = Path(args.out) / args.tag
    record: dict[str, Any] = {"mission": name, "overrides": args.overrides, "seeds": seeds,
                              "eval_episodes": args.eval_episodes, "eval_seed": args.eval_seed,
                              "reachability": round(100 * share(mission, args.eval_episodes, args.eval_seed), 2),
                              "baselines": {b: round(success(mission, b, args.eval_episodes, args.eval_seed), 2)
                                            for b in BASELINES}}
    mappo, psev, psev_final, speed = [], [], [], []
    curves: dict[str, dict[str, list]] = {"mappo": {"success": []}, "psev": {"success": []}}
    for seed in seeds:
        m_dir, p_dir = out / f"{name}__mappo__s{seed}", out / f"{name}__psev__s{seed}"
        started = time.perf_counter()
        summary = train_mappo(name, seed, m_dir, args.episodes, args.overrides, args.threads)
        print(f"{name} seed {seed}: MAPPO trained ({time.perf_counter() - started:.0f} s)", file=sys.stderr)
        speed.append({k: summary.get(k) for k in ("episodes", "wall_s", "cpu_s", "episodes_per_s",
                                                   "env_steps_per_s", "peak_rss_mb", "threads")})
        train_psev(name, seed, p_dir, args.overrides)
        mappo.append(success(mission, str(m_dir), args.eval_episodes, args.eval_seed))
        psev.append(success(mission, str(p_dir), args.eval_episodes, args.eval_seed))
        for learner, run in (("mappo", m_dir), ("psev", p_dir)):
            rows = read_metrics(run / "metrics.csv")
            curves[learner]["episodes"] = [r["episode_end"] for r in rows]
            curves[learner]["success"].append([100 * r["success_rate"] for r in rows])
        psev_final.append(curves["psev"]["success"][-1][-1])
    record.update(mappo=spread(mappo), mappo_per_seed=mappo, psev_eval=spread(psev), psev_eval_per_seed=psev,
                  psev_final=spread(psev_final), psev_final_per_seed=psev_final, speed=speed, curves=curves)
    return record


def table(records: list[dict[str, Any]]) -> str:
    lines = ["| mission | reachability | random | pursuit | intercept | PSw/EV final block | PSw/EV greedy | "
             "MAPPO greedy | MAPPO - intercept | MAPPO / PSw/EV final |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        b = r["baselines"]
        lines.append(f"| `{r['mission']}` | {r['reachability']:.2f} | {b['random']:.2f} | {b['pursuit']:.2f} | "
                     f"{b['intercept']:.2f} | {fmt(r['psev_final'])} | {fmt(r['psev_eval'])} | {fmt(r['mappo'])} | "
                     f"{r['mappo']['mean'] - b['intercept']:+.2f} | "
                     f"{r['mappo']['mean'] / max(r['psev_final']['mean'], 1e-9):.2f} |")
    return "\n".join(lines)


def speed_table(records: list[dict[str, Any]]) -> str:
    lines = ["| mission | seed | episodes | wall s | episodes/s | env steps/s | peak RSS MB |",
             "|---|---|---|---|---|---|---|"]
    for r in records:
        for seed, s in zip(r["seeds"], r["speed"]):
            lines.append(f"| `{r['mission']}` | {seed} | {s['episodes']} | {s['wall_s']:.0f} | "
                         f"{s['episodes_per_s']:.0f} | {s['env_steps_per_s']:.0f} | {s['peak_rss_mb']:.0f} |")
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("missions", nargs="*", default=["paper-cond2", "flight-cond2", "paper-calibrated-cond2"])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--episodes", type=int, default=None)
    p.add_argument("--eval-episodes", type=int, default=20000)
    p.add_argument("--eval-seed", type=int, default=1001)
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--tag", default="default")
    p.add_argument("--out", default="runs/bench-mappo")
    p.add_argument("--docs", action="store_true", help="write the curves and records into docs/figures/")
    p.add_argument("--threads", type=int, default=None, help="torch threads of the MAPPO runs (default 1)")
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    p.add_argument("--seed", type=int, default=1, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.seed, args.out, args.episodes, args.overrides, args.threads)))
        return
    records = [bench(name, list(range(1, args.seeds + 1)), args) for name in args.missions]
    folder = ROOT / "docs" / "figures" if args.docs else Path(args.out) / args.tag
    folder.mkdir(parents=True, exist_ok=True)
    for r in records:
        suffix = "" if args.tag == "default" else f"-{args.tag}"
        curve(r, folder / f"mappo-curve-{r['mission']}{suffix}.png")
        (folder / f"mappo-{r['mission']}{suffix}.json").write_text(json.dumps(r, indent=1))
    print(f"Command: `.venv/bin/python tools/bench_mappo.py {' '.join(sys.argv[1:])}`\n")
    print(table(records) + "\n\n" + speed_table(records))


if __name__ == "__main__":
    main()
