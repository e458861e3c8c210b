"""The paper's kinematic world (the training backend), batched over episodes."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.world import physics
from aerosurv_fdm.world.base import Episodes, Outcome, Truth
from aerosurv_fdm.world.episodes import searcher_start

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


class KinematicWorld:
    """Straight 0.1 h legs for searchers, Eq. 6-7 for the UFV; one compiled call per step.

    `radius_km` overrides the mission's area (a curriculum stage). The returned `Truth` is
    the world's live state: copy what you want to keep across steps.
    """

    def __init__(self, mission: Mission, radius_km: float | None = None) -> None:
        self.mission = mission
        self.params = physics.pack(mission, radius_km)
        self.radius_km = float(self.params[physics.RADIUS])
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        self.start_xy, self.start_heading = searcher_start(mission)
        self.truth: Truth | None = None

    def reset(self, episodes: Episodes) -> Truth:
        b, r = len(episodes), self.radius_km
        entry = r * np.stack([np.cos(episodes.entry_angle), np.sin(episodes.entry_angle)], axis=1)
        dest = r * np.stack([np.cos(episodes.dest_angle), np.sin(episodes.dest_angle)], axis=1)
        to_dest = dest - entry
        self.truth = Truth(
            searcher_xy=np.repeat(self.start_xy[None], b, axis=0),
            searcher_heading=np.repeat(self.start_heading[None], b, axis=0),
            ufv_xy=entry.copy(),
            ufv_heading=np.arctan2(to_dest[:, 1], to_dest[:, 0]),
            dest_xy=dest,
            entry_xy=entry,
            t=np.zeros(b, dtype=np.int64),
            outcome=np.full(b, Outcome.RUNNING, dtype=np.int8),
            radius_km=r,
        )
        return self.truth

    def step(self, actions: np.ndarray) -> Truth:
        tr = self.truth
        physics.step(tr.searcher_xy, tr.searcher_heading, np.ascontiguousarray(actions, dtype=np.int64),
                     self.deltas, tr.ufv_xy, tr.ufv_heading, tr.dest_xy, tr.t, tr.outcome, self.params)
        return tr

    def rewards(self) -> np.ndarray:
        """Eq. 1 for every searcher of every episode (meaningful once an episode ended)."""
        tr = self.truth
        out = np.empty(tr.searcher_heading.shape)
        physics.rewards(tr.searcher_xy, tr.ufv_xy, tr.outcome, self.mission.reward.r,
                        2.0 * self.radius_km, out)
        return out
