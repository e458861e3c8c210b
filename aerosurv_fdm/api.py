"""The library's front door: load a mission, make a world and a policy, train, evaluate, fly, or run the whole job.

Why: everything the CLI does is reachable from Python with typed results (dataclasses with attributes and
`to_dict()`), so a notebook or another program never parses command output, and the commands stay a thin
face over these functions. Heavy parts (numba kernels, matplotlib, JSBSim, torch) load only when a function
that needs them is called.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterable, Mapping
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
    from aerosurv_fdm.flightfiles.files import FlightFiles
    from aerosurv_fdm.flightfiles.record import FlightRecord
    from aerosurv_fdm.flylog import FlownEpisode
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mavlink.session import FlyOptions
    from aerosurv_fdm.mavlink.tlog_episodes import Episode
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


# flight files ----------------------------------------------------------------------------------------------
# One record of a flown flight (flightfiles.record), filled from any source, written in any viewer's format:
# Tacview ACMI, KML, a browser replay; and a mission as a QGroundControl plan (docs/flight-files.md).


def flight_record(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1, seed: int | None = None,
                  backend: str = "kinematic", workers: int = 1) -> FlightRecord:
    """Fly the first `episodes` seeded episodes on `backend` ('kinematic' or 'jsbsim') and keep them as a record."""
    from aerosurv_fdm.parallel import Workers

    name = _name(policy)
    files = flight_files(mission, f"{mission.name}, policy {name}")
    fly_logged(mission, policy, backend=backend, episodes=episodes, seed=seed, workers=Workers(workers), files=files,
               name=name)
    return files.record


def flight_files(mission: Mission, title: str, acmi: str | Path | None = None, kml: str | Path | None = None,
                 html: str | Path | None = None) -> FlightFiles:
    """The flight files a flight of `mission` writes as it goes (any path None: that file is not written)."""
    from aerosurv_fdm.flightfiles.build import empty_record
    from aerosurv_fdm.flightfiles.files import FlightFiles

    return FlightFiles(empty_record(mission, title), acmi, kml, html)


def read_tlog(path: str | Path, mission: Mission | None = None) -> FlightRecord:
    """A tlog's flight as a record (the area from `mission`, else from the flight; see flightfiles.from_tlog)."""
    episodes, _, cfg = replay_episodes(path, mission)
    return replay_record(episodes, cfg, mission.name if mission else Path(path).name, mission)


def write_acmi(record: FlightRecord, path: str | Path) -> Path:
    """The record as Tacview ACMI 2.2 text, every episode one after another."""
    from aerosurv_fdm.flightfiles.acmi import write_acmi as write

    return write(path, record)


def write_kml(record: FlightRecord, path: str | Path) -> Path:
    """The record as KML: a folder per episode, a gx:Track per aircraft."""
    from aerosurv_fdm.flightfiles.kml import write_kml as write

    return write(path, record)


def write_html(record: FlightRecord, path: str | Path) -> Path:
    """The record as one self-contained HTML replay."""
    from aerosurv_fdm.flightfiles.html_replay import write_html as write

    return write(path, record)


def check_path(path: str | Path) -> Path:
    """An output file's path, refused in one line (AerosurvError) if it is a folder or its folder is missing."""
    from aerosurv_fdm.flightfiles.files import check_path as check

    return check(path)


def write_plan(mission: Mission, path: str | Path) -> Path:
    """The mission as a QGroundControl .plan: fence, rally points, every searcher's mission items."""
    from aerosurv_fdm.flightfiles.qgc_plan import write_plan as write

    return write(path, mission)


def fly_logged(mission: Mission, policy: Policy | str | Path, *, backend: str = "jsbsim", episodes: int = 1,
               seed: int | None = None, workers: Any = None, out: str | Path | None = None,
               files: FlightFiles | None = None, on_episode: Callable[[FlownEpisode], None] | None = None,
               name: str | None = None) -> tuple[list[FlownEpisode], Any]:
    """`aerosurv fly` without MAVLink: the episodes flown directly on `backend`, a CSV per searcher and a picture
    per episode in `out`, the flight `files`; (the episodes, the Ray runner or None). `name` names the policy in
    the pictures' titles (default: the spec given)."""
    from aerosurv_fdm.flylog import fly_direct
    from aerosurv_fdm.parallel import Workers

    return fly_direct(mission, _policy(mission, policy), name or _name(policy), backend, episodes,
                      default_seed(mission, seed), workers or Workers(1),
                      Path(out) if out is not None else None, files, on_episode)


def fly_options(guidance: str | None = None, gcs: Iterable[str] = (), speed: float | None = None,
                tlog: str | Path | None = None, signing_key: str | Path | None = None,
                pilot_link: str | None = None) -> FlyOptions:
    """How a MAVLink flight is wired (speed None: real time with a ground station, else as fast as possible)."""
    from aerosurv_fdm.flylog import fly_options as options

    return options(guidance, list(gcs), speed, Path(tlog) if tlog else None,
                   Path(signing_key) if signing_key else None, pilot_link)


def fly_mavlink_logged(mission: Mission, policy: Policy | str | Path, opts: FlyOptions, *, backend: str = "jsbsim",
                       episodes: int = 1, seed: int | None = None, out: str | Path | None = None,
                       files: FlightFiles | None = None, on_episode: Callable[[int, int, int], None] | None = None,
                       notify: Callable[[str], None] | None = None, name: str | None = None) -> dict[str, Any]:
    """`aerosurv fly` over MAVLink (the fleet, its links, the pilot, the tlog) with the same logs and files."""
    from aerosurv_fdm.flylog import fly_mavlink

    return fly_mavlink(mission, _policy(mission, policy), name or _name(policy), opts, backend, episodes,
                       default_seed(mission, seed), Path(out) if out is not None else None, files,
                       on_episode, notify)


def replay_episodes(path: str | Path, mission: Mission | None = None) -> tuple[list[Episode], int, MavlinkConfig]:
    """A tlog cut into episodes: (episodes, frames read, the MAVLink identities used to name the vehicles)."""
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mavlink.tlog_episodes import read_episodes

    cfg = mission.mavlink if mission else MavlinkConfig()
    episodes, frames = read_episodes(Path(path), cfg)
    return episodes, frames, cfg


def replay_record(episodes: list[Episode], cfg: MavlinkConfig, title: str, mission: Mission | None = None
                  ) -> FlightRecord:
    """Episodes read from a tlog as a flight record."""
    from aerosurv_fdm.flightfiles.from_tlog import record_from_tlog

    return record_from_tlog(episodes, cfg, title, mission)


def draw_replay(episodes: list[Episode], cfg: MavlinkConfig, heading: str, out: str | Path) -> None:
    """One panel per tlog episode as a PNG."""
    from aerosurv_fdm.plots import draw_replay as draw

    draw(episodes, cfg, heading, Path(out))


def stream_tlog(path: str | Path, url: str, speed: float = 1.0) -> int:
    """Send a tlog's vehicle frames to `url` at `speed` times the recorded pace; the number of frames sent."""
    from aerosurv_fdm.mavlink.playback import stream

    return stream(Path(path), url, speed)


def outcome_name(code: int) -> str:
    """'success', 'reached', 'escaped', 'timeout', 'running' or 'flight_error' of an outcome code."""
    from aerosurv_fdm.evaluate import outcome_name as name

    return name(code)


def _name(policy: Policy | str | Path) -> str:
    return str(policy) if isinstance(policy, (str, Path)) else type(policy).__name__


def _policy(mission: Mission, policy: Policy | str | Path) -> Policy:
    return make_policy(policy, mission) if isinstance(policy, (str, Path)) else policy
