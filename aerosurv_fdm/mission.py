"""Mission files: YAML -> frozen dataclasses, with strict, located validation.

Why: every run is a mission file, and results are only comparable when every open choice of
the paper is an explicit field. A wrong field must say which file, which line, which field
and what was expected, never a traceback, and never run with a silently ignored key.
"""

from __future__ import annotations

import dataclasses
import difflib
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from aerosurv_fdm import scenario_rules, seeds
from aerosurv_fdm.conditions import AttritionConfig, CommsConfig, SensingConfig, WeatherConfig
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.fields import param, with_sections
from aerosurv_fdm.learn.mappo_config import MappoConfig
from aerosurv_fdm.learn.pool_config import PoolConfig
from aerosurv_fdm.mavlink.config import MavlinkConfig
from aerosurv_fdm.resources import data_dir
from aerosurv_fdm.world.jsbsim.config import JsbsimConfig

SCHEMA_VERSION = 1
MISSIONS_DIR = data_dir("missions")
DEFAULT_MISSION = MISSIONS_DIR / "quickstart.yaml"
REPLACED = {  # fields of earlier missions -> what to write instead (a one-line fix, not "unknown key")
    "jsbsim.detection_rule": "'detection.rule' (along_flight -> simultaneous, decision_points -> paper), which now "
    "applies to both backends",
    "jsbsim.wind_speed_ms": "'weather.wind_speed_ms', which now applies to both worlds",
    "jsbsim.wind_from_deg": "'weather.wind_from_deg', which now applies to both worlds",
}
HASH_QUIET = {"state.observation": "paper"}  # fields added after runs were hashed: left out of a mission's hash
# (storage.mission_hash) while at this value, so those runs still resume and their cards still match


class MissionError(AerosurvError, ValueError):
    """A mission that cannot be run, with the place and the fix in the message."""


@dataclass(frozen=True)
class AreaConfig:
    radius_km: float = param(300.0, lo=0.0, lo_open=True, doc="surveillance circle radius")


@dataclass(frozen=True)
class SearcherConfig:
    count: int = param(3, lo=1, hi=12, doc="number of searchers")
    speed_kmh: float = param(300.0, lo=0.0, lo_open=True, doc="searcher ground speed")
    start_radius_km: float = param(100.0, lo=0.0, doc="ring radius of the start layout")
    start_angle_deg: float = param(90.0, doc="polar angle of searcher 0; the rest evenly spaced")
    start_heading: str = param(
        "outward", choices=("outward", "inward", "explicit"), doc="initial heading rule"
    )
    positions_km: tuple[tuple[float, float], ...] = param(
        [], doc="explicit start positions [[x, y], ...]; empty = ring layout"
    )
    headings_deg: tuple[float, ...] = param([], doc="explicit start headings (start_heading: explicit)")
    turn: str = param("instant", choices=("instant", "arc"), doc="instant heading change, or roll-in + arc")
    turn_bank_deg: float = param(30.0, lo=1.0, hi=80.0, doc="bank of the arc turn model")
    turn_delay_s: float = param(2.0, lo=0.0, hi=60.0, doc="roll-in delay of the arc turn model")


@dataclass(frozen=True)
class ActionConfig:
    deltas_deg: tuple[float, ...] = param(
        [-90.0, -45.0, 0.0, 45.0, 90.0], doc="heading change of each discrete action (+ = left)"
    )


@dataclass(frozen=True)
class UfvConfig:
    speed_kmh: float = param(450.0, lo=0.0, lo_open=True, doc="UFV speed")
    a1: float = param(-6.0, doc="attraction slope inside dth1 (Eq. 6)")
    b1: float = param(210.0, doc="attraction intercept (Eq. 6)")
    dth1_km: float = param(30.0, lo=0.0, doc="attraction threshold (Eq. 6)")
    far_field: str = param(
        "printed",
        choices=("printed", "continuous"),
        doc="attraction beyond dth1: printed = b1, continuous = a1*dth1 + b1",
    )
    a2: float = param(-0.3, doc="repulsion slope (Eq. 7)")
    b2: float = param(60.0, doc="repulsion intercept (Eq. 7)")
    dth2_km: float = param(200.0, lo=0.0, doc="repulsion range (Eq. 7)")


@dataclass(frozen=True)
class DetectionConfig:
    radius_km: float = param(50.0, lo=0.0, lo_open=True, doc="searcher sensing radius")
    rule: str = param(
        "simultaneous",
        choices=("simultaneous", "paper"),
        doc="simultaneous: searchers and UFV move at the same time and a detection is their distance at the "
        "same instant falling to the radius at any moment of the step; paper: the paper's discrete rule "
        "(searchers move, check against the UFV's old position, the UFV moves, check again)",
    )
    mode: str = param("point", choices=("point", "swept"),
                      doc="paper rule only: point check after moves, or closest approach to the still other")
    after_searcher_move: bool = param(True, doc="paper rule only: also check between the searchers' and the "
                                      "UFV's move")


