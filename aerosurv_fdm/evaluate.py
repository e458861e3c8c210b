"""Running a policy on a world for many seeded episodes and summarising the outcomes.

Why: one loop serves every backend and every policy, so backends and policies are compared
on exactly the same episodes and with the same counting.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from aerosurv_fdm.policies import Policy
from aerosurv_fdm.progress import Progress
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes, Outcome, Truth, World
from aerosurv_fdm.world.episodes import decision_uniforms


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
    outcomes: np.ndarray
    steps: np.ndarray
    wall_s: float
    trajectories: list[Trajectory] = field(default_factory=list)

    def rates(self) -> dict[str, float]:
        counts = np.bincount(self.outcomes, minlength=len(Outcome)) / max(len(self.outcomes), 1)
        return {f"{o.name.lower()}_rate": float(counts[o]) for o in Outcome if o != Outcome.RUNNING}

    def summary(self) -> dict[str, float | int]:
        n = len(self.outcomes)
        return {
            "episodes": n,
            **self.rates(),
            "mean_steps": float(self.steps.mean()) if n else 0.0,
            "wall_s": round(self.wall_s, 4),
            "episodes_per_s": round(n / self.wall_s, 1) if self.wall_s > 0 else 0.0,
        }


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
    progress: Progress | None = None,
    on_step: StepHook | None = None,
) -> EvalResult:
    """Fly every episode to its end, `batch` at a time; keep the first `record` trajectories.

    The policy's random numbers come from (seed, episode index, step, searcher), so the outcome of
    an episode does not depend on `batch` or on which other episodes run beside it. `on_step`
    receives the offset `lo` of the batch in `episodes`, the world, its truth and the actions taken.
    """
    start = time.perf_counter()
    outcomes = np.empty(len(episodes), dtype=np.int8)
    steps = np.empty(len(episodes), dtype=np.int64)
    trajectories: list[Trajectory] = []
    for lo in range(0, len(episodes), batch):
        world = make_world()
        chunk = episodes.take(slice(lo, lo + batch))
        truth = world.reset(chunk)
        if on_step:
            on_step(lo, world, truth, None)
        keep = max(0, min(record - lo, len(truth.t)))
        history: list = []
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
        outcomes[lo:lo + len(truth.t)] = truth.outcome
        steps[lo:lo + len(truth.t)] = truth.t
        trajectories += _trajectories(history, truth, keep)
    return EvalResult(outcomes, steps, time.perf_counter() - start, trajectories)
