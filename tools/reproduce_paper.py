"""Reproduction of the paper's Sec. 6.3: Fig. 7, Fig. 8 and the success / reached table, for several seeds.

Why: one command re-runs the three learning conditions (the runs of an `aerosurv sweep`: resumable, a
finished run folder is reused, and with --workers N they train side by side on Ray workers) and puts our
numbers beside the paper's, with the spread over seeds, so docs/reproduction.md shows exactly how far a
preset is from the publication.

Run:
  .venv/bin/python tools/reproduce_paper.py [--missions-prefix paper|paper-calibrated] [--seeds 3]
      [--episodes 20000] [--out runs/reproduce] [--fig8-episodes 200] [--no-docs] [--workers N]
Writes into --out/<prefix>/: the run folders, summary.json, fig7.png, fig8.png, table.md; and (unless
--no-docs) docs/figures/fig7-<prefix>.png, docs/figures/fig8-<prefix>.png, docs/figures/reproduce-<prefix>.json
and docs/reproduction.md (one section per prefix whose summary is in docs/figures/).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import sweep
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.errors import run_tool
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.learn.policy import load_policy
from aerosurv_fdm.learn.run_folder import with_seed
from aerosurv_fdm.results import Trajectory
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
FIGURES = DOCS / "figures"
CONDITIONS = (1, 2, 3)
MARKERS = {1: "D", 2: "^", 3: "o"}  # the paper's diamond / triangle / circle
LABELS = {1: "1: UFV state, no transfer", 2: "2: UFV + searchers, no transfer", 3: "3: UFV + searchers, transfer"}
# Sec. 6.3 of the paper, in % (None: not reported).
PAPER = {1: {"first": None, "final": 5.4, "reached": 70.1},
         2: {"first": 1.5, "final": 22.6, "reached": 43.1},
         3: {"first": 8.2, "final": 32.2, "reached": 37.4}}
FIG8_SEED_OFFSET = 10_000  # Fig. 8 episodes come from another root seed than any training run


def parse_seeds(text: str) -> list[int]:
    """`3` = seeds 1..3; `1,4,7` = exactly those."""
    return [int(s) for s in text.split(",")] if "," in text else list(range(1, int(text) + 1))


def runs_of(prefix: str, seeds: list[int], episodes: int, out: Path) -> list[sweep.Run]:
    """One training run per (condition, seed), in out/cond<c>-s<seed> (no evaluation: the table is the paper's,
    per training block)."""
    return [sweep.Run(with_seed(mission_mod.load(f"{prefix}-cond{cond}"), seed), (("condition", str(cond)),),
                      (out / f"cond{cond}-s{seed}").resolve(), episodes, eval_episodes=0)
            for cond in CONDITIONS for seed in seeds]


def spread(values: list[float]) -> dict[str, float]:
    """Mean, min and max of per-seed values (in %)."""
    a = np.asarray(values, dtype=float)
    return {"mean": round(float(a.mean()), 2), "min": round(float(a.min()), 2), "max": round(float(a.max()), 2)}


def fig7(curves: dict[int, np.ndarray], x: np.ndarray, prefix: str, seeds: list[int], path: Path) -> None:
    """Success per 1000-episode block: mean over seeds with min-max band, paper's reported points as stars."""
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import rate_band

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for cond, runs in curves.items():
        rate_band(ax, x, runs, f"condition {LABELS[cond]}", MARKERS[cond])
    for cond, ref in PAPER.items():
        colour = ax.lines[cond - 1].get_color()
        if ref["first"] is not None:
            ax.plot(x[0], ref["first"], "*", color=colour, ms=13, mec="k", mew=0.6)
        ax.plot(x[-1], ref["final"], "*", color=colour, ms=13, mec="k", mew=0.6)
    ax.plot([], [], "*", color="grey", ms=11, mec="k", mew=0.6, label="paper (first / final block)")
    ax.set_xlabel("episodes")
    ax.set_ylabel("success per 1000 episodes [%]")
    ax.set_title(f"Fig. 7 - missions {prefix}-cond*, seeds {','.join(map(str, seeds))} (band: min-max)",
                 fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def fig8(prefix: str, runs: dict[int, Path], seed: int, k: int, path: Path) -> dict[str, Any]:
    """The same UFV episodes flown by the cond-1 and cond-2 policies, one of them drawn side by side.

    Why the pick rule: the paper shows an episode condition 2 detects and condition 1 does not; where our
    policies never produce one, the figure says so and shows the opposite case rather than hiding it.
    """
    from aerosurv_fdm.plots import side_by_side

    episodes = draw_episodes(rng(FIG8_SEED_OFFSET + seed, "episodes"), k)
    flown: dict[int, tuple[list[Trajectory], np.ndarray]] = {}
    for cond in (1, 2):
        m = mission_mod.load(f"{prefix}-cond{cond}")
        m = mission_mod.loads(mission_mod.dumps(m).replace(f"seed: {m.seed}\n", f"seed: {seed}\n", 1))
        policy = load_policy(runs[cond], m)
        res = evaluate(lambda m=m: KinematicWorld(m), policy, Sentinel.for_mission(m), episodes,
                       FIG8_SEED_OFFSET + seed, record=k)
        flown[cond] = (res.trajectories, res.outcomes)
    ok1 = flown[1][1] == Outcome.SUCCESS
    ok2 = flown[2][1] == Outcome.SUCCESS
    # the paper's situation (cond 2 detects, cond 1 does not); else the opposite one; else the first episode
    choices = [(np.flatnonzero(ok2 & ~ok1), "cond 2 success, cond 1 failure (the paper's Fig. 8 situation)"),
               (np.flatnonzero(ok1 & ~ok2), "no episode with cond 2 success and cond 1 failure: the opposite one"),
               (np.arange(k), "both policies had the same outcome in every episode: the first one")]
    picks, because = next((c, b) for c, b in choices if len(c))
    pick = int(picks[0])
    det = mission_mod.load(f"{prefix}-cond2").detection.radius_km
    side_by_side([("(a) condition 1", flown[1][0][pick]), ("(b) condition 2", flown[2][0][pick])], det, path)
    return {"episodes": k, "picked": pick, "picked_because": because,
            "cond1_success": round(100 * float(ok1.mean()), 2), "cond2_success": round(100 * float(ok2.mean()), 2),
            "only_cond2": int((ok2 & ~ok1).sum()),
            "only_cond1": int((ok1 & ~ok2).sum()), "policy": "Boltzmann at the final training temperature",
            "seed": seed}


def fmt(s: dict[str, float] | None) -> str:
    if s is None:
        return "-"
    return f"{s['mean']:.1f}" if s["min"] == s["max"] else f"{s['mean']:.1f} ({s['min']:.1f}-{s['max']:.1f})"


def table(summary: dict[str, Any]) -> str:
    """Markdown: per condition, paper vs ours (mean over seeds, min-max in brackets)."""
    lines = ["| condition | first block success: paper | ours | final block success: paper | ours "
             "| final block reached: paper | ours | final escaped | final timeout |", "|" + "---|" * 9]
    for cond in CONDITIONS:
        c, p = summary["conditions"][str(cond)], PAPER[cond]
        first_paper = "-" if p["first"] is None else f"{p['first']:.1f}"
        lines.append(f"| {LABELS[cond]} | {first_paper} | {fmt(c['first_success'])} | {p['final']:.1f} | "
                     f"{fmt(c['final_success'])} | {p['reached']:.1f} | {fmt(c['final_reached'])} | "
                     f"{fmt(c['final_escaped'])} | {fmt(c['final_timeout'])} |")
    return "\n".join(lines)


def section(summary: dict[str, Any]) -> str:
    """The docs/reproduction.md section of one prefix."""
    prefix, f8 = summary["prefix"], summary["fig8"]
    return "\n".join([
        f"## Missions `{prefix}-cond1..3`", "",
        f"Command: `{summary['command']}` ({summary['episodes']} episodes per run, seeds "
        f"{', '.join(map(str, summary['seeds']))}; compiled training loop {summary['training_loop_s']:.0f} s summed "
        "over the runs, from their metrics.csv; finished run folders are reused, not retrained).", "",
        "All rates in % of the episodes of a 1000-episode block (first block = episodes 1-1000, final block = "
        "19 001-20 000 for 20 000 episodes); ours = mean over seeds, (min-max) over seeds.", "",
        table(summary), "",
        f"![Fig. 7, {prefix}](figures/fig7-{prefix}.png)", "",
        f"Fig. 8: the same UFV episode flown by the trained condition-1 and condition-2 policies (seed "
        f"{f8['seed']}, {f8['policy']}). Among {f8['episodes']} fresh episodes (root seed "
        f"{FIG8_SEED_OFFSET + f8['seed']}), condition 1 detected {f8['cond1_success']:.1f} % and condition 2 "
        f"{f8['cond2_success']:.1f} %; {f8['only_cond2']} were detected only by condition 2 and "
        f"{f8['only_cond1']} only by condition 1. Drawn: episode {f8['picked']} ({f8['picked_because']}).", "",
        f"![Fig. 8, {prefix}](figures/fig8-{prefix}.png)", ""])


def _summaries() -> list[dict[str, Any]]:
    summaries = [json.loads(p.read_text(encoding="utf-8")) for p in sorted(FIGURES.glob("reproduce-*.json"))]
    return sorted(summaries, key=lambda s: (s["prefix"] != "paper", s["prefix"]))


def write_doc() -> Path:
    """docs/reproduction.md from every docs/figures/reproduce-*.json (printed law first)."""
    summaries = _summaries()
    head = ["# Reproduction of the paper's Fig. 7, Fig. 8 and result table", "",
            "Generated by `tools/reproduce_paper.py` (do not edit by hand; re-run the command of a section to "
            "regenerate it). The paper's numbers are from its Sec. 6.3; it reports one run per condition, "
            "without a seed spread. `paper` = the printed law (the pinned defaults of "
            "[docs/interpretation.md](interpretation.md)); "
            "`paper-calibrated` = the reading chosen in [calibration.md](calibration.md).", "",
            "Seeds follow [seeds.md](seeds.md): a run trains on its mission seed's episodes; `aerosurv evaluate` "
            "without `--seed` scores it on the mission's held-out seed (mission seed + 2**32), which no training "
            "run draws from.", ""]
    path = DOCS / "reproduction.md"
    path.write_text("\n".join(head + [section(s) for s in summaries]), encoding="utf-8")
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions-prefix", default="paper", choices=("paper", "paper-calibrated"))
    ap.add_argument("--seeds", default="3", help="a count (1..N) or a comma list (default 3)")
    ap.add_argument("--episodes", type=int, default=20000)
    ap.add_argument("--out", default="runs/reproduce")
    ap.add_argument("--fig8-episodes", type=int, default=200)
    ap.add_argument("--no-docs", action="store_true", help="do not write docs/figures and docs/reproduction.md")
    ap.add_argument("--docs-only", action="store_true",
                    help="only rewrite docs/reproduction.md from docs/figures/*.json")
    add_worker_options(ap, "training runs")
    args = ap.parse_args()
    if args.docs_only:
        print(f"wrote {write_doc().relative_to(ROOT)}")
        return
    prefix, seeds = args.missions_prefix, parse_seeds(args.seeds)
    out = Path(args.out) / prefix
    started = time.perf_counter()
    metrics: dict[int, list[list[dict[str, float]]]] = {c: [] for c in CONDITIONS}
    runs = runs_of(prefix, seeds, args.episodes, out)
    for run, res in zip(runs, sweep.execute(runs, workers_of(args))):
        cond = int(run.point[0][1])
        print(f"{prefix}-cond{cond} seed {run.mission.seed}: final {100 * res['final_block']['success']:.1f} % "
              f"({res['status']})", flush=True)
        metrics[cond].append(sweep.read_metrics(run.run_dir))
    wall = time.perf_counter() - started
    loop_s = sum(r["wall_s"] for c in CONDITIONS for run in metrics[c] for r in run)
    x = np.asarray([r["episode_end"] for r in metrics[1][0]])
    curves = {c: 100.0 * np.asarray([[r["success_rate"] for r in run] for run in metrics[c]]) for c in CONDITIONS}
    conditions = {}
    for c in CONDITIONS:
        def pick(i: int, key: str, c: int = c) -> dict[str, float]:
            return spread([100.0 * run[i][key] for run in metrics[c]])

        conditions[str(c)] = {"first_success": pick(0, "success_rate"), "final_success": pick(-1, "success_rate"),
                              "first_reached": pick(0, "reached_rate"), "final_reached": pick(-1, "reached_rate"),
                              "final_escaped": pick(-1, "escaped_rate"), "final_timeout": pick(-1, "timeout_rate"),
                              "blocks_mean": [round(v, 2) for v in curves[c].mean(axis=0)]}
    cmd = ["tools/reproduce_paper.py", "--missions-prefix", prefix, "--seeds", args.seeds,
           "--episodes", str(args.episodes)]  # --workers changes nothing in the numbers, so it is not recorded
    summary: dict[str, Any] = {"prefix": prefix, "seeds": seeds, "episodes": args.episodes,
                               "command": ".venv/bin/python " + " ".join(cmd), "wall_s": round(wall, 1),
                               "training_loop_s": round(loop_s, 1),
                               "conditions": conditions, "paper": PAPER}
    fig7(curves, x, prefix, seeds, out / "fig7.png")
    summary["fig8"] = fig8(prefix, {c: out / f"cond{c}-s{seeds[0]}" for c in (1, 2)}, seeds[0],
                           args.fig8_episodes, out / "fig8.png")
    (out / "summary.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    (out / "table.md").write_text(table(summary) + "\n", encoding="utf-8")
    print(table(summary))
    if not args.no_docs:
        import shutil

        FIGURES.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "fig7.png", FIGURES / f"fig7-{prefix}.png")
        shutil.copyfile(out / "fig8.png", FIGURES / f"fig8-{prefix}.png")
        (FIGURES / f"reproduce-{prefix}.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
        print(f"wrote {write_doc().relative_to(ROOT)} and docs/figures/fig7-{prefix}.png, fig8-{prefix}.png")


if __name__ == "__main__":
    run_tool("reproduce_paper", main)