@dataclass(frozen=True)
class FailureConfig:
    reached: bool = param(True, doc="UFV at its destination ends the episode")
    escaped: bool = param(True, doc="UFV outside the area ends the episode")
    timeout: bool = param(True, doc="t_max steps end the episode")
    t_max: int = param(50, lo=1, hi=100000, doc="time limit in decision steps")


@dataclass(frozen=True)
class RewardConfig:
    r: float = param(1.0, lo=0.0, lo_open=True, doc="reward constant of Eq. 1")


@dataclass(frozen=True)
class StateConfig:
    condition: int = param(2, choices=(1, 2), doc="1: (d, theta, phi); 2: plus (d_j, theta_j) of the others")
    distance_scale_km: float = param(600.0, lo=0.0, lo_open=True, doc="distance normalisation")
    observation: str = param("paper", choices=("paper", "rich"), doc="paper: the paper's state; rich: the paper's "
                             "entries, then teammates' headings, own place in the area, elapsed time and the radar "
                             "track's age (sentinel.state_size)")


@dataclass(frozen=True)
class LearnerConfig:
    gamma: float = param(0.9, lo=0.0, hi=1.0, doc="discount rate of Eq. 2")
    sigma: float = param(0.142, lo=0.0, lo_open=True, doc="kernel width of Eq. 4")
    centres_per_input: int = param(10, lo=1, hi=100, doc="grid centres per state input")
    eps: float = param(1e-5, lo=0.0, hi=0.5, lo_open=True, doc="kernel cut-off: units with phi < eps are skipped")
    eta: float = param(0.0, lo=0.0, doc="learning rate; 0 = auto (1 / median sum phi^2)")
    temperature: float = param(90.0, lo=0.0, lo_open=True, doc="Boltzmann temperature of Eq. 5")
    temperature_final: float = param(0.0, lo=0.0, doc="final temperature of a schedule; 0 = constant")
    schedule: str = param("constant", choices=("constant", "linear", "exponential"), doc="temperature schedule")


@dataclass(frozen=True)
class StageConfig:
    radius_km: float = param(300.0, lo=0.0, lo_open=True, doc="area radius of this stage")
    episodes: int = param(1000, lo=1, doc="episodes in this stage")
    ufv_speed_kmh: float = param(0.0, lo=0.0, doc="UFV speed in this stage; 0 = ufv.speed_kmh (MAPPO only)")


@dataclass(frozen=True)
class TrainingConfig:
    learner: str = param("psev", choices=("psev", "mappo"), doc="what `aerosurv train` learns: PSw/EV or MAPPO")
    episodes: int = param(20000, lo=1, doc="episodes in total (when no curriculum is given)")
    block: int = param(1000, lo=1, doc="episodes per metrics block and checkpoint")
    curriculum: tuple[StageConfig, ...] = param([], doc="transfer-learning stages; empty = one stage")
    scenarios: tuple[str, ...] = param([], doc="MAPPO only: train across these presets of missions/scenarios/ "
                                       "('calm' = no degradation), episode k in scenario k mod their count")


@dataclass(frozen=True)
@with_sections  # every section below defaults to its own defaults
class Mission:
    schema_version: int = param(SCHEMA_VERSION, choices=(SCHEMA_VERSION,), doc="mission format version")
    name: str = param("unnamed", doc="label for runs and plots")
    seed: int = param(1, lo=0, doc="training seed in [0, 2**32): training draws from it, evaluation without "
                      "--seed from its held-out seed (docs/seeds.md)")
    dt_h: float = param(0.1, lo=0.0, lo_open=True, doc="decision step length")
    area: AreaConfig
    searchers: SearcherConfig
    actions: ActionConfig
    ufv: UfvConfig
    detection: DetectionConfig
    failures: FailureConfig
    reward: RewardConfig
    state: StateConfig
    learner: LearnerConfig
    training: TrainingConfig
    mappo: MappoConfig
    pool: PoolConfig
    weather: WeatherConfig
    sensing: SensingConfig
    comms: CommsConfig
    attrition: AttritionConfig
    jsbsim: JsbsimConfig
    mavlink: MavlinkConfig

    @property
    def stages(self) -> tuple[StageConfig, ...]:
        """Curriculum stages, or one stage of `training.episodes` in the mission's own area."""
        if self.training.curriculum:
            return self.training.curriculum
        return (StageConfig(radius_km=self.area.radius_km, episodes=self.training.episodes),)

    @property
    def total_episodes(self) -> int:
        return sum(stage.episodes for stage in self.stages)

    def to_dict(self) -> dict[str, Any]:
        return _plain(dataclasses.asdict(self))


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# --- loading ---------------------------------------------------------------------------------


