"""The `pool:` section of a mission: the schedule of `aerosurv train MISSION --opponents pool`.

Why a section: the schedule decides what a robust team learns, so it belongs to the mission (a resume
with another schedule is refused, naming the field) and `--set pool.rounds=3` changes it like any other
knob. Fictitious self-play alternates phases: team phase 0 is MAPPO against the force law alone (the
mission's own `mappo.episodes`); then each round trains a fresh best-response evader against the team as
it is evaluated (greedy) and adds it to the pool, and a team phase continues MAPPO against the pool.
docs/robust.md has the schedule's reasons and what it measured.
"""

from __future__ import annotations

from dataclasses import dataclass

from aerosurv_fdm.evasion.reward import IF_BLOCKED
from aerosurv_fdm.fields import param

OPPONENTS = ("force-law", "pool")  # --opponents choices: whom `aerosurv train` trains the team against


@dataclass(frozen=True)
class PoolConfig:
    """Rounds, the budget of each phase, the share of force-law episodes in a team phase."""

    rounds: int = param(2, lo=1, hi=50, doc="evader phases, each followed by a team phase against the grown pool")
    team_episodes: int = param(150_000, lo=1, doc="MAPPO episodes of each team phase after the first (the first: "
                               "mappo.episodes)")
    evader_episodes: int = param(1_000_000, lo=1, doc="episodes of each evader phase (a best response, PPO; the "
                                 "default is `aerosurv train --side ufv`'s)")
    force_law_share: float = param(0.5, lo=0.0, hi=1.0, doc="share of a team phase's episodes whose UFV flies "
                                   "the force law (the rest: the pool's evaders, equally)")
    if_blocked: str = param("either", choices=tuple(IF_BLOCKED), doc="what each evader phase's best response "
                            "prefers where it cannot get through (`aerosurv train --side ufv --if-blocked`)")
