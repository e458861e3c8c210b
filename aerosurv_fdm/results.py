"""The typed results the library hands back: attributes to read, `to_dict()` for JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # no compiled kernels are loaded to name a type
    from aerosurv_fdm.evaluate import EvalResult, Trajectory

FLIGHT_FIELDS = ("lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg", "x_km", "y_km")


@dataclass(frozen=True)
class Evaluation:
    """How one policy did on a set of seeded episodes of one mission and backend."""

    mission: str
    policy: str
    backend: str
    seed: int
    episodes: int
    success_rate: float  # the UFV was detected
    reached_rate: float  # it reached its destination
    escaped_rate: float  # it left the area
    timeout_rate: float  # the time limit (or the episode cap) ended the episode
    flight_error_rate: float  # JSBSim only: the aircraft could not fly the episode (crash, stall, no trim)
    mean_steps: float
    wall_s: float
    outcomes: np.ndarray = field(repr=False)  # (episodes,) Outcome codes, in episode order
    steps: np.ndarray = field(repr=False)  # (episodes,) decision steps taken
    trajectories: tuple[Trajectory, ...] = field(default=(), repr=False)  # the first recorded episodes

    @classmethod
    def of(cls, result: EvalResult, mission: str, policy: str, backend: str, seed: int) -> Evaluation:
        rates = result.rates()
        return cls(mission=mission, policy=policy, backend=backend, seed=seed, episodes=len(result.outcomes),
                   success_rate=rates["success_rate"], reached_rate=rates["reached_rate"],
                   escaped_rate=rates["escaped_rate"], timeout_rate=rates["timeout_rate"],
                   flight_error_rate=rates.get("flight_error_rate", 0.0),
                   mean_steps=float(result.steps.mean()) if len(result.steps) else 0.0, wall_s=result.wall_s,
                   outcomes=result.outcomes, steps=result.steps, trajectories=tuple(result.trajectories))

    @property
    def episodes_per_s(self) -> float:
        return self.episodes / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def outcome_names(self) -> list[str]:
        """'success', 'reached', ..., 'flight_error' per episode."""
        from aerosurv_fdm.evaluate import outcome_name

        return [outcome_name(int(o)) for o in self.outcomes]

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of `aerosurv evaluate --json`."""
        return {"mission": self.mission, "policy": self.policy, "backend": self.backend, "seed": self.seed,
                "episodes": self.episodes, "success_rate": self.success_rate, "reached_rate": self.reached_rate,
                "escaped_rate": self.escaped_rate, "timeout_rate": self.timeout_rate,
                "flight_error_rate": self.flight_error_rate,
                "mean_steps": self.mean_steps, "wall_s": round(self.wall_s, 4),
                "episodes_per_s": round(self.episodes_per_s, 1)}


@dataclass(frozen=True)
class Flight:
    """One JSBSim episode: every searcher's aircraft at every sample (1 / jsbsim.detection_hz s), and its end."""

    episode: int  # its index in the seeded episode stream
    outcome: str  # 'success', 'reached', 'escaped' or 'timeout'
    steps: int  # decision steps flown
    t_s: np.ndarray = field(repr=False)  # (S,) seconds since the episode began
    lat_deg: np.ndarray = field(repr=False)  # (n, S) per searcher and sample, geodetic
    lon_deg: np.ndarray = field(repr=False)
    alt_m: np.ndarray = field(repr=False)  # above mean sea level
    tas_ms: np.ndarray = field(repr=False)  # true airspeed
    track_true_deg: np.ndarray = field(repr=False)
    roll_deg: np.ndarray = field(repr=False)
    x_km: np.ndarray = field(repr=False)  # the mission plane: x east, y north of the area centre
    y_km: np.ndarray = field(repr=False)
    trajectory: Trajectory = field(repr=False)  # every decision point, for plots.draw_trajectory