class _Located:
    """Where each value of a YAML document came from (dotted path -> line)."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.lines: dict[str, int] = {}
        self.overrides: set[str] = set()

    def where(self, path: str) -> str:
        probe = path
        while probe:
            if probe in self.overrides:
                return f"--set {probe}"
            probe = probe.rpartition(".")[0]
        probe = path
        while probe and probe not in self.lines:
            probe = probe.rpartition(".")[0]
        line = self.lines.get(probe)
        return f"{self.source}:{line}" if line else self.source

    def error(self, path: str, problem: str) -> MissionError:
        return MissionError(f"{self.where(path)}: field '{path}': {problem}")


def _from_node(node: yaml.Node, path: str, loc: _Located) -> Any:
    loc.lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            key = str(yaml.safe_load(yaml.serialize(key_node)))
            sub = f"{path}.{key}" if path else key
            if key in out:
                loc.lines[sub] = key_node.start_mark.line + 1
                raise loc.error(sub, "appears twice")
            loc.lines[sub] = key_node.start_mark.line + 1
            out[key] = _from_node(value_node, sub, loc)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_from_node(item, f"{path}.{i}", loc) for i, item in enumerate(node.value)]
    return yaml.safe_load(yaml.serialize(node))


def _parse_yaml(text: str, source: str, loc: _Located) -> dict[str, Any]:
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = f":{mark.line + 1}" if mark else ""
        raise MissionError(f"{source}{line}: not valid YAML: {exc.problem or exc}") from None
    except yaml.YAMLError as exc:
        raise MissionError(f"{source}: not valid YAML: {exc}") from None
    if node is None:
        return {}
    if not isinstance(node, yaml.MappingNode):
        raise MissionError(f"{source}:1: a mission must be a mapping of sections, got {node.tag}")
    return _from_node(node, "", loc)


def _describe(hint: Any) -> str:
    origin = typing.get_origin(hint)
    if origin is tuple:
        return f"a list of {_describe(typing.get_args(hint)[0])}"
    if dataclasses.is_dataclass(hint):
        return f"a mapping with keys {', '.join(f.name for f in dataclasses.fields(hint))}"
    return {float: "a number", int: "an integer", bool: "true or false", str: "a string"}.get(hint, str(hint))


def _convert(value: Any, hint: Any, path: str, loc: _Located, meta: dict[str, Any]) -> Any:
    """Check `value` against the type hint and bounds; return it in its frozen form."""
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, path, loc)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, list):
            raise loc.error(path, f"expected {_describe(hint)}, got {value!r}")
        if args[-1] is Ellipsis:
            return tuple(_convert(v, args[0], f"{path}.{i}", loc, meta) for i, v in enumerate(value))
        if len(value) != len(args):
            raise loc.error(path, f"expected a list of {len(args)} numbers, got {value!r}")
        return tuple(_convert(v, a, f"{path}.{i}", loc, meta) for i, (v, a) in enumerate(zip(value, args)))
    if origin in (typing.Union, types.UnionType):
        return _convert(value, next(a for a in typing.get_args(hint) if a is not type(None)), path, loc, meta)
    ok = {
        bool: isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        float: isinstance(value, (int, float)) and not isinstance(value, bool),
        str: isinstance(value, str),
    }[hint]
    if not ok:
        raise loc.error(path, f"expected {_describe(hint)}, got {value!r}")
    value = float(value) if hint is float else value
    if hint is float and value != value:
        raise loc.error(path, "expected a number, got NaN")
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        close = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
        hint_txt = f" (did you mean '{close[0]}'?)" if close else ""
        raise loc.error(path, f"expected one of {list(choices)}, got {value!r}{hint_txt}")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None and (value < lo or (meta.get("lo_open") and value == lo)):
        bound = f"> {lo}" if meta.get("lo_open") else f">= {lo}"
        raise loc.error(path, f"expected a value {bound}, got {value!r}")
    if hi is not None and value > hi:
        raise loc.error(path, f"expected a value <= {hi}, got {value!r}")
    return value


def _build(cls: type, raw: Any, path: str, loc: _Located) -> Any:
    if not isinstance(raw, dict):
        raise loc.error(path or "<top>", f"expected {_describe(cls)}, got {raw!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in raw:
        sub = f"{path}.{key}" if path else str(key)
        if sub in REPLACED:
            raise loc.error(sub, f"was replaced by {REPLACED[sub]}")
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1)
            suggestion = f"; did you mean '{close[0]}'?" if close else ""
            raise loc.error(sub, f"unknown key{suggestion} (known: {', '.join(fields)})")
    values = {}
    for name, value in raw.items():
        sub = f"{path}.{name}" if path else name
        values[name] = _convert(value, hints[name], sub, loc, dict(fields[name].metadata))
    return cls(**values)


def _check_consistency(m: Mission, loc: _Located) -> None:
    """Cross-field rules that no single field's bounds can express."""
    s = m.searchers
    try:
        seeds.check_training(m.seed)
    except ValueError as exc:
        raise loc.error("seed", str(exc)) from None
    if m.detection.radius_km >= m.area.radius_km:
        raise loc.error("detection.radius_km", f"must be smaller than area.radius_km ({m.area.radius_km})")
    for i, stage in enumerate(m.stages if m.training.curriculum else ()):
        if m.detection.radius_km >= stage.radius_km:
            raise loc.error(f"training.curriculum.{i}.radius_km", "must exceed detection.radius_km")
        if stage.ufv_speed_kmh and m.training.learner != "mappo":
            raise loc.error(f"training.curriculum.{i}.ufv_speed_kmh", "a staged UFV speed is a MAPPO option "
                            "(training.learner: mappo); PSw/EV's transfer stages change the radius only")
    if s.positions_km and len(s.positions_km) != s.count:
        raise loc.error("searchers.positions_km", f"has {len(s.positions_km)} entries for {s.count} searchers")
    if s.start_heading == "explicit" and len(s.headings_deg) != s.count:
        raise loc.error("searchers.headings_deg", f"needs {s.count} headings when start_heading is explicit")
    if s.headings_deg and s.start_heading != "explicit":
        raise loc.error("searchers.headings_deg", "is only used with start_heading: explicit")
    if len(m.actions.deltas_deg) < 2:
        raise loc.error("actions.deltas_deg", "needs at least two actions")
    if not (m.failures.reached or m.failures.escaped or m.failures.timeout):
        raise loc.error("failures", "switches every failure off: an episode could never end")
    if m.detection.rule == "simultaneous" and m.detection.mode != "point":
        raise loc.error("detection.mode", "swept is a paper-rule option; the simultaneous rule already checks "
                        "every instant of the step (use detection.rule: paper with it)")
    if m.detection.rule == "simultaneous" and not m.detection.after_searcher_move:
        raise loc.error("detection.after_searcher_move", "is a paper-rule option; the simultaneous rule has no "
                        "separate searcher move (use detection.rule: paper with it)")
    if m.learner.schedule != "constant" and m.learner.temperature_final <= 0:
        raise loc.error("learner.temperature_final", f"must be > 0 for the {m.learner.schedule} schedule")
    if m.training.scenarios:
        problem = scenario_rules.problem(m, load)
        if problem is not None:
            raise loc.error(*problem)


