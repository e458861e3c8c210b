"""Suites: a named list of scenarios (a mission and its overrides), read and validated before anything runs.

Why validate up front: a bench runs for minutes to hours, so a missing mission or a bad override must stop it
at the start with the file and line of the entry, not after the first scenarios have run. A suite file is a
list of entries, or a mapping with `description`, `backend`, `episodes` (the suite's defaults) and `scenarios`
(that list). An entry is `{mission: NAME_OR_PATH, name: LABEL, set: [key=value, ...]}`; a mission ending in
`*` stands for every preset it matches under missions/ (`scenarios/*`), found when the bench runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.resources import data_dir
from aerosurv_fdm.scenario_rules import is_mixture

SUITES_DIR = Path(__file__).resolve().parent / "suites"
ENTRY_KEYS = ("mission", "name", "set")
SUITE_KEYS = ("description", "backend", "episodes", "scenarios")


class SuiteError(AerosurvError):
    """A suite that cannot be run as written; the message names the file, the line and the entry."""


@dataclass(frozen=True)
class Scenario:
    """One column of the bench: a mission, resolved with its overrides."""

    name: str
    source: str  # the mission as the suite names it (preset name or path)
    overrides: tuple[str, ...]
    mission: Mission = field(repr=False)


@dataclass(frozen=True)
class Suite:
    name: str
    description: str
    scenarios: tuple[Scenario, ...]
    backend: str | None = None  # the suite's default world; None: kinematic
    episodes: int | None = None  # the suite's default episodes per cell


def suite_names() -> list[str]:
    """The suites shipped with the package (`aerosurv bench NAME`)."""
    return sorted(p.stem for p in SUITES_DIR.glob("*.yaml"))


def suite_path(source: str | Path) -> Path:
    """A suite file, or a shipped suite's file for a bare name."""
    path = Path(source)
    if path.exists() or path.suffix:
        return path
    return SUITES_DIR / f"{source}.yaml"


def load_suite(source: str | Path) -> Suite:
    """The suite `source` (a shipped name or a YAML path) with every mission loaded and checked."""
    path = suite_path(source)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        what = f"{path}: no such suite file" if Path(source).suffix else f"{source!r}: no such suite or file"
        raise SuiteError(f"{what} (shipped suites: {', '.join(suite_names())})") from None
    return loads(text, str(path), path.stem, path.parent)


def _lines(node: yaml.Node | None) -> list[int]:
    """The line of every entry of the scenario list, as the YAML file numbers them."""
    if isinstance(node, yaml.MappingNode):
        node = next((v for k, v in node.value if getattr(k, "value", None) == "scenarios"), None)
    return [item.start_mark.line + 1 for item in node.value] if isinstance(node, yaml.SequenceNode) else []


def loads(text: str, source: str, name: str, base: Path | None = None) -> Suite:
    """Parse and validate suite text; `source` names it in messages, a relative mission path is looked up
    beside it (in `base`) first."""
    try:
        raw = yaml.safe_load(text)
        lines = _lines(yaml.compose(text))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{source}:{mark.line + 1}" if mark else source
        raise SuiteError(f"{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    head: dict[str, Any] = raw if isinstance(raw, dict) else {"scenarios": raw}
    unknown = sorted(set(head) - set(SUITE_KEYS))
    if unknown:
        raise SuiteError(f"{source}: unknown key {unknown[0]!r} (a suite has {', '.join(SUITE_KEYS)})")
    entries = head.get("scenarios")
    if not isinstance(entries, list):
        raise SuiteError(f"{source}: expected a list of scenarios ({{mission: NAME, name: LABEL, set: [k=v]}})")
    episodes = head.get("episodes")
    if episodes is not None and (not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1):
        raise SuiteError(f"{source}: episodes must be a whole number of at least 1, got {episodes!r}")
    backend = head.get("backend")
    if backend is not None and backend not in ("kinematic", "jsbsim"):
        raise SuiteError(f"{source}: backend must be kinematic or jsbsim, got {backend!r}")
    scenarios: list[Scenario] = []
    for i, entry in enumerate(entries):
        where = f"{source}:{lines[i]}" if i < len(lines) else f"{source}: entry {i + 1}"
        scenarios += _entry(entry, where, base)
    seen: dict[str, int] = {}
    for s in scenarios:
        seen[s.name] = seen.get(s.name, 0) + 1
    doubled = [n for n, k in seen.items() if k > 1]
    if doubled:
        raise SuiteError(f"{source}: two scenarios are named {doubled[0]!r}; give one a `name:`")
    return Suite(name, str(head.get("description") or ""), tuple(scenarios), backend, episodes)


def _entry(entry: Any, where: str, base: Path | None) -> list[Scenario]:
    """The scenarios of one suite entry (several for a `*` pattern, none when it matches no preset)."""
    if isinstance(entry, str):
        entry = {"mission": entry}
    if not isinstance(entry, dict) or "mission" not in entry:
        raise SuiteError(f"{where}: expected {{mission: NAME_OR_PATH, name: LABEL, set: [key=value]}}")
    unknown = sorted(set(entry) - set(ENTRY_KEYS))
    if unknown:
        raise SuiteError(f"{where}: unknown key {unknown[0]!r} (an entry has {', '.join(ENTRY_KEYS)})")
    overrides = entry.get("set") or []
    if isinstance(overrides, str):
        overrides = [overrides]
    if not isinstance(overrides, list) or not all(isinstance(o, str) and "=" in o for o in overrides):
        raise SuiteError(f"{where}: `set` must be a list of key=value strings, got {overrides!r}")
    source = str(entry["mission"])
    if source.endswith("*"):
        if "name" in entry:
            raise SuiteError(f"{where}: a `*` entry names its scenarios after the presets; drop `name:`")
        folder = data_dir("missions")
        found = [p for p in sorted(folder.glob(f"{source}.yaml")) if not is_mixture(p)]  # a mixture trains, not flies
        return [_scenario(p.relative_to(folder).with_suffix("").as_posix(), str(p), p.stem, overrides, where)
                for p in found]
    label = entry.get("name") or (Path(source).stem + (" " + " ".join(overrides) if overrides else ""))
    beside = base / source if base is not None and Path(source).suffix and not Path(source).is_absolute() else None
    return [_scenario(source, str(beside) if beside and beside.exists() else source, str(label), overrides, where)]


def _scenario(source: str, path: str, name: str, overrides: list[str], where: str) -> Scenario:
    try:
        mission = mission_mod.load(path, tuple(overrides))
    except AerosurvError as exc:
        raise SuiteError(f"{where}: scenario {name!r}: {exc}") from None
    return Scenario(name, source, tuple(overrides), mission)
