"""Evaluation: a policy scored on seeded episodes of either world, in this process or on Ray."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.api.missions import default_seed, make_policy
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.parallel import Workers
from aerosurv_fdm.results import FLIGHT_FIELDS, Evaluation, Flight

if TYPE_CHECKING:
    from aerosurv_fdm.evasion.world import Evader
    from aerosurv_fdm.parallel import Ticker
    from aerosurv_fdm.policies import Policy


# --- evaluation ------------------------------------------------------------------------------------------------


def evaluate_policy(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1000, seed: int | None = None,
                    backend: str = "kinematic", record: int = 0, workers: int | Workers = 1, greedy: bool = False,
                    chunk: int | None = None, progress: Ticker | None = None,
                    ufv_policy: Evader | str | Path | None = None) -> Evaluation:
    """Outcome rates of a policy (an object or a `make_policy` spec) on `episodes` seeded episodes.

    The episodes of a seed (default: the mission's held-out seed, `default_seed`) are the same for every
    policy and backend; `record` keeps the trajectories of the first few; `workers` > 1 spreads the
    episodes over Ray, `chunk` at a time (the same outcomes, episode for episode); `progress` counts them.
    `ufv_policy` (a trained evader's run folder or checkpoint, `aerosurv train --side ufv`) flies the UFV
    instead of the paper's force law.
    """
    name = str(policy) if isinstance(policy, (str, Path)) else type(policy).__name__
    workers = workers if isinstance(workers, Workers) else Workers(workers)
    seed = default_seed(mission, seed)
    result, runner = _run(mission, policy, backend, episodes, seed, record, workers, None, greedy, chunk, progress,
                          ufv_policy)
    if workers.uses_ray:
        result = dataclasses.replace(result, ray={"workers": workers.count, "address": workers.address or "local",
                                                  "startup_s": round(runner.startup_s, 3),
                                                  **runner.placement.summary()})
    return result.labelled(mission.name, name, backend, seed)


def make_evader(spec: Evader | str | Path | None) -> Evader | None:
    """A trained evader from its run folder or checkpoint (an object is kept; None: the force law).
    A team's checkpoint or folder, or a corrupt file: CheckpointError (one line)."""
    if spec is None or not isinstance(spec, (str, Path)):
        return spec
    from aerosurv_fdm.learn.evader_policy import load_evader  # torch only when it is used

    return load_evader(spec)


def write_per_episode(path: str | Path, result: Evaluation) -> Path:
    """One CSV row per episode (episode, outcome, steps), in episode order: what two runs are compared by."""
    from aerosurv_fdm.evaluate import write_per_episode as write

    return write(Path(path), result)


def draw_evaluation(result: Evaluation, mission: Mission, out: str | Path, title: str) -> list[Path]:
    """A PNG of every recorded trajectory of `result` in `out` (named <backend>-<policy>-episodeNNN.png)."""
    from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

    return plot_trajectories(list(result.trajectories), mission.detection.radius_km, Path(out),
                             f"{result.backend}-{result.policy}", title=title)


def fly(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1, seed: int | None = None,
        workers: int = 1, ufv_policy: Evader | str | Path | None = None) -> list[Flight]:
    """Fly the first `episodes` seeded episodes (those of `evaluate_policy`) in JSBSim; log every aircraft.
    `ufv_policy`: a trained evader instead of the force law (as in `evaluate_policy`)."""
    from aerosurv_fdm.recorders import FlightLog
    from aerosurv_fdm.results import outcome_name

    result, _ = _run(mission, policy, "jsbsim", episodes, default_seed(mission, seed), episodes, Workers(workers),
                     FlightLog, ufv_policy=ufv_policy)
    flights = []
    for e, (rows, trajectory) in enumerate(zip(result.records, result.trajectories)):
        columns = {f: np.array([[s[f] for s in searcher] for searcher in rows]) for f in FLIGHT_FIELDS}
        flights.append(Flight(episode=e, outcome=outcome_name(int(result.outcomes[e])), steps=int(result.steps[e]),
                              t_s=np.array([s["t_s"] for s in rows[0]]), trajectory=trajectory, **columns))
    return flights


def _run(mission: Mission, policy: Policy | str | Path, backend: str, episodes: int, seed: int, record: int,
         workers: Workers, recorder: Any, greedy: bool = False, chunk: int | None = None,
         progress: Ticker | None = None, ufv_policy: Evader | str | Path | None = None) -> tuple[Evaluation, Any]:
    """One seeded evaluation through `EvalTask`, in this process or on Ray workers; the result and its runner."""
    from aerosurv_fdm import evaluate
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    if isinstance(policy, (str, Path)):
        policy = make_policy(policy, mission, greedy=greedy)
    task = evaluate.EvalTask(mission, backend, policy, draw_episodes(rng(seed, "episodes"), episodes, seed), seed,
                             record=record, recorder=recorder, ufv_policy=make_evader(ufv_policy))
    return evaluate.run(task, workers, chunk, progress)