def _set_override(raw: dict[str, Any], assignment: str, loc: _Located) -> None:
    key, sep, text = assignment.partition("=")
    if not sep or not key:
        raise MissionError(f"--set {assignment!r}: expected key.sub=value")
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        raise MissionError(f"--set {assignment!r}: value is not valid YAML") from None
    node = raw
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise MissionError(f"--set {assignment!r}: '{part}' is not a section")
    node[parts[-1]] = value
    loc.overrides.add(key)


def preset_names() -> list[str]:
    """The shipped presets by the names `load` takes: 'paper-cond2', and 'scenarios/windy' for those in
    missions/scenarios/."""
    return sorted(p.relative_to(MISSIONS_DIR).with_suffix("").as_posix() for pattern in ("*.yaml", "scenarios/*.yaml")
                  for p in MISSIONS_DIR.glob(pattern))


def resolve_path(name: str | Path | None) -> Path:
    """A mission path, or a preset name looked up in missions/ ('paper-cond2', 'scenarios/windy')."""
    if name is None:
        return DEFAULT_MISSION
    path = Path(name)
    if path.exists() or path.suffix:
        return path
    return MISSIONS_DIR / f"{name}.yaml"


def loads(text: str, source: str = "<string>", overrides: tuple[str, ...] = ()) -> Mission:
    """Parse and validate mission text; `overrides` are `key.sub=value` strings."""
    loc = _Located(source)
    raw = _parse_yaml(text, source, loc)
    for assignment in overrides:
        _set_override(raw, assignment, loc)
    mission = _build(Mission, raw, "", loc)
    _check_consistency(mission, loc)
    return mission


def load(name: str | Path | None = None, overrides: tuple[str, ...] = ()) -> Mission:
    """Load a mission file (or preset name; None = the quick-start default)."""
    path = resolve_path(name)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        known = ", ".join(preset_names())
        raise MissionError(f"{path}: no such mission file (presets: {known})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MissionError(f"{path}: cannot read: {exc}") from None
    return loads(text, str(path), overrides)


def dumps(mission: Mission) -> str:
    """The resolved mission as YAML (saved with every run so it can be re-run exactly)."""
    return yaml.safe_dump(mission.to_dict(), sort_keys=False)
