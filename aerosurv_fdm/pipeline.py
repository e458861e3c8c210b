"""The main job (`aerosurv run`) as a library function: train, evaluate beside the baselines, fly, draw.

Why a function: a notebook, a sweep or a test runs the same job the CLI does and reads typed results
instead of parsing text. The learner is a step of its own (`Learner`): any learner that trains a mission
into a run folder and hands back a policy plugs in; by default it is the one the mission's
`training.learner` names in `learn.registry` (PSw/EV or MAPPO). Every evaluation is an
`evaluate.EvalTask`, so it runs in this process or on Ray workers alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from aerosurv_fdm import evaluate, parallel, seeds
from aerosurv_fdm.learn import registry
from aerosurv_fdm.learn.registry import TrainingProgress
from aerosurv_fdm.learn.report import plot_curve
from aerosurv_fdm.learn.run_folder import CURVE_FILE, TrainingSummary, default_run_dir, read_metrics
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.results import Evaluation
from aerosurv_fdm.world.episodes import draw_episodes, rng

__all__ = ["Learner", "RunResult", "Trained", "TrainingProgress", "run_pipeline", "train"]


@dataclass(frozen=True)
class Trained:
    """What a learner step hands back: its summary and the policy it learnt."""

    summary: TrainingSummary
    policy: Policy


class Learner(Protocol):
    """Train `mission` into `run_dir`, continuing what the folder already holds, and return the policy."""

    def __call__(self, mission: Mission, run_dir: Path, episodes: int | None,
                 progress: TrainingProgress | None) -> Trained: ...


def train(mission: Mission, run_dir: Path, episodes: int | None = None, progress: TrainingProgress | None = None,
          resume: bool = True, learner: str | None = None, **options: Any) -> Trained:
    """Train with the registered learner `learner` (default: the mission's `training.learner`), resuming the
    folder's run unless `resume` is False; its policy is the one it is evaluated as (MAPPO's greedy)."""
    spec = registry.get(learner or mission.training.learner)
    trainer = spec.build(mission, run_dir, episodes, progress, **options)
    summary = trainer.run(resume=resume)
    return Trained(summary, trainer.policy(greedy=spec.greedy_eval))


@dataclass(frozen=True)
class RunResult:
    """Everything `run_pipeline` produced."""

    mission: str
    seed: int
    run_dir: Path
    training: TrainingSummary
    eval_seed: int  # root seed of the evaluation episodes (seeds.held_out: none seen in training)
    evaluations: dict[str, Evaluation]  # "trained" and every baseline, on the same episodes
    flights: Evaluation | None  # the trained policy on the first evaluation episodes, in JSBSim
    pictures: tuple[Path, ...]
    learning_curve: Path | None

    def to_dict(self) -> dict[str, Any]:
        flights = None if self.flights is None else {
            "outcomes": self.flights.outcome_names, "steps": self.flights.steps.tolist(),
            "wall_s": round(self.flights.wall_s, 2)}
        return {"mission": self.mission, "seed": self.seed, "training": self.training.to_dict(),
                "eval_seed": self.eval_seed, "evaluation": {k: v.to_dict() for k, v in self.evaluations.items()},
                "jsbsim": flights, "pictures": [str(p) for p in self.pictures],
                "learning_curve": None if self.learning_curve is None else str(self.learning_curve),
                "out": str(self.run_dir)}


def run_pipeline(mission: Mission, run_dir: Path | None = None, *, episodes: int | None = None,
                 eval_episodes: int = 5000, plot_episodes: int = 3, fly_episodes: int = 2,
                 learner: Learner | None = None, progress: TrainingProgress | None = None,
                 workers: parallel.Workers | None = None) -> RunResult:
    """Train (or resume) `mission` into `run_dir`, evaluate the result beside the baselines on held-out
    seeded episodes, fly the first `fly_episodes` of them in JSBSim and draw the first `plot_episodes` of each.

    `run_dir` defaults to runs/<mission>__s<seed>; `episodes` to the mission's plan; `learner` to the one the
    mission's `training.learner` names; `workers` (default: this process) runs every evaluation, Ray included.
    """
    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(mission)
    trained = (learner or train)(mission, run_dir, episodes, progress)
    eval_seed = seeds.held_out(mission.seed)
    episode_set = draw_episodes(rng(eval_seed, "episodes"), eval_episodes, eval_seed)
    policies: dict[str, Policy] = {"trained": trained.policy, **{n: cls(mission) for n, cls in BASELINES.items()}}
    workers = workers or parallel.Workers(1)

    def on(runner: parallel.Runner, backend: str, name: str, count: int) -> Evaluation:
        task = evaluate.EvalTask(mission, backend, policies[name], episode_set.take(slice(0, count)), eval_seed,
                                 record=plot_episodes if backend == "kinematic" else count)
        return Evaluation.of(evaluate.collect(task, runner), mission.name, name, backend, eval_seed)

    with parallel.Runner(workers) as runner:  # one Ray session for every evaluation (a start costs seconds)
        evaluations = {name: on(runner, "kinematic", name, eval_episodes) for name in policies}
        flights = on(runner, "jsbsim", "trained", min(fly_episodes, eval_episodes)) if fly_episodes else None
    pictures = _draw(mission, run_dir / "episodes", evaluations, flights) if plot_episodes or flights else ()
    curve = run_dir / CURVE_FILE
    if curve.is_file():  # redrawn with the baselines' success on the same evaluation, so the gap is in sight
        plot_curve(curve, read_metrics(run_dir),
                   f"{mission.name}, seed {mission.seed}: {mission.training.learner} against the baselines",
                   {name: ev.success_rate for name, ev in evaluations.items() if name != "trained"})
    return RunResult(mission=mission.name, seed=mission.seed, run_dir=run_dir, training=trained.summary,
                     eval_seed=eval_seed, evaluations=evaluations, flights=flights, pictures=pictures,
                     learning_curve=curve if curve.is_file() else None)


def _draw(mission: Mission, folder: Path, evaluations: dict[str, Evaluation],
          flights: Evaluation | None) -> tuple[Path, ...]:
    from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

    shown = [(name, "kinematic", ev) for name, ev in evaluations.items()]
    shown += [("jsbsim", "JSBSim", flights)] if flights is not None else []
    pictures: list[Path] = []
    for prefix, backend, ev in shown:
        pictures += plot_trajectories(list(ev.trajectories), mission.detection.radius_km, folder, prefix,
                                      title=f"{mission.name}, {backend}, policy {ev.policy}")
    return tuple(pictures)
