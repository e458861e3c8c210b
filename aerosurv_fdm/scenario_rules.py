"""Which scenario mixtures can be trained (`training.scenarios`): the names, and the check mission loading runs.

Why here: mission loading runs this check (a bad entry is one located line), so it must not import the
mission loader; `scenarios` builds the sub-missions from the names this module accepts.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from aerosurv_fdm.conditions import AttritionConfig, CommsConfig, SensingConfig, WeatherConfig
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.resources import data_dir

CALM = "calm"  # the reserved name of no degradation: the neutral default of every condition section
CONDITIONS = {"weather": WeatherConfig, "sensing": SensingConfig, "comms": CommsConfig, "attrition": AttritionConfig}
PHYSICS = ("dt_h", "area", "searchers", "actions", "ufv", "detection", "failures", "reward", "state")
FOLDER = data_dir("missions") / "scenarios"


def known() -> list[str]:
    """The names a `training.scenarios` entry may take: calm and the presets that are not mixtures themselves."""
    return [CALM, *sorted(p.stem for p in FOLDER.glob("*.yaml") if not is_mixture(p))]


def is_mixture(path: Path) -> bool:
    """Whether a mission file is a training mixture (`training.scenarios`), not itself a scenario."""
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return False  # not a mixture; loading it as a scenario reports what is wrong, with its line
    return isinstance(raw, dict) and bool((raw.get("training") or {}).get("scenarios"))


def path_of(name: str) -> Path:
    return FOLDER / f"{name}.yaml"


def load_scenario(name: str, load: Callable[..., Any]) -> Any:
    """A scenario's mission through the mission loader `load` (its own scenario list is dropped: it contributes
    conditions only)."""
    return load(path_of(name), ("training.scenarios=[]",))


def problem(mission: Any, load: Callable[..., Any]) -> tuple[str, str] | None:
    """(field, what is wrong) for the first entry of `training.scenarios` that cannot be trained; None if all can.

    `load` is the mission loader (mission.load): passed in, so that this check, which mission loading runs,
    does not import the loader it serves."""
    if mission.training.learner != "mappo":
        return "training.scenarios", "a scenario mixture is a MAPPO option (training.learner: mappo)"
    moved = [f"{s}.{f.name}" for s, cls in CONDITIONS.items() for f in dataclasses.fields(cls)
             if getattr(getattr(mission, s), f.name) != getattr(cls(), f.name)]
    if moved:
        return moved[0], ("must stay neutral when training.scenarios is given: the scenarios set the training "
                          "conditions (list a scenario instead, or 'calm')")
    names = known()
    for i, name in enumerate(mission.training.scenarios):
        where = f"training.scenarios.{i}"
        if name in mission.training.scenarios[:i]:
            return where, f"scenario {name!r} appears twice"
        if name not in names:
            close = difflib.get_close_matches(name, names, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            return where, f"no scenario {name!r}{hint}; known: {', '.join(names)}"
        if name == CALM:
            continue
        try:
            scenario = load_scenario(name, load)
        except AerosurvError as exc:
            return where, f"scenario {name!r} does not load: {exc}"
        differ = [s for s in PHYSICS if _physics(scenario, s) != _physics(mission, s)]
        if differ:
            return where, (f"scenario {name!r} flies other physics than this mission ({', '.join(differ)} differ); "
                           "a scenario may change only weather, sensing, comms and attrition")
    return None


def _physics(mission: Any, section: str) -> Any:
    """A PHYSICS section as scenarios must share it: `state.observation` is how the team reads the state, not
    the world it flies, and the base mission's applies to every scenario (`scenarios.sub_missions`)."""
    value = getattr(mission, section)
    return dataclasses.replace(value, observation="paper") if section == "state" else value
