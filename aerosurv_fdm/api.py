"""The library's front door: load a mission, make a world and a policy, train, evaluate, fly, or run the whole job.

Why: everything the CLI does is reachable from Python with typed results (dataclasses with attributes and
`to_dict()`), so a notebook or another program never parses command output. Heavy parts (numba kernels,
matplotlib, JSBSim, torch) load only when a function that needs them is called.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.results import FLIGHT_FIELDS, Evaluation, Flight

if TYPE_CHECKING:
    from aerosurv_fdm.evaluate import EvalResult
    from aerosurv_fdm.learn.registry import LearnerTrainer
    from aerosurv_fdm.parallel import Ticker, Workers
    from aerosurv_fdm.pipeline import RunResult, Trained, TrainingProgress
    from aerosurv_fdm.policies import Policy
    from aerosurv_fdm.sweep import Run
    from aerosurv_fdm.world.base import World


def load_mission(source: str | Path | None = None,
                 overrides: Mapping[str, Any] | Iterable[str] = ()) -> Mission:
    """A mission from a preset name ('paper-cond2'), a YAML path, or None for the quick start's.

    `overrides` change fields as `--set` does: {"ufv.far_field": "continuous"} or ["ufv.far_field=continuous"].
    A wrong field raises MissionError naming the field, the file or override, and what was expected.
    """
    if isinstance(overrides, Mapping):
        overrides = [f"{key}={json.dumps(value)}" for key, value in overrides.items()]
    return mission_mod.load(source, tuple(overrides))


def make_world(mission: Mission, backend: str = "kinematic", radius_km: float | None = None) -> World:
    """A world of `backend` ('kinematic' or 'jsbsim') for the mission; `reset(episodes)`, then `step(actions)`."""
    from aerosurv_fdm.world.backends import make_world as make

    return make(mission, backend, radius_km)


def make_policy(spec: str | Path, mission: Mission, greedy: bool = False) -> Policy:
    """'random', 'pursuit', 'intercept', or a trained run folder or checkpoint (PSw/EV or MAPPO)."""
    from aerosurv_fdm.policies.resolve import make_policy as make

    return make(str(spec), mission, greedy=greedy)


def train(mission: Mission, run_dir: str | Path | None = None, *, episodes: int | None = None,
          resume: bool = False, progress: TrainingProgress | None = None) -> Trained:
    """Train the mission's learner (`training.learner`: PSw/EV or MAPPO) into `run_dir`.

    `run_dir` defaults to runs/<mission>__s<seed>; `episodes` to the mission's plan; `resume` continues the
    folder's run (to the result an uninterrupted run gives). Returns the summary and the trained policy, the
    one `run_pipeline` evaluates.
    """
    from aerosurv_fdm.pipeline import train as train_learner

    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(mission)
    return train_learner(mission, run_dir, episodes, progress, resume=resume)


def evaluate_policy(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1000, seed: int | None = None,
                    backend: str = "kinematic", record: int = 0, workers: int = 1) -> Evaluation:
    """Outcome rates of a policy (an object or a `make_policy` spec) on `episodes` seeded episodes.

    The episodes of a seed (default: the mission's) are the same for every policy and backend; `record`
    keeps the trajectories of the first few; `workers` > 1 spreads the episodes over a local Ray instance
    (the same outcomes, episode for episode).
    """
    name = str(policy) if isinstance(policy, (str, Path)) else type(policy).__name__
    result = _run(mission, policy, backend, episodes, seed, record, workers, recorder=None)
    return Evaluation.of(result, mission.name, name, backend, mission.seed if seed is None else seed)


def fly(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1, seed: int | None = None,
        workers: int = 1) -> list[Flight]:
    """Fly the first `episodes` seeded episodes in JSBSim and log every aircraft at every sample."""
    from aerosurv_fdm.evaluate import outcome_name
    from aerosurv_fdm.recorders import FlightLog

    result = _run(mission, policy, "jsbsim", episodes, seed, episodes, workers, recorder=FlightLog)
    flights = []
    for e, (rows, trajectory) in enumerate(zip(result.records, result.trajectories)):
        columns = {f: np.array([[s[f] for s in searcher] for searcher in rows]) for f in FLIGHT_FIELDS}
        flights.append(Flight(episode=e, outcome=outcome_name(int(result.outcomes[e])), steps=int(result.steps[e]),
                              t_s=np.array([s["t_s"] for s in rows[0]]), trajectory=trajectory, **columns))
    return flights


def _run(mission: Mission, policy: Policy | str | Path, backend: str, episodes: int, seed: int | None,
         record: int, workers: int, recorder: Any) -> EvalResult:
    """One seeded evaluation through `EvalTask`, in this process or on `workers` Ray workers."""
    from aerosurv_fdm import evaluate, parallel
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    if isinstance(policy, (str, Path)):
        policy = make_policy(policy, mission)
    seed = mission.seed if seed is None else seed
    task = evaluate.EvalTask(mission, backend, policy, draw_episodes(rng(seed, "episodes"), episodes), seed,
                             record=record, recorder=recorder)
    return evaluate.run(task, parallel.Workers(workers))[0]


# training, runs and sweeps --------------------------------------------------------------------------------
# What `aerosurv train`, `run` and `sweep` do, as functions: the commands call these and nothing below them.

def learner_names() -> tuple[str, ...]:
    """The registered learners (`--learner` choices): 'psev', 'mappo', and any added to `learn.registry`."""
    return tuple(learners())


def learners() -> dict[str, str]:
    """Every registered learner's name and what it is, in registration order."""
    from aerosurv_fdm.learn import registry

    return {name: registry.get(name).description for name in registry.names()}


def training_devices() -> tuple[str, ...]:
    """Where a network learner may run (`--device` choices): auto, cpu, cuda."""
    from aerosurv_fdm.learn.mappo_config import DEVICES

    return DEVICES


def default_run_dir(mission: Mission) -> Path:
    """runs/<mission>__s<seed>: the run folder of a mission and seed unless told otherwise."""
    from aerosurv_fdm.learn.run_folder import default_run_dir as folder_of

    return folder_of(mission)


def with_seed(mission: Mission, seed: int | None) -> Mission:
    """The mission with its (training) root seed replaced; None keeps it."""
    from aerosurv_fdm.learn.run_folder import with_seed as replaced

    return replaced(mission, seed)


def make_trainer(mission: Mission, run_dir: str | Path, *, learner: str | None = None, episodes: int | None = None,
                 progress: TrainingProgress | None = None, device: str | None = None) -> LearnerTrainer:
    """The trainer of the registered `learner` (default: the mission's `training.learner`) into `run_dir`:
    `intro()` (a line to say first, or None), `run(resume)` -> TrainingSummary, then `policy(greedy)`."""
    from aerosurv_fdm.learn import registry

    spec = registry.get(learner or mission.training.learner)
    return spec.build(mission, Path(run_dir), episodes, progress, device=device)


def run_pipeline(mission: Mission, run_dir: str | Path | None = None, *, workers: Workers | None = None,
                 **options: Any) -> RunResult:
    """`aerosurv run`: train (resuming), evaluate beside the baselines, fly and draw; see `pipeline.run_pipeline`.
    `workers` (parallel.Workers) runs every evaluation on Ray workers like `aerosurv evaluate --workers`."""
    from aerosurv_fdm import pipeline

    return pipeline.run_pipeline(mission, None if run_dir is None else Path(run_dir), workers=workers, **options)


def plan_sweep(mission: str | Path, overrides: Iterable[str], seeds: str, grid: list[str], out: str | Path,
               episodes: int | None = None, eval_episodes: int = 5000) -> list[Run]:
    """Every (grid point, seed) run of a sweep (`seeds` as '1-5', `grid` as ['key=v1,v2']), validated up front."""
    from aerosurv_fdm import sweep

    return sweep.plan(mission, tuple(overrides), sweep.parse_seeds(seeds), sweep.parse_grid(grid), Path(out),
                      episodes, eval_episodes)


def run_sweep(runs: list[Run], workers: Workers, progress: Ticker | None = None) -> Iterator[dict[str, Any]]:
    """Train and evaluate every run (finished ones are read back), yielding each run's record in plan order."""
    from aerosurv_fdm import sweep

    return sweep.execute(runs, workers, progress)


def write_sweep_report(out: str | Path, runs: list[Run], records: list[dict[str, Any]], seeds: str,
                       grid: list[str], eval_episodes: int) -> tuple[dict[str, Any], str]:
    """The sweep's table (sweep.csv, sweep.json) and curves (learning_curves.png): (summary, printed text)."""
    from aerosurv_fdm import sweep

    return sweep.write_report(Path(out), runs, records, seeds, sweep.parse_grid(grid), eval_episodes)
