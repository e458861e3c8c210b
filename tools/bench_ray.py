"""Scale-out on Ray: JSBSim episodes on 1 vs N workers in one run, Ray's own costs, and a forecast.

Why: `--workers N` must pay for itself. In one run this measures
  * the serial evaluation (in-process, no Ray) and the same episodes on N workers of a local Ray
    instance, with Ray's start-up (ray.init) reported apart, and checks the per-episode results are equal;
  * Ray's overhead per task: empty evaluation chunks (the same task object, no episodes) pushed through
    the runner with N in flight, and one at a time;
  * a worker's first-task cost (imports, numba cache loads): its first chunk minus its later ones;
  * the machine's own ceiling: the same episodes split into N plain processes (no Ray) run side by
    side, timed once each is warm. Two busy processes on two cores often run slower each than one
    alone (shared caches, memory bandwidth, a virtual machine's hosts), so this is what any process
    farm could give here, and Ray's speedup is to be read against it;
then forecasts the wall time of `--forecast` episodes on 1, 2, 16 and 64 cores from these figures:
  T(1) = E c;  T(W) = S + (E c + ceil(E / k) o) / W + k c   (W > 1)
with c the serial cost per episode, o the overhead per task, k episodes per task (the fewest with
o / (k c) <= 5 %), S = Ray start-up + a fresh worker's wait for its first result beyond one episode
(imports, numba cache loads), and k c the worst imbalance of the last wave.
The machine is shared: the load average is printed beside the figures; re-measure on a quiet machine.

Run:
  .venv/bin/python tools/bench_ray.py [--mission paper-cond2] [--policy pursuit] [--episodes 200]
      [--workers 2] [--seed 1] [--overhead-tasks 2000] [--forecast 10000] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import parallel
from aerosurv_fdm.evaluate import EPISODE_S, EvalTask, stream
from aerosurv_fdm.evaluate import run as run_evaluation
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.results import Evaluation
from aerosurv_fdm.world.episodes import draw_episodes, rng

CORES = (1, 2, 16, 64)


def overhead_per_task(runner: parallel.Runner, task: EvalTask, n: int) -> tuple[float, float]:
    """Seconds per empty task with the runner's window in flight (per worker slot), and one task alone."""
    start = time.perf_counter()
    list(runner.map(task, [(0, 0)] * n))
    pipelined = (time.perf_counter() - start) * runner.workers.count / n
    start = time.perf_counter()
    for _ in range(50):
        list(runner.map(task, [(0, 0)]))
    return pipelined, (time.perf_counter() - start) / 50


def first_task_cost(placement: parallel.Placement) -> float:
    """Mean over worker processes of (first task - mean of its later tasks), seconds."""
    extra = [times[0] - statistics.mean(times[1:]) for times in placement.task_s.values() if len(times) > 1]
    return statistics.mean(extra) if extra else 0.0


def _warm(seconds: float) -> int:
    """Holds a pool process for a moment, so that every process of the pool gets one and loads the code."""
    time.sleep(seconds)
    return os.getpid()


def plain_processes(task: EvalTask, workers: int) -> float:
    """Wall seconds of the task's episodes cut into `workers` equal ranges, one plain process each."""
    ranges = parallel.spans(len(task.episodes), math.ceil(len(task.episodes) / workers))
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        list(pool.map(_warm, [1.0] * workers))
        list(pool.map(task, [(0, 0)] * workers))  # imports and compiled kernels loaded in every process
        start = time.perf_counter()
        list(pool.map(task, ranges))
        return time.perf_counter() - start


