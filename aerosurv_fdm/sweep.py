"""Training sweeps: one run per (grid point, seed), each in its own folder, then evaluated; a table over seeds.

Why: a learner comparison is several seeds of several settings. Each run is an ordinary training run
folder that resumes on its own, and a run is finished only once its evaluation file is written (last,
atomically), so a sweep can be stopped at any moment and rerun to continue: finished runs are read
back, interrupted ones resume from their checkpoints. The runs are independent, so they go to Ray
workers like any other independent work, with the same numbers as a serial sweep.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm import evaluate, parallel, seeds
from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.compiled import deferred_interrupt
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn import registry
from aerosurv_fdm.learn.run_folder import METRICS_FILE, read_metrics, with_seed
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.pipeline import TrainingProgress, train
from aerosurv_fdm.storage import atomic_write_text, mission_hash
from aerosurv_fdm.world.episodes import draw_episodes, rng

RESULT = "evaluation.json"  # a run folder holding it (for the same mission and plan) is a finished run
OUTCOMES = ("success", "reached", "escaped", "timeout")


class SweepError(AerosurvError):
    """A sweep that cannot be planned as asked (bad --seeds or --grid)."""


@dataclass(frozen=True)
class Run:
    """One training run of a sweep: the resolved mission (its seed and grid values applied) and its folder."""

    mission: Mission
    point: tuple[tuple[str, str], ...]
    run_dir: Path
    episodes: int | None = None  # training episodes; None: the mission's plan
    eval_episodes: int = 5000  # 0: no evaluation (the table then has the final training block only)

    @property
    def label(self) -> str:
        return point_label(self.point)

    @property
    def planned(self) -> int:
        return self.episodes or registry.get(self.mission.training.learner).budget(self.mission)


def point_label(point: tuple[tuple[str, str], ...]) -> str:
    return ", ".join(f"{k}={v}" for k, v in point) or "base"


def parse_seeds(text: str) -> list[int]:
    """`1-5` (a range), `1,4,7` (a list) or `3` (one seed); ranges and lists combine: `1-3,10`."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            lo, sep, hi = part.strip().partition("-")
            seeds += list(range(int(lo), int(hi) + 1)) if sep else [int(lo)]
    except ValueError:
        raise SweepError(f"--seeds {text!r}: expected e.g. 1-5, 1,4,7 or 3") from None
    if not seeds or min(seeds) < 0 or len(set(seeds)) != len(seeds):
        raise SweepError(f"--seeds {text!r}: expected distinct seeds >= 0 (e.g. 1-5)")
    return seeds


def _split_values(text: str) -> list[str]:
    """Comma-separated values, keeping commas inside brackets ([-90, 0, 90] is one value)."""
    values, depth, current = [], 0, ""
    for ch in text:
        if ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        if ch == "," and depth == 0:
            values.append(current.strip())
            current = ""
        else:
            current += ch
    return [*values, current.strip()]


def parse_grid(items: list[str]) -> list[tuple[str, list[str]]]:
    """`key=v1,v2` per item -> [(key, [v1, v2])]; the sweep runs their Cartesian product."""
    grid: list[tuple[str, list[str]]] = []
    for item in items:
        key, sep, text = item.partition("=")
        values = _split_values(text)
        if not sep or not key.strip() or "" in values:
            raise SweepError(f"--grid {item!r}: expected key.sub=value1,value2,...")
        if key.strip() in (k for k, _ in grid):
            raise SweepError(f"--grid {key.strip()!r} is given twice")
        grid.append((key.strip(), values))
    return grid


def _folder_name(point: tuple[tuple[str, str], ...]) -> str:
    return re.sub(r"[^A-Za-z0-9._=+-]", "_", "+".join(f"{k}={v}" for k, v in point)) or "base"


