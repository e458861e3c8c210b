"""Missions, seeds, worlds and policies: what every job starts from."""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import seeds
from aerosurv_fdm.mission import Mission

if TYPE_CHECKING:
    from aerosurv_fdm.policies import Policy
    from aerosurv_fdm.world.base import World


# --- missions and seeds ----------------------------------------------------------------------------------------


def load_mission(source: str | Path | None = None,
                 overrides: Mapping[str, Any] | Iterable[str] = ()) -> Mission:
    """A mission from a preset name ('paper-cond2'), a YAML path, or None for the quick start's.

    `overrides` change fields as `--set` does: {"ufv.far_field": "continuous"} or ["ufv.far_field=continuous"].
    A wrong field raises MissionError naming the field, the file or override, and what was expected.
    """
    if isinstance(overrides, Mapping):
        overrides = [f"{key}={json.dumps(value)}" for key, value in overrides.items()]
    return mission_mod.load(source, tuple(overrides))


def mission_presets() -> list[str]:
    """The names of the missions that ship with the package (`load_mission(name)` takes them): 'paper-cond2',
    and 'scenarios/windy' for the scenario presets."""
    return mission_mod.preset_names()


DEFAULT_MISSION = mission_mod.DEFAULT_MISSION.stem  # what `load_mission(None)` loads


def mission_path(source: str | Path | None) -> Path:
    """The file `load_mission(source)` reads."""
    return mission_mod.resolve_path(source)


def mission_yaml(mission: Mission) -> str:
    """The mission fully resolved, as YAML (what a run folder keeps, and `aerosurv check` prints)."""
    return mission_mod.dumps(mission)


def default_seed(mission: Mission, seed: int | None = None) -> int:
    """The root seed an evaluation or flight draws its episodes from: `seed` if given, else the mission's
    held-out seed, whose episodes no training run of the mission ever sees (docs/seeds.md)."""
    return seeds.held_out(mission.seed) if seed is None else seed


# --- worlds and policies ---------------------------------------------------------------------------------------


def make_world(mission: Mission, backend: str = "kinematic", radius_km: float | None = None) -> World:
    """A world of `backend` ('kinematic' or 'jsbsim') for the mission; `reset(episodes)`, then `step(actions)`."""
    from aerosurv_fdm.world.backends import make_world as make

    return make(mission, backend, radius_km)


def make_policy(spec: str | Path, mission: Mission, greedy: bool = False) -> Policy:
    """'random', 'pursuit', 'intercept', 'encircle', 'pretrained:NAME' (a shipped team), a trained run folder or
    checkpoint (PSw/EV or MAPPO), or a user's 'module:Name' (policies.resolve)."""
    from aerosurv_fdm.policies.resolve import make_policy as make

    return make(str(spec), mission, greedy=greedy)


def pretrained_teams() -> list[dict[str, Any]]:
    """One summary row per shipped pretrained team: what trained it and its measured evaluation."""
    from aerosurv_fdm.policies.pretrained import summary, teams

    return [summary(t) for t in teams()]


def pretrained_card(name: str) -> dict[str, Any]:
    """A shipped team's whole model card, after its weights' checksum is checked (one-line error if not)."""
    from aerosurv_fdm.policies.pretrained import team

    shipped = team(name)
    shipped.verified()
    return shipped.card
