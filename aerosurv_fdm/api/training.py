"""Training, runs and sweeps: what `aerosurv train`, `run` and `sweep` do, as functions."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm.mission import Mission
from aerosurv_fdm.parallel import Workers

if TYPE_CHECKING:
    from aerosurv_fdm.learn.registry import LearnerTrainer
    from aerosurv_fdm.parallel import Ticker
    from aerosurv_fdm.pipeline import RunResult, Trained, TrainingProgress
    from aerosurv_fdm.sweep import Run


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


def make_evader_trainer(mission: Mission, run_dir: str | Path, against: str, *, episodes: int | None = None,
                        progress: TrainingProgress | None = None, greedy: bool = False,
                        if_blocked: str = "either") -> Any:
    """The trainer of a best-response evader (the UFV as a learner, `learn.evader`) against the fixed team
    `against` (any --policy spec; `greedy`: its argmax actions, as `evaluate --greedy` flies it) into
    `run_dir`: `run(resume)` -> TrainingSummary. `if_blocked` ('either', 'leave', 'stay'): what the evader
    prefers where it cannot get through (`evasion.reward`; 'either': the reward for arrival alone)."""
    from aerosurv_fdm.learn.evader import EvaderConfig, EvaderTrainer
    from aerosurv_fdm.policies.resolve import make_policy

    return EvaderTrainer(mission, Path(run_dir), f"{against} (greedy)" if greedy else against,
                         make_policy(against, mission, greedy=greedy), episodes=episodes, progress=progress,
                         config=EvaderConfig(if_blocked=if_blocked))


def make_pool_trainer(mission: Mission, run_dir: str | Path, *, progress: TrainingProgress | None = None,
                      device: str = "cpu") -> Any:
    """The trainer of a MAPPO team against a growing pool of evaders (`learn.pool`, the mission's `pool:`
    schedule) into `run_dir`: `run(resume)` -> TrainingSummary of the team."""
    from aerosurv_fdm.learn.pool import PoolTrainer

    return PoolTrainer(mission, Path(run_dir), progress=progress, device=device)


# training, runs and sweeps --------------------------------------------------------------------------------
# What `aerosurv train`, `run` and `sweep` do, as functions: the commands call these and nothing below them.

def learner_names() -> tuple[str, ...]:
    """The registered learners (`--learner` choices): 'psev', 'mappo', and any added to `learn.registry`."""
    return tuple(learners())


def learners() -> dict[str, str]:
    """Every registered learner's name and what it is, in registration order."""
    from aerosurv_fdm.learn import registry

    return {name: registry.get(name).description for name in registry.names()}


def tie_breaks() -> tuple[str, ...]:
    """What a learned evader may prefer where it cannot get through (`--if-blocked` choices)."""
    from aerosurv_fdm.evasion.reward import IF_BLOCKED

    return tuple(IF_BLOCKED)


def opponent_choices() -> tuple[str, ...]:
    """Whom a team may train against (`--opponents` choices): force-law, pool."""
    from aerosurv_fdm.learn.pool_config import OPPONENTS

    return OPPONENTS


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
