"""The main job (`aerosurv run`) as a library function: train, evaluate beside the baselines, fly, draw.

Why a function: a notebook, a sweep or a test runs the same job the CLI does and reads typed results
instead of parsing text. The learner is a step of its own (`Learner`): any learner that trains a mission
into a run folder and hands back a policy plugs in; the paper's PSw/EV is the default.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any, Protocol

from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.learn.report import plot_curve, read_metrics
from aerosurv_fdm.learn.trainer import Trainer, TrainingSummary, default_run_dir
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.results import Evaluation
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.episodes import draw_episodes, rng

TrainingProgress = Callable[[int, int, float], None]  # (episodes done, episodes planned, last block's success)


@dataclass(frozen=True)
class Trained:
    """What a learner step hands back: its summary and the policy it learnt."""

    summary: TrainingSummary
    policy: Policy


class Learner(Protocol):
    """Train `mission` into `run_dir`, continuing what the folder already holds, and return the policy."""

    def __call__(self, mission: Mission, run_dir: Path, episodes: int | None,
                 progress: TrainingProgress | None) -> Trained: ...


def psev(mission: Mission, run_dir: Path, episodes: int | None = None,
         progress: TrainingProgress | None = None, resume: bool = True) -> Trained:
    """The paper's learner: PSw/EV on the RBF network (resumes an interrupted or finished run folder)."""
    trainer = Trainer(mission, run_dir, episodes=episodes, progress=progress)
    summary = trainer.run(resume=resume)
    return Trained(summary, trainer.policy())


def mappo(mission: Mission, run_dir: Path, episodes: int | None = None,
          progress: TrainingProgress | None = None, resume: bool = True) -> Trained:
    """The deep cooperative learner (torch); its policy plays the argmax action, as it is evaluated."""
    from aerosurv_fdm.learn.mappo import MappoTrainer  # torch only when it is used

    trainer = MappoTrainer(mission, run_dir, episodes=episodes, progress=progress)
    summary = trainer.run(resume=resume)
    return Trained(summary, trainer.policy(greedy=True))


LEARNERS: dict[str, Learner] = {"psev": psev, "mappo": mappo}  # by the mission's training.learner


@dataclass(frozen=True)
class RunResult:
    """Everything `run_pipeline` produced."""

    mission: str
    seed: int
    run_dir: Path
    training: TrainingSummary
    eval_seed: int  # root seed of the evaluation episodes (the mission's + 1: none seen in training)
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
                 learner: Learner | None = None, progress: TrainingProgress | None = None) -> RunResult:
    """Train (or resume) `mission` into `run_dir`, evaluate the result beside the baselines on fresh seeded
    episodes, fly the first `fly_episodes` of them in JSBSim and draw the first `plot_episodes` of each.

    `run_dir` defaults to runs/<mission>__s<seed>; `episodes` to the mission's training plan; `learner` to
    the one the mission's `training.learner` names.
    """
    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(mission)
    trained = (learner or LEARNERS[mission.training.learner])(mission, run_dir, episodes, progress)
    eval_seed = mission.seed + 1
    episode_set = draw_episodes(rng(eval_seed, "episodes"), eval_episodes)
    sentinel = Sentinel.for_mission(mission)
    policies: dict[str, Policy] = {"trained": trained.policy, **{n: cls(mission) for n, cls in BASELINES.items()}}

    def on(backend: str, name: str, count: int) -> Evaluation:
        result = evaluate(partial(make_world, mission, backend), policies[name], sentinel,
                          episode_set.take(slice(0, count)), eval_seed, batch=100_000 if backend == "kinematic" else 1,
                          record=plot_episodes if backend == "kinematic" else count)
        return Evaluation.of(result, mission.name, name, backend, eval_seed)

    evaluations = {name: on("kinematic", name, eval_episodes) for name in policies}
    flights = on("jsbsim", "trained", min(fly_episodes, eval_episodes)) if fly_episodes else None
    pictures = _draw(mission, run_dir / "episodes", evaluations, flights) if plot_episodes or flights else ()
    curve = run_dir / "learning_curve.png"
    if curve.is_file():  # redrawn with the baselines' success on the same evaluation, so the gap is in sight
        plot_curve(curve, read_metrics(run_dir / "metrics.csv"),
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
