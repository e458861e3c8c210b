"""The library's front door: load a mission, make a world and a policy, train, evaluate, fly, or run the whole job.

Why: everything the CLI does is reachable from Python with typed results (dataclasses with attributes and
`to_dict()`), so a notebook or another program never parses command output, and the commands stay a thin
face over these functions. Heavy parts (numba kernels, matplotlib, JSBSim, torch) load only when a function
that needs them is called.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import seeds
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.parallel import ClusterError, Workers
from aerosurv_fdm.results import FLIGHT_FIELDS, Evaluation, Flight, PilotRun
from aerosurv_fdm.world.backends import BACKENDS  # the names only: no world is imported before one is made

if TYPE_CHECKING:
    from aerosurv_fdm.parallel import Ticker
    from aerosurv_fdm.pipeline import Trained, TrainingProgress
    from aerosurv_fdm.policies import Policy
    from aerosurv_fdm.world.base import World

__all__ = ["BACKENDS", "DEFAULT_MISSION", "ClusterError", "Mission", "Workers", "default_seed", "draw_evaluation",
           "evaluate_policy", "fly", "load_mission", "load_signing_key", "make_policy", "make_signing_key",
           "make_world", "mission_path", "mission_presets", "mission_yaml", "run_pilot", "train",
           "write_per_episode"]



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
    """The names of the missions that ship with the package (`load_mission(name)` takes them)."""
    return sorted(path.stem for path in mission_mod.MISSIONS_DIR.glob("*.yaml"))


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
    """'random', 'pursuit', 'intercept', or a trained run folder or checkpoint (PSw/EV or MAPPO)."""
    from aerosurv_fdm.policies.resolve import make_policy as make

    return make(str(spec), mission, greedy=greedy)


def train(mission: Mission, run_dir: str | Path | None = None, *, episodes: int | None = None,
          resume: bool = False, progress: TrainingProgress | None = None) -> Trained:
    """Train the mission's learner (`training.learner`: PSw/EV or MAPPO) into `run_dir`.

    `run_dir` defaults to runs/<mission>__s<seed>; `episodes` to the mission's plan; `resume` continues the
    folder's run (to the result an uninterrupted run gives). Returns the summary and the trained policy, the
    one `run_pipeline` evaluates.
    """
    from aerosurv_fdm.learn.trainer import default_run_dir
    from aerosurv_fdm.pipeline import LEARNERS

    run_dir = Path(run_dir) if run_dir is not None else default_run_dir(mission)
    return LEARNERS[mission.training.learner](mission, run_dir, episodes, progress, resume=resume)


# --- evaluation ------------------------------------------------------------------------------------------------


def evaluate_policy(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1000, seed: int | None = None,
                    backend: str = "kinematic", record: int = 0, workers: int | Workers = 1, greedy: bool = False,
                    chunk: int | None = None, progress: Ticker | None = None) -> Evaluation:
    """Outcome rates of a policy (an object or a `make_policy` spec) on `episodes` seeded episodes.

    The episodes of a seed (default: the mission's held-out seed, `default_seed`) are the same for every
    policy and backend; `record` keeps the trajectories of the first few; `workers` > 1 spreads the
    episodes over Ray, `chunk` at a time (the same outcomes, episode for episode); `progress` counts them.
    """
    name = str(policy) if isinstance(policy, (str, Path)) else type(policy).__name__
    workers = workers if isinstance(workers, Workers) else Workers(workers)
    seed = default_seed(mission, seed)
    result, runner = _run(mission, policy, backend, episodes, seed, record, workers, None, greedy, chunk, progress)
    if workers.uses_ray:
        result = dataclasses.replace(result, ray={"workers": workers.count, "address": workers.address or "local",
                                                  "startup_s": round(runner.startup_s, 3),
                                                  **runner.placement.summary()})
    return result.labelled(mission.name, name, backend, seed)


def write_per_episode(path: str | Path, result: Evaluation) -> Path:
    """One CSV row per episode (episode, outcome, steps), in episode order: what two runs are compared by."""
    from aerosurv_fdm.evaluate import write_per_episode as write

    return write(Path(path), result)


def draw_evaluation(result: Evaluation, mission: Mission, out: str | Path, title: str) -> list[Path]:
    """A PNG of every recorded trajectory of `result` in `out` (named <backend>-<policy>-episodeNNN.png)."""
    from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

    return plot_trajectories(list(result.trajectories), mission.detection.radius_km, Path(out),
                             f"{result.backend}-{result.policy}", title=title)


def fly(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1, seed: int | None = None,
        workers: int = 1) -> list[Flight]:
    """Fly the first `episodes` seeded episodes (those of `evaluate_policy`) in JSBSim; log every aircraft."""
    from aerosurv_fdm.recorders import FlightLog
    from aerosurv_fdm.results import outcome_name

    result, _ = _run(mission, policy, "jsbsim", episodes, default_seed(mission, seed), episodes, Workers(workers),
                     FlightLog)
    flights = []
    for e, (rows, trajectory) in enumerate(zip(result.records, result.trajectories)):
        columns = {f: np.array([[s[f] for s in searcher] for searcher in rows]) for f in FLIGHT_FIELDS}
        flights.append(Flight(episode=e, outcome=outcome_name(int(result.outcomes[e])), steps=int(result.steps[e]),
                              t_s=np.array([s["t_s"] for s in rows[0]]), trajectory=trajectory, **columns))
    return flights


def _run(mission: Mission, policy: Policy | str | Path, backend: str, episodes: int, seed: int, record: int,
         workers: Workers, recorder: Any, greedy: bool = False, chunk: int | None = None,
         progress: Ticker | None = None) -> tuple[Evaluation, Any]:
    """One seeded evaluation through `EvalTask`, in this process or on Ray workers; the result and its runner."""
    from aerosurv_fdm import evaluate
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    if isinstance(policy, (str, Path)):
        policy = make_policy(policy, mission, greedy=greedy)
    task = evaluate.EvalTask(mission, backend, policy, draw_episodes(rng(seed, "episodes"), episodes), seed,
                             record=record, recorder=recorder)
    return evaluate.run(task, workers, chunk, progress)


# --- MAVLink pilot and signing keys ----------------------------------------------------------------------------


def run_pilot(mission: Mission, policy: Policy | str | Path, link: str, *, seed: int | None = None,
              signing_key: str | Path | None = None, greedy: bool = False, idle_timeout_s: float = 30.0,
              on_ready: Any = None) -> PilotRun:
    """Fly a MAVLink fleet (`aerosurv fly --guidance mavlink --pilot-link`) from its telemetry alone, with
    `policy`, until the fleet announces the end of its run. `on_ready()` is called once the link is open.

    `seed` (default `default_seed`) must be the fleet's: the policy's per-decision numbers come from it.
    """
    from aerosurv_fdm.geodesy import LocalFrame
    from aerosurv_fdm.mavlink import link as links
    from aerosurv_fdm.mavlink.session import make_pilot

    key = load_signing_key(signing_key) if signing_key else None
    if isinstance(policy, (str, Path)):
        policy = make_policy(policy, mission, greedy=greedy)
    transport = links.open_link(link)
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    pilot = make_pilot(mission, policy, transport, default_seed(mission, seed), key, frame)
    if on_ready is not None:
        on_ready()
    try:
        pilot.run(idle_timeout_s=idle_timeout_s, what=f"the fleet at {link}")
    finally:
        transport.close()
    return PilotRun(decisions=pilot.stats["decisions"], outcomes=tuple(pilot.outcomes), counters=dict(pilot.stats))


def make_signing_key(path: str | Path, *, force: bool = False, parents: bool = False) -> str:
    """Write a new MAVLink2 signing key file (mode 0600) for `--signing-key`; returns its MAVProxy passphrase.

    `parents` creates a missing folder; without it a missing folder is an AerosurvError, as an existing file
    is without `force`.
    """
    from aerosurv_fdm.mavlink.signing import generate

    path = Path(path)
    if path.is_dir():
        raise AerosurvError(f"{path} is a folder; give the key file's name")
    if not path.parent.is_dir():
        if not parents:
            raise AerosurvError(f"{path.parent}: no such folder; pass --parents to create it")
        path.parent.mkdir(parents=True)
    return generate(path, force=force)


def load_signing_key(path: str | Path) -> bytes:
    """The key in a passphrase file from `make_signing_key` (AerosurvError if unusable or readable by others)."""
    from aerosurv_fdm.mavlink.signing import load_key

    return load_key(Path(path))
