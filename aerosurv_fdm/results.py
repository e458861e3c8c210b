"""The typed results the library hands back: attributes to read, `to_dict()` for JSON.

Why one evaluation type: the evaluation loop, its Ray chunks, `evaluate_policy`, `fly`, `run` and `sweep`
all hand back the same `Evaluation`, so a rate is computed in one place and named in one vocabulary
(`world.base.Outcome`, flight errors included). The loop fills the per-episode arrays; `labelled` adds
what was evaluated (mission, policy, backend, seed) when the caller knows it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from aerosurv_fdm.world.base import ENDINGS, Outcome

FLIGHT_FIELDS = ("lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg", "x_km", "y_km")
RATED = (*ENDINGS, Outcome.FLIGHT_ERROR)  # every outcome an ended episode can have, in the order results list them


def outcome_name(code: int) -> str:
    """`success`, `reached`, `escaped`, `timeout`, `running` or `flight_error`."""
    return Outcome(code).label


@dataclass
class Trajectory:
    """One episode's flight: positions per decision step (index 0 = start)."""

    searcher_xy: np.ndarray  # (T+1, n, 2)
    ufv_xy: np.ndarray  # (T+1, 2)
    entry_xy: np.ndarray
    dest_xy: np.ndarray
    outcome: int
    radius_km: float


@dataclass(frozen=True)
class Evaluation:
    """How one policy did on a set of seeded episodes: per-episode outcomes and steps, and their rates."""

    outcomes: np.ndarray = field(repr=False)  # (episodes,) Outcome codes, in episode order
    steps: np.ndarray = field(repr=False)  # (episodes,) decision steps taken
    wall_s: float = 0.0
    trajectories: tuple[Trajectory, ...] = field(default=(), repr=False)  # the first recorded episodes
    errors: dict[int, str] = field(default_factory=dict, repr=False)  # episode index -> FlightError message
    records: tuple[Any, ...] = field(default=(), repr=False)  # one per episode, from an EvalTask's recorder
    mission: str = ""
    policy: str = ""
    backend: str = ""
    seed: int | None = None  # the root seed the episodes were drawn from: `--seed` reproduces them
    ray: dict[str, Any] | None = None  # where the work ran, when it was spread over Ray workers

    @classmethod
    def of(cls, result: Evaluation, mission: str, policy: str, backend: str, seed: int) -> Evaluation:
        """`result.labelled(...)`: the name the pipeline knows (it was a conversion before the types were one)."""
        return result.labelled(mission, policy, backend, seed)

    def labelled(self, mission: str, policy: str, backend: str, seed: int) -> Evaluation:
        """This result, named: what `to_dict` reports beside the rates."""
        return dataclasses.replace(self, mission=mission, policy=policy, backend=backend, seed=seed)

    @classmethod
    def concat(cls, parts: list[Evaluation], wall_s: float) -> Evaluation:
        """The results of consecutive chunks as one run."""
        if not parts:
            return cls(np.empty(0, np.int8), np.empty(0, np.int64), wall_s)
        return cls(np.concatenate([p.outcomes for p in parts]), np.concatenate([p.steps for p in parts]), wall_s,
                   tuple(t for p in parts for t in p.trajectories), {k: v for p in parts for k, v in p.errors.items()},
                   tuple(r for p in parts for r in p.records))

    @property
    def episodes(self) -> int:
        return len(self.outcomes)

    def rate(self, outcome: Outcome) -> float:
        """The share of episodes that ended in `outcome` (0 for no episodes)."""
        return float(np.sum(self.outcomes == outcome)) / max(self.episodes, 1)

    @property
    def success_rate(self) -> float:  # the UFV was detected
        return self.rate(Outcome.SUCCESS)

    @property
    def reached_rate(self) -> float:  # it reached its destination
        return self.rate(Outcome.REACHED)

    @property
    def escaped_rate(self) -> float:  # it left the area
        return self.rate(Outcome.ESCAPED)

    @property
    def timeout_rate(self) -> float:  # the time limit (or the episode cap) ended the episode
        return self.rate(Outcome.TIMEOUT)

    @property
    def flight_error_rate(self) -> float:  # JSBSim only: the aircraft could not fly the episode on
        return self.rate(Outcome.FLIGHT_ERROR)

    @property
    def mean_steps(self) -> float:
        return float(self.steps.mean()) if self.episodes else 0.0

    @property
    def episodes_per_s(self) -> float:
        return self.episodes / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def outcome_names(self) -> list[str]:
        """'success', 'reached', ..., 'flight_error' per episode."""
        return [outcome_name(int(o)) for o in self.outcomes]

    def rates(self) -> dict[str, float]:
        """`success_rate`, `reached_rate`, `escaped_rate`, `timeout_rate` and `flight_error_rate`."""
        return {f"{o.label}_rate": self.rate(o) for o in RATED}

    def summary(self) -> dict[str, float | int]:
        """The counts without the labels: episodes, the rates, mean steps and speed."""
        return {"episodes": self.episodes, **self.rates(), "mean_steps": self.mean_steps,
                "wall_s": round(self.wall_s, 4), "episodes_per_s": round(self.episodes_per_s, 1)}

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of `aerosurv evaluate --json` (without the command's own extras)."""
        ray = {} if self.ray is None else {"ray": self.ray}
        return {"mission": self.mission, "policy": self.policy, "backend": self.backend, "seed": self.seed,
                **self.summary(), **ray}


EvalResult = Evaluation  # the earlier name of the evaluation loop's result; the same type


@dataclass(frozen=True)
class Flight:
    """One JSBSim episode: every searcher's aircraft at every sample (1 / jsbsim.detection_hz s), and its end."""

    episode: int  # its index in the seeded episode stream
    outcome: str  # 'success', 'reached', 'escaped', 'timeout' or 'flight_error'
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


@dataclass(frozen=True)
class PilotRun:
    """What a MAVLink pilot did until the fleet announced the end of its run."""

    decisions: int  # decision rounds it commanded
    outcomes: tuple[str, ...]  # the fleet's word on every episode that ended, in order
    counters: dict[str, int]  # everything it counted: messages in and out, rejected input, refused commands

    def to_dict(self) -> dict[str, Any]:
        return {"decisions": self.decisions, "outcomes": list(self.outcomes), "counters": dict(self.counters)}