def forecast(episodes: int, cores: int, c: float, o: float, startup_s: float) -> dict[str, float]:
    if cores == 1:
        return {"chunk": episodes, "wall_s": episodes * c, "overhead_share": 0.0}
    k = parallel.chunk_size(episodes, cores, c, overhead_s=o)
    tasks = math.ceil(episodes / k)
    wall = startup_s + (episodes * c + tasks * o) / cores + k * c
    return {"chunk": k, "wall_s": wall, "overhead_share": tasks * o / (episodes * c)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mission", default="paper-cond2")
    ap.add_argument("--policy", default="pursuit")
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--overhead-tasks", type=int, default=2000)
    ap.add_argument("--forecast", type=int, default=10_000, help="episodes of the wall-time forecast")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    m = mission_mod.load(args.mission)
    task = EvalTask(m, "jsbsim", make_policy(args.policy, m), draw_episodes(rng(args.seed, "episodes"), args.episodes),
                    args.seed)
    load_before = os.getloadavg()

    serial, _ = run_evaluation(task, parallel.Workers(1))
    c = serial.wall_s / args.episodes
    print(f"workers 1 (in-process): {serial.wall_s:.1f} s, {c:.3f} s per episode", file=sys.stderr)

    started = time.perf_counter()
    with parallel.Runner(parallel.Workers(args.workers)) as runner:
        t0 = time.perf_counter()
        parts, first = [], 0.0
        for part in stream(task, runner):
            parts.append(part)
            first = first or time.perf_counter() - t0
        wall = time.perf_counter() - t0
        spread = Evaluation.concat(parts, wall)
        placement, runner.placement = runner.placement, parallel.Placement()
        o_pipelined, o_alone = overhead_per_task(runner, task, args.overhead_tasks)
    total = time.perf_counter() - started
    ceiling_s = plain_processes(task, args.workers)
    ceiling = serial.wall_s / ceiling_s
    same = bool(np.array_equal(serial.outcomes, spread.outcomes) and np.array_equal(serial.steps, spread.steps))
    warm = first_task_cost(placement)
    cold = first - c  # the first result waits for a fresh worker to import the code, then for one episode
    chunk = parallel.chunk_size(args.episodes, args.workers, EPISODE_S["jsbsim"])
    print(f"workers {args.workers}: {wall:.1f} s after a Ray start-up of {runner.startup_s:.2f} s "
          f"({placement.tasks} tasks of {chunk} episode(s)); speedup {serial.wall_s / wall:.2f}x "
          f"({serial.wall_s / (wall + runner.startup_s):.2f}x with the start-up); identical outcomes: {same}",
          file=sys.stderr)
    inside = placement.busy_s / args.episodes
    busy = placement.busy_s / (args.workers * wall)
    print(f"the workers ran episodes {100 * busy:.1f} % of the time; an episode took {inside:.3f} s inside a "
          f"worker (in-process: {c:.3f} s): more means the cores were shared with other load", file=sys.stderr)
    print(f"Ray per task: {1e3 * o_pipelined:.2f} ms pipelined, {1e3 * o_alone:.2f} ms one at a time; "
          f"first result after {first:.2f} s ({cold:.2f} s more than an episode: a fresh worker loading the "
          f"code); a worker's first task runs {warm:.2f} s longer than its others", file=sys.stderr)
    print(f"the machine's ceiling: {args.workers} plain processes (no Ray) side by side took {ceiling_s:.1f} s, "
          f"{ceiling:.2f}x the serial run; Ray reached {serial.wall_s / wall / ceiling:.0%} of it", file=sys.stderr)
    startup = runner.startup_s + max(cold, 0.0) + max(warm, 0.0)
    table = {str(w): forecast(args.forecast, w, c, o_pipelined, startup) for w in CORES}
    for w, row in table.items():
        print(f"forecast {args.forecast} episodes on {w:>2} cores: {row['wall_s'] / 60:7.1f} min "
              f"(chunk {row['chunk']}, Ray overhead {100 * row['overhead_share']:.2f} % of the work)",
              file=sys.stderr)
    load_after = os.getloadavg()
    print(f"load average before / after: {load_before[0]:.2f} / {load_after[0]:.2f} on {os.cpu_count()} cores",
          file=sys.stderr)
    if args.json:
        print(json.dumps({
            "mission": m.name, "policy": args.policy, "episodes": args.episodes, "workers": args.workers,
            "serial_s": round(serial.wall_s, 2), "per_episode_s": round(c, 4), "parallel_s": round(wall, 2),
            "ray_startup_s": round(runner.startup_s, 2), "speedup": round(serial.wall_s / wall, 3),
            "speedup_with_startup": round(serial.wall_s / (wall + runner.startup_s), 3), "identical": same,
            "plain_processes_s": round(ceiling_s, 2), "ceiling_speedup": round(ceiling, 3),
            "share_of_ceiling": round(serial.wall_s / wall / ceiling, 3),
            "tasks": placement.tasks, "chunk": chunk, "first_task_extra_s": round(warm, 3),
            "first_result_s": round(first, 3), "worker_cold_start_s": round(cold, 3),
            "per_episode_in_worker_s": round(inside, 4), "worker_busy_share": round(busy, 4),
            "overhead_per_task_ms": {"pipelined": round(1e3 * o_pipelined, 3), "alone": round(1e3 * o_alone, 3)},
            "forecast": {"episodes": args.forecast, "cores": table}, "wall_total_s": round(total, 1),
            "load_average": {"before": load_before[0], "after": load_after[0], "cores": os.cpu_count()},
        }))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