def plan(mission: str | Path, overrides: tuple[str, ...], seeds: list[int], grid: list[tuple[str, list[str]]],
         out: Path, episodes: int | None = None, eval_episodes: int = 5000) -> list[Run]:
    """Every (grid point, seed) run, point by point; each mission is loaded (and validated) here, up front.
    Folders are absolute: a Ray worker on another node does not share this process's working folder."""
    out = Path(out).resolve()
    runs: list[Run] = []
    folders: dict[str, str] = {}
    for values in itertools.product(*(v for _, v in grid)):
        point = tuple(zip((k for k, _ in grid), values))
        name = _folder_name(point)
        if folders.setdefault(name, point_label(point)) != point_label(point):
            raise SweepError(f"--grid points {folders[name]!r} and {point_label(point)!r} would share the folder "
                             f"{name}; give the values distinct letters or digits")
        base = mission_mod.load(mission, (*overrides, *(f"{k}={v}" for k, v in point)))
        for seed in seeds:
            runs.append(Run(with_seed(base, seed), point, out / f"{name}__s{seed}", episodes, eval_episodes))
    return runs


def finished(run: Run) -> dict[str, Any] | None:
    """The run's evaluation record if the folder holds a finished run of exactly this mission and plan."""
    try:
        record = json.loads((run.run_dir / RESULT).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    same = (record.get("mission_hash") == mission_hash(run.mission) and record.get("episodes") == run.planned
            and record.get("eval_episodes") == run.eval_episodes
            and record.get("eval_seed") == seeds.held_out(run.mission.seed))
    return record if same else None


def _report(run: Run, progress: parallel.Ticker | None) -> TrainingProgress | None:
    """The learner's progress (episodes done) as the sweep's, labelled with the run."""
    if progress is None:
        return None
    return lambda done, total, success: progress.update(done, f"{run.label}, seed {run.mission.seed}")


def train_and_evaluate(run: Run, progress: parallel.Ticker | None = None) -> dict[str, Any]:
    """A parallel.Task: the finished run's record, else train (resuming) with the mission's learner and
    evaluate the policy it hands back (as `aerosurv run` does), then write the record."""
    record = finished(run)
    if record is not None:
        return {**record, "status": "finished before"}
    before = int(read_metrics(run.run_dir)[-1]["episode_end"]) if (run.run_dir / METRICS_FILE).exists() else 0
    trained = train(run.mission, run.run_dir, run.episodes, _report(run, progress))
    rows = read_metrics(run.run_dir)
    eval_seed = seeds.held_out(run.mission.seed)  # episodes the training never saw, as `aerosurv run` does
    record = {"mission": run.mission.name, "point": dict(run.point), "seed": run.mission.seed,
              "learner": run.mission.training.learner, "mission_hash": mission_hash(run.mission),
              "episodes": run.planned, "eval_episodes": run.eval_episodes, "eval_seed": eval_seed,
              "run_dir": str(run.run_dir), "final_block": {o: rows[-1][f"{o}_rate"] for o in OUTCOMES},
              "curve": [[int(r["episode_end"]), r["success_rate"]] for r in rows], "evaluation": None}
    if run.eval_episodes:
        task = evaluate.EvalTask(run.mission, "kinematic", trained.policy,
                                 draw_episodes(rng(eval_seed, "episodes"), run.eval_episodes, eval_seed), eval_seed)
        with deferred_interrupt():  # Ctrl-C after the evaluation (seconds), never inside a compiled kernel
            result, _ = evaluate.run(task, parallel.Workers(1))  # in the run's own worker: runs are the Ray tasks
        record["evaluation"] = {o: result.rates()[f"{o}_rate"] for o in OUTCOMES} | {"seed": eval_seed}
    atomic_write_text(run.run_dir / RESULT, json.dumps(record, indent=1))
    return {**record, "status": f"resumed at episode {before}" if before else "trained"}


def execute(runs: list[Run], workers: parallel.Workers, progress: parallel.Ticker | None = None
            ) -> Iterator[dict[str, Any]]:
    """Each run's record, in plan order, as the runs finish (in this process or on Ray workers)."""
    with parallel.Runner(workers) as runner:
        yield from runner.map(train_and_evaluate, runs, [r.planned for r in runs], progress)


def _spread(values: list[float]) -> dict[str, float]:
    a = 100.0 * np.asarray(values, dtype=float)
    return {"mean": round(float(a.mean()), 2), "min": round(float(a.min()), 2), "max": round(float(a.max()), 2)}


def table(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per grid point (in plan order): evaluation and final-block rates in %, mean and min-max over seeds."""
    points: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        points.setdefault(point_label(tuple(r["point"].items())), []).append(r)
    rows = []
    for label, runs in points.items():
        row: dict[str, Any] = {"point": runs[0]["point"], "label": label, "seeds": [r["seed"] for r in runs]}
        for part in ("evaluation", "final_block"):
            if all(r[part] is not None for r in runs):
                row[part] = {o: _spread([r[part][o] for r in runs]) for o in OUTCOMES}
        rows.append(row)
    return rows


def _cell(s: dict[str, float]) -> str:
    return f"{s['mean']:.1f}" if s["min"] == s["max"] else f"{s['mean']:.1f} ({s['min']:.1f}-{s['max']:.1f})"


def text_table(rows: list[dict[str, Any]]) -> str:
    """The printed table: evaluation rates (or the final block's without evaluation), mean (min-max) over seeds."""
    part = "evaluation" if all("evaluation" in r for r in rows) else "final_block"
    heads = [f"{o} %" for o in OUTCOMES] + (["final block success %"] if part == "evaluation" else [])
    width = max(len("point"), *(len(r["label"]) for r in rows))
    lines = [f"{'point':<{width}}  {'seeds':>5}" + "".join(f"{h:>24}" for h in heads)]
    for r in rows:
        cells = [_cell(r[part][o]) for o in OUTCOMES] + ([_cell(r["final_block"]["success"])]
                                                         if part == "evaluation" else [])
        lines.append(f"{r['label']:<{width}}  {len(r['seeds']):>5}" + "".join(f"{c:>24}" for c in cells))
    what = "evaluation on new episodes" if part == "evaluation" else "final training block"
    return "\n".join([f"{what}, % of episodes: mean (min-max) over seeds", *lines])


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """One row per grid point: its values, the seeds, then mean/min/max of every rate."""
    keys = list(rows[0]["point"])
    fields = [*keys, "seeds"] + [f"{part}_{o}_{s}" for part in ("evaluation", "final_block") if part in rows[0]
                                 for o in OUTCOMES for s in ("mean", "min", "max")]
    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(fields)
    for r in rows:
        cells = [r["point"][k] for k in keys] + [" ".join(map(str, r["seeds"]))]
        cells += [r[part][o][s] for part in ("evaluation", "final_block") if part in r
                  for o in OUTCOMES for s in ("mean", "min", "max")]
        w.writerow(cells)
    atomic_write_text(path, buf.getvalue())


def write_report(out: Path, runs: list[Run], records: list[dict[str, Any]], seeds_text: str,
                 grid: list[tuple[str, list[str]]], eval_episodes: int) -> tuple[dict[str, Any], str]:
    """sweep.csv, sweep.json and learning_curves.png of a whole sweep in `out`; (its summary, the printed text)."""
    name = runs[0].mission.name
    rows = table(records)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "sweep.csv", rows)
    summary = {"mission": name, "learner": runs[0].mission.training.learner, "seeds": parse_seeds(seeds_text),
               "grid": dict(grid), "episodes": runs[0].planned, "eval_episodes": eval_episodes, "out": str(out),
               "points": rows, "runs": [{k: v for k, v in r.items() if k != "curve"} for r in records]}
    atomic_write_text(out / "sweep.json", json.dumps(summary, indent=1))
    plot_curves(out / "learning_curves.png", records, f"{name}: success per block, {len(runs)} runs")
    text = (f"{text_table(rows)}\n{len(runs)} runs in {out}; table in sweep.csv and sweep.json, "
            f"curves in learning_curves.png")
    return summary, text


def plot_curves(path: Path, records: list[dict[str, Any]], title: str) -> None:
    """Success per block against episodes: per grid point the mean over seeds with a min-max band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import rate_band

    fig, ax = plt.subplots(figsize=(7, 4.2))
    points: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        points.setdefault(point_label(tuple(r["point"].items())), []).append(r)
    for (label, runs), marker in zip(points.items(), itertools.cycle("os^Dv<>p")):
        n = min(len(r["curve"]) for r in runs)
        x = np.asarray([e for e, _ in runs[0]["curve"][:n]])
        rate_band(ax, x, 100.0 * np.asarray([[s for _, s in r["curve"][:n]] for r in runs]),
                  f"{label} ({len(runs)} seeds)", marker)
    ax.set_xlabel("episodes")
    ax.set_ylabel("success per block [%]")
    ax.set_title(title, fontsize=10)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
