"""Running a policy on a world for many seeded episodes and summarising the outcomes.

Why: one loop serves every backend and every policy, so backends and policies are compared
on exactly the same episodes and with the same counting. `EvalTask` cuts one evaluation into
chunks of episodes for `parallel.Runner`; every episode plays out the same in any chunk, so a
run over N workers gives the per-episode outcomes of the serial run.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import partial
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from aerosurv_fdm import parallel
from aerosurv_fdm.policies import Policy, start_episodes
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.base import Episodes, Outcome, Truth, World
from aerosurv_fdm.world.episodes import decision_uniforms
from aerosurv_fdm.world.jsbsim.errors import FlightError

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

FLIGHT_ERROR = -1  # outcome of an episode a FlightError stopped: counted, never dropped
BATCH = {"kinematic": 100_000, "jsbsim": 1}  # episodes per world: the kinematic kernels vectorise, JSBSim does not
# Seconds of one paper-cond2 episode (pursuit) on this 2-core machine: they set the chunk size.
# kinematic: tools/bench_world.py (283 000 episodes/s); jsbsim: tools/bench_jsbsim.py (1.08 s mean).
EPISODE_S = {"kinematic": 3.5e-6, "jsbsim": 1.1}


def outcome_name(code: int) -> str:
    """`success`, `reached`, `escaped`, `timeout`, `running` or `flight_error`."""
    return "flight_error" if code == FLIGHT_ERROR else Outcome(code).name.lower()


@dataclass
class Trajectory:
    """One episode's flight: positions per decision step (index 0 = start)."""

    searcher_xy: np.ndarray  # (T+1, n, 2)
    ufv_xy: np.ndarray  # (T+1, 2)
    entry_xy: np.ndarray
    dest_xy: np.ndarray
    outcome: int
    radius_km: float


@dataclass
class EvalResult:
    """Per-episode outcomes (FLIGHT_ERROR for a flight that failed) and steps, in episode order."""

    outcomes: np.ndarray
    steps: np.ndarray
    wall_s: float
    trajectories: list[Trajectory] = field(default_factory=list)
    errors: dict[int, str] = field(default_factory=dict)  # episode index -> FlightError message
    records: list[Any] = field(default_factory=list)  # one per episode, from an EvalTask's recorder

    def rates(self) -> dict[str, float]:
        n = max(len(self.outcomes), 1)
        rates = {f"{o.name.lower()}_rate": float(np.sum(self.outcomes == o)) / n for o in Outcome
                 if o != Outcome.RUNNING}
        return {**rates, "flight_error_rate": float(np.sum(self.outcomes == FLIGHT_ERROR)) / n}

    def summary(self) -> dict[str, float | int]:
        n = len(self.outcomes)
        return {
            "episodes": n,
            **self.rates(),
            "mean_steps": float(self.steps.mean()) if n else 0.0,
            "wall_s": round(self.wall_s, 4),
            "episodes_per_s": round(n / self.wall_s, 1) if self.wall_s > 0 else 0.0,
        }

    @classmethod
    def concat(cls, parts: list[EvalResult], wall_s: float) -> EvalResult:
        """The results of consecutive chunks as one run."""
        if not parts:
            return cls(np.empty(0, np.int8), np.empty(0, np.int64), wall_s)
        return cls(np.concatenate([p.outcomes for p in parts]), np.concatenate([p.steps for p in parts]), wall_s,
                   [t for p in parts for t in p.trajectories], {k: v for p in parts for k, v in p.errors.items()},
                   [r for p in parts for r in p.records])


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
) -> EvalResult:
    """Fly every episode to its end, `batch` at a time; keep the first `record` trajectories.

    The policy's random numbers come from (seed, episode index, step, searcher), so the outcome of
    an episode does not depend on `batch` or on which other episodes run beside it. `on_step`
    receives the offset `lo` of the batch in `episodes`, the world, its truth and the actions taken.
    A FlightError ends its batch: the episodes still flying get FLIGHT_ERROR and the message is kept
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
                outcomes[lo:hi], steps[lo:hi] = FLIGHT_ERROR, 0
                continue
            truth.outcome[stopped] = FLIGHT_ERROR
        outcomes[lo:hi] = truth.outcome
        steps[lo:hi] = truth.t
        trajectories += _trajectories(history, truth, keep)
    return EvalResult(outcomes, steps, time.perf_counter() - start, trajectories, errors)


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

    def __call__(self, span: tuple[int, int], progress: parallel.Ticker | None = None) -> EvalResult:
        lo, hi = span
        recorder = self.recorder() if self.recorder else None
        result = evaluate(partial(make_world, self.mission, self.backend), self.policy,
                          Sentinel.for_mission(self.mission), self.episodes.take(slice(lo, hi)), self.seed,
                          batch=BATCH[self.backend], record=max(0, min(self.record - lo, hi - lo)),
                          progress=progress, on_step=recorder)
        if recorder is not None:
            result.records = recorder.episodes()
        return result


def stream(task: EvalTask, runner: parallel.Runner, chunk: int | None = None,
           progress: parallel.Ticker | None = None) -> Iterator[EvalResult]:
    """The task's results chunk by chunk, in episode order, as the runner's workers finish them.

    `chunk` (episodes per task) defaults to the smallest that keeps Ray's overhead under 5 % of the
    work, from the backend's cost per episode; in-process it is the whole run.
    """
    total = len(task.episodes)
    size = chunk or parallel.chunk_size(total, runner.workers.count, EPISODE_S[task.backend])
    ranges = parallel.spans(total, size)
    return runner.map(task, ranges, [hi - lo for lo, hi in ranges], progress)


def run(task: EvalTask, workers: parallel.Workers, chunk: int | None = None,
        progress: parallel.Ticker | None = None) -> tuple[EvalResult, parallel.Runner]:
    """The whole evaluation on `workers`, as one result (wall time includes Ray's start-up)."""
    start = time.perf_counter()
    with parallel.Runner(workers) as runner:
        parts = list(stream(task, runner, chunk, progress))
    return EvalResult.concat(parts, time.perf_counter() - start), runner
