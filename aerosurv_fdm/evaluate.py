"""Running a policy on a world for many seeded episodes and summarising the outcomes.

Why: one loop serves every backend and every policy, so backends and policies are compared
on exactly the same episodes and with the same counting. `EvalTask` cuts one evaluation into
chunks of episodes for `parallel.Runner`; every episode plays out the same in any chunk, so a
run over N workers gives the per-episode outcomes of the serial run.
"""

from __future__ import annotations

import csv
import dataclasses
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from aerosurv_fdm import parallel
from aerosurv_fdm.evasion.world import Evader, evaded
from aerosurv_fdm.policies import Policy, start_episodes
from aerosurv_fdm.results import EvalResult, Evaluation, Trajectory, outcome_name
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.base import Episodes, Outcome, Truth, World
from aerosurv_fdm.world.episodes import decision_uniforms
from aerosurv_fdm.world.jsbsim.errors import FlightError

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

# EvalResult, Trajectory and outcome_name live in results.py; they are named here for older imports.
__all__ = ["BATCH", "EPISODE_S", "EvalResult", "EvalTask", "Evaluation", "Recorder", "StepHook", "Trajectory",
           "collect", "evaluate", "outcome_name", "run", "stream", "write_per_episode"]

BATCH = {"kinematic": 100_000, "jsbsim": 1}  # episodes per world: the kinematic kernels vectorise, JSBSim does not
# Seconds of one paper-cond2 episode (pursuit) on a 2-core machine: they set the chunk size for Ray, where
# only their order of magnitude matters. kinematic: tools/bench_world.py; jsbsim: tools/bench_jsbsim.py.
EPISODE_S = {"kinematic": 3.5e-6, "jsbsim": 1.1}


def _record(history: list[tuple[np.ndarray, np.ndarray]], truth: Truth, k: int) -> None:
    history.append((truth.searcher_xy[:k].copy(), truth.ufv_xy[:k].copy()))


def _trajectories(history: list, truth: Truth, k: int) -> list[Trajectory]:
    out = []
    for e in range(min(k, len(truth.t))):
        steps = int(truth.t[e]) + 1
        out.append(Trajectory(
            searcher_xy=np.stack([h[0][e] for h in history[:steps]]),
            ufv_xy=np.stack([h[1][e] for h in history[:steps]]),
            entry_xy=truth.entry_xy[e].copy(), dest_xy=truth.dest_xy[e].copy(),
            outcome=int(truth.outcome[e]), radius_km=truth.radius_km,
        ))
    return out


class StepHook(Protocol):
    """Called after `reset` (actions None) and after every step of a batch: logging, flight records."""

    def __call__(self, lo: int, world: World, truth: Truth, actions: np.ndarray | None) -> None: ...


def evaluate(
    make_world: Callable[[], World],
    policy: Policy,
    sentinel: Sentinel,
    episodes: Episodes,
    seed: int,
    batch: int = 100_000,
    record: int = 0,
    progress: parallel.Ticker | None = None,
    on_step: StepHook | None = None,
) -> Evaluation:
    """Fly every episode to its end, `batch` at a time; keep the first `record` trajectories.

    The policy's random numbers come from (seed, episode index, step, searcher), so the outcome of
    an episode does not depend on `batch` or on which other episodes run beside it. `on_step`
    receives the offset `lo` of the batch in `episodes`, the world, its truth and the actions taken.
    A FlightError ends its batch: the episodes still flying get Outcome.FLIGHT_ERROR and the message is kept
    in `errors`, and the evaluation goes on with the next batch.
    """
    start = time.perf_counter()
    outcomes = np.empty(len(episodes), dtype=np.int8)
    steps = np.empty(len(episodes), dtype=np.int64)
    trajectories: list[Trajectory] = []
    errors: dict[int, str] = {}
    for lo in range(0, len(episodes), batch):
        chunk = episodes.take(slice(lo, lo + batch))
        hi = lo + len(chunk)
        keep = max(0, min(record - lo, len(chunk)))
        history: list = []
        world = truth = None
        try:
            world = make_world()
            truth = world.reset(chunk)
            start_episodes(policy, np.ones(len(chunk), dtype=bool))
            if on_step:
                on_step(lo, world, truth, None)
            _record(history, truth, keep)
            n = truth.searcher_heading.shape[1]
            while truth.running.any():
                actions = policy.act(sentinel.observe(truth), decision_uniforms(seed, chunk.index, truth.t, n))
                truth = world.step(actions)
                if on_step:
                    on_step(lo, world, truth, actions)
                _record(history, truth, keep)
                if progress:
                    progress.update(lo + int((~truth.running).sum()))
        except FlightError as exc:
            truth = getattr(world, "truth", None) or truth  # where the flight stopped
            stopped = np.ones(len(chunk), bool) if truth is None else truth.running
            errors.update({int(i): str(exc) for i in chunk.index[stopped]})
            if truth is None:
                outcomes[lo:hi], steps[lo:hi] = Outcome.FLIGHT_ERROR, 0
                continue
            truth.outcome[stopped] = Outcome.FLIGHT_ERROR
        outcomes[lo:hi] = truth.outcome
        steps[lo:hi] = truth.t
        trajectories += _trajectories(history, truth, keep)
    return Evaluation(outcomes, steps, time.perf_counter() - start, tuple(trajectories), errors)


