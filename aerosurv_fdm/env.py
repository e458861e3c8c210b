"""The surveillance task as a PettingZoo environment (parallel, or AEC by `aec_env`): one agent per searcher.

Why: an RL library should train on exactly the world the rest of the project uses, with the
standard interface instead of hand-wiring mission, world, episodes, sentinel and rewards. Each
agent (`searcher_0`, ...) sees its own sentinel state (a Box in [0, 1]) and picks one of the
mission's heading changes (Discrete). The reward is Eq. 1 at the end of the episode (r on success,
else minus the final distance to the UFV over the area's diameter) and 0 before. An episode is
`terminated` when it succeeds or fails by the mission's failure rules, `truncated` when it hits the
episode cap that ends an episode whose time limit is switched off (`rules.step_limit`), or when a
JSBSim aircraft fails (a `FlightError`: the episode cannot go on, but the task did not end it; the
info then holds outcome "flight_error" and the message, and the rewards are 0). All searchers end
together.

Episodes are drawn as `aerosurv evaluate` draws them: `reset(seed=s)` starts the stream of seed s, and
every later `reset()` takes the next episode of that stream, so episode k after `reset(seed=s)` is
episode k of `evaluate --seed s`. The first reset without a seed starts the env's own stream, which no
training run and no default evaluation draws from (docs/seeds.md): env copy k draws from
`seeds.env_copy(mission.seed, k)`. Copy numbers are the env's `copy` argument, else 0, 1, ... in the
order envs are made in a process; a copy made by pickling or deepcopy (as SuperSuit's and gymnasium's
vector wrappers make theirs, also in forked worker processes) is a fresh env with a stream of its own,
so vectorised copies that are not seeded one by one never replay each other's episodes.

Observations are float64 by default (the sentinel's precision); `dtype="float32"` gives what most
RL libraries store. `ufv_policy` (a learned evader's run folder or checkpoint, `aerosurv train --side ufv`)
flies the UFV instead of the paper's force law.
"""

from __future__ import annotations

import itertools
import multiprocessing
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import seeds
from aerosurv_fdm.errors import require
from aerosurv_fdm.evasion.world import evaded
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.results import Trajectory
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import rules
from aerosurv_fdm.world.backends import BACKENDS, make_world
from aerosurv_fdm.world.base import Episodes, Outcome, Truth, World
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.jsbsim.errors import FlightError
from aerosurv_fdm.world.params import physics_params

spaces = require("gymnasium.spaces", "aerosurv_fdm.env")
ParallelEnv = require("pettingzoo", "aerosurv_fdm.env").ParallelEnv

RENDER_MODES = ("rgb_array",)
DTYPES = ("float64", "float32")
_made = itertools.count()  # envs made in this process: the default copy numbers


def parallel_env(mission: str | Path | Mission = "paper-cond2", backend: str = "kinematic",
                 render_mode: str | None = None, overrides: tuple[str, ...] = (), *, copy: int | None = None,
                 dtype: str = "float64", ufv_policy: Any = None) -> SurveillanceEnv:
    """The environment of a mission (preset name, path or Mission; `overrides` as `--set key=value`)."""
    if not isinstance(mission, Mission):
        mission = mission_mod.load(mission, tuple(overrides))
    elif overrides:
        raise ValueError("overrides apply to a mission loaded by name or path, not to a Mission object")
    return SurveillanceEnv(mission, backend, render_mode, copy=copy, dtype=dtype, ufv_policy=ufv_policy)


def aec_env(mission: str | Path | Mission = "paper-cond2", backend: str = "kinematic",
            render_mode: str | None = None, overrides: tuple[str, ...] = (), *, copy: int | None = None,
            dtype: str = "float64", ufv_policy: Any = None) -> Any:
    """The same environment in PettingZoo's AEC form (searchers act in turn; the step runs when all have)."""
    from pettingzoo.utils.conversions import parallel_to_aec

    return parallel_to_aec(parallel_env(mission, backend, render_mode, overrides, copy=copy, dtype=dtype,
                                        ufv_policy=ufv_policy))


