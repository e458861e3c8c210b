"""Scenario mixtures: the sub-missions a MAPPO team trains across (`training.scenarios`).

Why: an all-weather team must meet every operating condition in every batch, not one after another
(it would forget the first). A scenario contributes only its operating-condition sections (weather,
sensing, comms, attrition); everything else is the base mission's. A scenario file whose physics
differ from the base is refused: the team would learn a world it is never evaluated in. Episode k
of a run flies in scenario k mod S (S scenarios, in the listed order), a pure function of the
episode's number, so every batch mixes them evenly and a resumed run replays the same split.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.scenario_rules import CALM, CONDITIONS, load_scenario


def conditions(mission: Mission) -> dict[str, object]:
    """The four condition sections of a mission, by name."""
    return {section: getattr(mission, section) for section in CONDITIONS}


def _load(name: str) -> Mission:
    return load_scenario(name, mission_io.load)


def sub_missions(mission: Mission) -> tuple[tuple[str, Mission], ...]:
    """(name, mission) per scenario: the base mission with that scenario's conditions; (('', mission),) when the
    mission lists none."""
    if not mission.training.scenarios:
        return (("", mission),)
    base = dataclasses.replace(mission, training=dataclasses.replace(mission.training, scenarios=()))
    out = []
    for name in mission.training.scenarios:
        sections = {s: cls() for s, cls in CONDITIONS.items()} if name == CALM else conditions(_load(name))
        out.append((name, dataclasses.replace(base, **sections)))
    return tuple(out)


def split(index: np.ndarray, count: int) -> list[np.ndarray]:
    """Positions of the episodes (by their run numbers `index`) that fly in each of `count` scenarios."""
    which = np.asarray(index) % count
    return [np.flatnonzero(which == k) for k in range(count)]


def record(subs: tuple[tuple[str, Mission], ...]) -> dict[str, dict]:
    """What a checkpoint keeps of a mixture: each scenario's conditions (a resume must see the same ones)."""
    return {name: {s: dataclasses.asdict(v) for s, v in conditions(m).items()} for name, m in subs if name}
