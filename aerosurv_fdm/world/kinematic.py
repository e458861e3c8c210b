"""The paper's kinematic world (the training backend), batched over episodes."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.world import physics, rules
from aerosurv_fdm.world.base import Episodes, Truth
from aerosurv_fdm.world.episodes import initial_truth, searcher_start
from aerosurv_fdm.world.params import EpisodeConditions, command_ufv, episode_conditions, physics_params

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


class KinematicWorld:
    """The paper's legs for searchers (instant or arc turns), Eq. 6-7 for the UFV; one compiled call per step.

    `radius_km` overrides the mission's area (a curriculum stage). The returned `Truth` is
    the world's live state: copy what you want to keep across steps.
    """

    def __init__(self, mission: Mission, radius_km: float | None = None) -> None:
        self.mission = mission
        self.params = physics_params(mission, radius_km)
        self.radius_km = self.params.radius
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        self.start_xy, self.start_heading = searcher_start(mission)
        self.truth: Truth | None = None
        self.conditions: EpisodeConditions | None = None  # of the batch reset last (wind, alive, seeds)

    def reset(self, episodes: Episodes) -> Truth:
        self.truth = initial_truth(episodes, self.start_xy, self.start_heading, self.radius_km)
        self.conditions = episode_conditions(self.mission, self.truth)
        return self.truth

    def command_ufv(self, headings: np.ndarray) -> None:
        """Each episode's UFV flies heading (B,) rad from the next step on; NaN rows: the force law
        (`params.command_ufv`: the learned evader's seam)."""
        command_ufv(self.conditions, headings)

    def step(self, actions: np.ndarray) -> Truth:
        return self._step(np.ascontiguousarray(actions, dtype=np.int64), self.deltas)

    def step_turns(self, turns_rad: np.ndarray) -> Truth:
        """One step with any heading change per searcher (B, n), e.g. a course commanded over MAVLink."""
        turns = np.ascontiguousarray(turns_rad, dtype=float).reshape(-1)
        return self._step(np.arange(turns.size, dtype=np.int64).reshape(self.truth.searcher_heading.shape), turns)

    def step_flown(self, track_t: np.ndarray, track_xy: np.ndarray, track_n: np.ndarray,
                   heading_end: np.ndarray) -> Truth:
        """One step in which every searcher's track was flown elsewhere (see `physics.step_flown`):
        track_t (B, n, m) times as fractions of the step, track_xy (B, n, m, 2) km, track_n (B, n)
        points used, heading_end (B, n) rad. The UFV, detection and outcomes follow the mission's rule."""
        tr = self.truth
        c = np.ascontiguousarray
        physics.step_flown(c(track_t, dtype=float), c(track_xy, dtype=float), c(track_n, dtype=np.int64),
                           c(heading_end, dtype=float), tr.searcher_xy, tr.searcher_heading, tr.ufv_xy,
                           tr.ufv_heading, tr.dest_xy, tr.t, tr.outcome, self.params, self.conditions)
        return tr

    def _step(self, actions: np.ndarray, deltas: np.ndarray) -> Truth:
        tr = self.truth
        physics.step(tr.searcher_xy, tr.searcher_heading, actions, deltas, tr.ufv_xy, tr.ufv_heading, tr.dest_xy,
                     tr.t, tr.outcome, self.params, self.conditions)
        return tr

    def rewards(self) -> np.ndarray:
        """Eq. 1 for every searcher of every episode (meaningful once an episode ended)."""
        tr = self.truth
        out = np.empty(tr.searcher_heading.shape)
        rules.rewards(tr.searcher_xy, tr.ufv_xy, tr.outcome, self.mission.reward.r, self.params.diameter, out)
        return out
