"""The learners `aerosurv train` knows: a name, a trainer class and its checkpoint kind, each registered once.

Why a registry: the CLI's `--learner` choices, the library's `api.train`, `aerosurv run` and the
sweeps all look a learner up here, so adding one is one `register` call (and its name among the
mission's `training.learner` choices); nothing else lists learners. The trainer is named by import
path and loaded on first use, so a learner's heavy dependencies (torch for MAPPO) load only when
it trains.

A trainer class takes (mission, run_dir, episodes=None, progress=None, **options), trains into a
`run_folder.RunFolder` with `run(resume) -> TrainingSummary`, hands back `policy(greedy)` and may
say a line before training (`intro()`, or None).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.mappo_config import CHECKPOINT as MAPPO_CHECKPOINT
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.policies import Policy

if TYPE_CHECKING:
    from aerosurv_fdm.learn.run_folder import TrainingSummary

PSEV_CHECKPOINT = "checkpoint.npz"  # a PSw/EV run folder's checkpoint (named here: finding one needs no numba)
TrainingProgress = Callable[[int, int, float], None]  # (episodes done, episodes planned, last block's success)


class LearnerTrainer(Protocol):
    """What a registered trainer class builds (see the module docstring)."""

    def run(self, resume: bool = False) -> TrainingSummary: ...

    def policy(self, greedy: bool = False) -> Policy: ...

    def intro(self) -> str | None: ...


@dataclass(frozen=True)
class LearnerSpec:
    """One learner: its name, its trainer (module:Class), its checkpoint file and how its policy is evaluated."""

    name: str
    description: str  # for --help
    trainer: str  # "package.module:Class", imported on first use
    checkpoint: str  # the checkpoint file the run folder holds (its kind: .npz of PSw/EV, .pt of MAPPO)
    greedy_eval: bool = False  # evaluate its trained policy greedily (argmax) rather than as it trained
    options: tuple[str, ...] = ()  # keyword options its trainer takes (e.g. "device")
    budget: Callable[[Mission], int] = lambda mission: mission.total_episodes  # episodes of its default plan

    def trainer_class(self) -> type:
        module, _, name = self.trainer.partition(":")
        return getattr(importlib.import_module(module), name)

    def build(self, mission: Mission, run_dir: Path, episodes: int | None = None,
              progress: TrainingProgress | None = None, **options: Any) -> LearnerTrainer:
        """The trainer of `mission` into `run_dir`; options it does not take are left out."""
        taken = {k: v for k, v in options.items() if k in self.options and v is not None}
        return self.trainer_class()(mission, run_dir, episodes=episodes, progress=progress, **taken)


_LEARNERS: dict[str, LearnerSpec] = {}


def register(spec: LearnerSpec) -> LearnerSpec:
    """Add a learner (its name must be new)."""
    if spec.name in _LEARNERS:
        raise ValueError(f"a learner named {spec.name!r} is registered already")
    _LEARNERS[spec.name] = spec
    return spec


def names() -> tuple[str, ...]:
    """Every registered learner's name, in registration order (the --learner choices)."""
    return tuple(_LEARNERS)


def get(name: str) -> LearnerSpec:
    """The learner named `name`; AerosurvError naming the known ones otherwise."""
    try:
        return _LEARNERS[name]
    except KeyError:
        raise AerosurvError(f"unknown learner {name!r}; known: {', '.join(_LEARNERS)}") from None


register(LearnerSpec("psev", "the paper's PSw/EV on the RBF network", "aerosurv_fdm.learn.trainer:Trainer",
                     PSEV_CHECKPOINT))
register(LearnerSpec("mappo", "multi-agent PPO (torch), evaluated greedily", "aerosurv_fdm.learn.mappo:MappoTrainer",
                     MAPPO_CHECKPOINT, greedy_eval=True, options=("device",),
                     budget=lambda mission: mission.mappo.episodes))
