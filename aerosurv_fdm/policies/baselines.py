"""Baseline policies: random, pursuit and intercept (and the registry with encircle, policies/encircle.py).

Why: they bound what learning must beat, and they read only the sentinel's states (as a
learned policy does), converted back to geometry in the host searcher's own frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.policies.encircle import EncirclePolicy
from aerosurv_fdm.policies.geometry import closest_action, intercept_time, lead_point
from aerosurv_fdm.sentinel import Sentinel

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

__all__ = ["BASELINES", "InterceptPolicy", "PursuitPolicy", "RandomPolicy", "closest_action", "intercept_time"]


class RandomPolicy:
    """Uniform over the actions: the paper's untrained searchers."""

    def __init__(self, mission: Mission) -> None:
        self.n_actions = len(mission.actions.deltas_deg)

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        return np.minimum((uniforms * self.n_actions).astype(np.int64), self.n_actions - 1)


class PursuitPolicy:
    """Turn toward the UFV's current position."""

    def __init__(self, mission: Mission) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        _, theta, _ = self.sentinel.geometry(states)
        return closest_action(theta, self.deltas)


class InterceptPolicy:
    """Steer to the earliest point where a straight-flying UFV can be brought within detection range.

    Smallest tau >= 0 with |p_u + v_u tau - p_s| = v_s tau + r_detect; with no root, steer to the
    closest point of the UFV's predicted ray ahead of it.
    """

    def __init__(self, mission: Mission) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        self.v_s = mission.searchers.speed_kmh
        self.v_u = mission.ufv.speed_kmh
        self.r = mission.detection.radius_km

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        d, theta, phi = self.sentinel.geometry(states)
        px, py = d * np.cos(theta), d * np.sin(theta)  # UFV relative to the host, host heading = +x
        vx, vy = self.v_u * np.cos(phi), self.v_u * np.sin(phi)
        return closest_action(lead_point(px, py, vx, vy, self.v_u, self.v_s, self.r), self.deltas)


BASELINES = {"random": RandomPolicy, "pursuit": PursuitPolicy, "intercept": InterceptPolicy,
             "encircle": EncirclePolicy}