def _process() -> tuple[int, ...]:
    """() in the main process, (k,) in its k-th multiprocessing child, (k, j) in that one's j-th, ...

    Why: a forked child inherits the parent's count of envs and copies, so the process must be part of
    a copy's identity for copies made in two workers to differ (deterministically: children are numbered
    in the order they start).
    """
    return tuple(multiprocessing.current_process()._identity)


def _group(tag: int, process: tuple[int, ...], *rest: int) -> tuple[int, ...]:
    """One self-delimiting part of a stream's branch: (tag, len(process), *process, *rest)."""
    return (tag, len(process), *process, *rest)


class SurveillanceEnv(ParallelEnv):
    """See the module docstring. `close()` drops the world (and with it every JSBSim aircraft)."""

    metadata = {"name": "aerosurv_v0", "render_modes": list(RENDER_MODES), "is_parallelizable": True,
                "render_fps": 4}

    def __init__(self, mission: Mission, backend: str = "kinematic", render_mode: str | None = None, *,
                 copy: int | None = None, dtype: str = "float64", ufv_policy: Any = None) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; expected one of {BACKENDS}")
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"unknown render_mode {render_mode!r}; expected None or one of {RENDER_MODES}")
        if str(dtype) not in DTYPES and dtype not in (np.float32, np.float64):
            raise ValueError(f"unknown observation dtype {dtype!r}; expected one of {DTYPES}")
        self.mission, self.backend, self.render_mode = mission, backend, render_mode
        from aerosurv_fdm.api.evaluation import make_evader

        self.ufv_policy = make_evader(ufv_policy)  # None: the force law
        if copy is not None and copy < 0:
            raise ValueError(f"an env copy number is 0 or more, got {copy}")
        self.copy = next(_made) if copy is None else copy
        process = _process()
        self._branch = _group(0, process) if process else ()  # () in the main process: env_copy(seed, copy) as is
        self._clones = 0
        self.dtype = np.dtype(dtype)
        self.possible_agents = [f"searcher_{i}" for i in range(mission.searchers.count)]
        self.agents: list[str] = []
        self.sentinel = Sentinel.for_mission(mission)
        self._observation_spaces = {a: spaces.Box(0.0, 1.0, (self.sentinel.size,), self.dtype)
                                    for a in self.possible_agents}
        self._action_spaces = {a: spaces.Discrete(len(mission.actions.deltas_deg)) for a in self.possible_agents}
        self._params = physics_params(mission)
        self.step_limit = rules.step_limit(self._params)
        self._timeout_is_failure = self._params.fail_timeout
        self.world: World | None = None
        self._draws: np.random.Generator | None = None
        self._drawn, self._root = 0, 0
        self._history: list[tuple[np.ndarray, np.ndarray]] = []

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start the next episode (of the stream of `seed`, when given; else of this env's own stream)."""
        if seed is not None:
            self._draws, self._drawn, self._root = rng(seed, "episodes"), 0, seed
        elif self._draws is None:
            root = seeds.env_copy(self.mission.seed, self.copy)
            self._draws, self._drawn, self._root = rng(root, "episodes", self._branch), 0, root
            if self._branch:  # copies of one root seed must not share their operating-condition draws either
                self._root = int(np.random.SeedSequence(root, spawn_key=self._branch).generate_state(1, np.uint64)[0])
        drawn = draw_episodes(self._draws, 1)
        episode = Episodes(drawn.entry_angle, drawn.dest_angle, np.array([self._drawn], dtype=np.int64), self._root)
        self._drawn += 1
        if self.world is None:
            self.world = evaded(make_world, self.ufv_policy)(self.mission, self.backend)
        truth = self.world.reset(episode)
        self.agents = list(self.possible_agents)
        self._history = [(truth.searcher_xy[0].copy(), truth.ufv_xy[0].copy())]
        return self._observe(truth), {a: {} for a in self.agents}

    def step(self, actions: dict[str, int]) -> tuple[dict, dict, dict, dict, dict]:
        """Every live searcher's action at once; returns (observations, rewards, terminations, truncations,
        infos) for the searchers that were live, who all leave `agents` together when the episode ends."""
        if not self.agents:
            raise RuntimeError("the episode has ended: call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}")
        chosen = np.array([[int(actions[a]) for a in self.agents]], dtype=np.int64)
        for a, value in zip(self.agents, chosen[0]):
            if not self._action_spaces[a].contains(value):
                raise ValueError(f"{a}: action {value} is not in {self._action_spaces[a]}")
        agents = self.agents
        try:
            truth = self.world.step(chosen)
        except FlightError as exc:
            observations = self._observe(self.world.truth)
            self.agents = []
            info = {"outcome": Outcome.FLIGHT_ERROR.label, "steps": int(self.world.truth.t[0]), "error": str(exc)}
            return (observations, dict.fromkeys(agents, 0.0), dict.fromkeys(agents, False),
                    dict.fromkeys(agents, True), {a: dict(info) for a in agents})
        self._history.append((truth.searcher_xy[0].copy(), truth.ufv_xy[0].copy()))
        observations = self._observe(truth)
        outcome = Outcome(int(truth.outcome[0]))
        if outcome == Outcome.RUNNING:
            ended = dict.fromkeys(agents, False)
            return (observations, dict.fromkeys(agents, 0.0), ended, dict(ended), {a: {} for a in agents})
        capped = outcome == Outcome.TIMEOUT and not self._timeout_is_failure
        rewards = self._rewards(truth)
        info = {"outcome": outcome.label, "steps": int(truth.t[0])}
        self.agents = []
        return (observations, {a: float(r) for a, r in zip(agents, rewards)}, dict.fromkeys(agents, not capped),
                dict.fromkeys(agents, capped), {a: dict(info) for a in agents})

    def render(self) -> np.ndarray | None:
        """The area, the UFV's entry and destination, and every track so far (rgb_array: H x W x 3)."""
        if self.render_mode is None or not self._history:
            return None
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from aerosurv_fdm.plots import draw_trajectory

        truth = self.world.truth
        track = Trajectory(searcher_xy=np.stack([h[0] for h in self._history]),
                           ufv_xy=np.stack([h[1] for h in self._history]), entry_xy=truth.entry_xy[0],
                           dest_xy=truth.dest_xy[0], outcome=int(truth.outcome[0]), radius_km=truth.radius_km)
        steps = len(self._history) - 1
        state = Outcome(track.outcome).label
        fig, ax = plt.subplots(figsize=(5, 5), dpi=100)
        draw_trajectory(ax, track, self.mission.detection.radius_km,
                        f"{self.mission.name}, {self.backend}, episode {self._drawn - 1}: {state} at step {steps}")
        ax.legend(loc="upper right", fontsize=7)
        fig.tight_layout()
        fig.canvas.draw()
        image = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
        plt.close(fig)
        return image

    def __getstate__(self) -> dict[str, Any]:
        """A copy (pickle, deepcopy) is a fresh env of the same mission whose stream is its own: the source's
        branch extended by where the copy was made and how many copies the source had made before."""
        state = dict(self.__dict__, world=None, agents=[], _history=[], _draws=None, _drawn=0, _clones=0,
                     sentinel=Sentinel.for_mission(self.mission),  # its own radar tracks
                     _branch=(*self._branch, *_group(1, _process(), self._clones)))
        self._clones += 1
        return state

    def close(self) -> None:
        """Release the world; with the JSBSim backend that frees every aircraft's flight model."""
        self.world = None
        self.agents = []
        self._history = []

    def _observe(self, truth: Truth) -> dict[str, np.ndarray]:
        states = self.sentinel.observe(truth, ended=True).astype(self.dtype, copy=False)
        return {a: states[0, i] for i, a in enumerate(self.possible_agents) if a in self.agents}

    def _rewards(self, truth: Truth) -> np.ndarray:
        out = np.empty(truth.searcher_heading.shape)
        rules.rewards(truth.searcher_xy, truth.ufv_xy, truth.outcome, self.mission.reward.r, self._params.diameter, out)
        return out[0]
