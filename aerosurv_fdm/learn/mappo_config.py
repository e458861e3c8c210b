"""The `mappo:` section of a mission: the hyper-parameters of the multi-agent PPO learner.

Why a section of its own: PSw/EV's `learner:` section describes an RBF grid and a temperature; a
gradient learner has other knobs, and mixing both in one section would make either one's fields
meaningless half of the time. `training.learner` chooses which of the two `aerosurv train` runs.
The training budget is here too (`episodes`): a gradient learner needs orders of magnitude more
episodes of the compiled world than the paper's 20 000 (`training.episodes`, PSw/EV's budget), and
it gets them in the same minutes. `training.curriculum` stages are shared: their radius (and UFV
speed) apply to both learners, the last stage absorbing the rest of MAPPO's budget.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from aerosurv_fdm.fields import param

DEVICES = ("auto", "cpu", "cuda")  # --device choices (where the networks run; not a mission field)
CHECKPOINT = "mappo.pt"  # a MAPPO run folder's checkpoint (named here so finding one needs no torch)


def is_mappo(path: Path) -> bool:
    """Whether a --policy path names a MAPPO run folder or checkpoint file."""
    path = Path(path)
    return (path / CHECKPOINT).is_file() if path.is_dir() else path.suffix == ".pt"


@dataclass(frozen=True)
class MappoConfig:
    """Budget, network size, PPO constants, reward shaping."""

    episodes: int = param(200_000, lo=1, doc="training episodes in total (training.episodes is PSw/EV's)")
    envs: int = param(4096, lo=8, hi=1_000_000, doc="episodes run side by side per rollout = per PPO iteration")
    hidden: int = param(64, lo=8, hi=1024, doc="width of the two hidden layers of the actor and the critic")
    embed: int = param(32, lo=4, hi=512, doc="width of the pooled teammate embedding (mean and max)")
    lr: float = param(1e-3, lo=0.0, lo_open=True, hi=1.0, doc="Adam step size at the start")
    lr_final: float = param(0.0, lo=0.0, hi=1.0, doc="step size at the end (linear in episodes)")
    gamma: float = param(0.99, lo=0.0, hi=1.0, doc="discount per decision step")
    gae_lambda: float = param(0.95, lo=0.0, hi=1.0, doc="GAE lambda")
    clip: float = param(0.2, lo=0.0, lo_open=True, hi=1.0, doc="PPO ratio clip")
    epochs: int = param(4, lo=1, hi=100, doc="passes over each rollout")
    minibatches: int = param(4, lo=1, hi=1024, doc="minibatches per pass")
    value_coef: float = param(0.5, lo=0.0, doc="weight of the value loss")
    entropy_start: float = param(0.01, lo=0.0, doc="entropy bonus at the start")
    entropy_final: float = param(0.001, lo=0.0, doc="entropy bonus at the end (linear in episodes)")
    max_grad_norm: float = param(0.5, lo=0.0, lo_open=True, doc="gradient norm clip")
    shaping: str = param(
        "none",
        choices=("none", "distance", "closest"),
        doc="potential-based shaping: Phi = -coef * own (distance) or the team's smallest (closest) "
        "searcher-UFV distance / area diameter; Phi = 0 at episode end, so the optimal policy is unchanged",
    )
    shaping_coef: float = param(1.0, lo=0.0, doc="scale of the shaping potential")