class Recorder(StepHook, Protocol):
    """A step hook that also hands back what it collected: one item per episode, in episode order."""

    def episodes(self) -> list[Any]: ...


@dataclass(frozen=True)
class EvalTask:
    """One evaluation as a `parallel.Task` over [lo, hi) ranges of `episodes`.

    Everything a worker needs is in here and resolved (no file paths), so the same task runs in this
    process or on any node of a cluster. `record` keeps the trajectories of the run's first `record`
    episodes; `recorder`, if given, is built per chunk and its per-episode items go to `records`.
    """

    mission: Mission
    backend: str
    policy: Policy
    episodes: Episodes
    seed: int
    record: int = 0
    recorder: Callable[[], Recorder] | None = None
    ufv_policy: Evader | None = None  # a trained evader flying the UFV instead of the force law

    def __call__(self, span: tuple[int, int], progress: parallel.Ticker | None = None) -> Evaluation:
        lo, hi = span
        recorder = self.recorder() if self.recorder else None
        result = evaluate(evaded(partial(make_world, self.mission, self.backend), self.ufv_policy), self.policy,
                          Sentinel.for_mission(self.mission), self.episodes.take(slice(lo, hi)), self.seed,
                          batch=BATCH[self.backend], record=max(0, min(self.record - lo, hi - lo)),
                          progress=progress, on_step=recorder)
        return result if recorder is None else dataclasses.replace(result, records=tuple(recorder.episodes()))


def stream(task: EvalTask, runner: parallel.Runner, chunk: int | None = None,
           progress: parallel.Ticker | None = None) -> Iterator[Evaluation]:
    """The task's results chunk by chunk, in episode order, as the runner's workers finish them.

    `chunk` (episodes per task) defaults to the smallest that keeps Ray's overhead under 5 % of the
    work, from the backend's cost per episode; in-process it is the whole run.
    """
    total = len(task.episodes)
    size = chunk or parallel.chunk_size(total, runner.workers.count, EPISODE_S[task.backend])
    ranges = parallel.spans(total, size)
    return runner.map(task, ranges, [hi - lo for lo, hi in ranges], progress)


def collect(task: EvalTask, runner: parallel.Runner, chunk: int | None = None,
            progress: parallel.Ticker | None = None) -> Evaluation:
    """The whole evaluation on a runner already open (several evaluations share one Ray session), as one result."""
    start = time.perf_counter()
    return Evaluation.concat(list(stream(task, runner, chunk, progress)), time.perf_counter() - start)


def run(task: EvalTask, workers: parallel.Workers, chunk: int | None = None,
        progress: parallel.Ticker | None = None) -> tuple[Evaluation, parallel.Runner]:
    """The whole evaluation on `workers`, as one result (wall time includes Ray's start-up)."""
    start = time.perf_counter()
    with parallel.Runner(workers) as runner:
        result = collect(task, runner, chunk, progress)
    return dataclasses.replace(result, wall_s=time.perf_counter() - start), runner


def write_per_episode(path: Path, result: Evaluation) -> Path:
    """One row per episode, in episode order: the record two runs (or two clusters) can be compared by."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        rows = csv.writer(fh)
        rows.writerow(("episode", "outcome", "steps"))
        rows.writerows((e, outcome_name(int(o)), int(t)) for e, (o, t) in enumerate(zip(result.outcomes, result.steps)))
    return path
