"""Flying episodes and leaving their logs: a CSV per searcher, the flown-over-kinematic picture, flight files.

Why: `aerosurv fly` and the Python API fly the same way and write the same files. Two paths: direct
(evaluate() on the named world, in-process or on Ray workers: JSBSim logs every sample, the kinematic
world every decision point) and MAVLink (the fleet, its links, the pilot, the tlog; mavlink/session.py).
Per episode the files are written as soon as it comes back, so a flight that stops part-way leaves the
episodes it finished, and the flight files (ACMI, KML, HTML) also the part it was flying.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.flightfiles import build
from aerosurv_fdm.flightfiles.files import FlightFiles
from aerosurv_fdm.recorders import DecisionTrack, FlightLog, FlightRecorder, write_csv

if TYPE_CHECKING:
    from aerosurv_fdm.flightfiles.record import EpisodeRecord
    from aerosurv_fdm.mavlink.session import FlyOptions
    from aerosurv_fdm.mission import Mission
    from aerosurv_fdm.policies import Policy
    from aerosurv_fdm.results import Trajectory

BACKEND_NAMES = {"jsbsim": "JSBSim", "kinematic": "kinematic"}


@dataclass
class FlownEpisode:
    """One episode as `fly` reports it."""

    episode: int
    outcome: str
    steps: int
    kinematic_outcome: str
    kinematic_steps: int
    files: list[str] = field(default_factory=list)
    error: str = ""

    def to_dict(self) -> dict[str, Any]:
        out = {"episode": self.episode, "outcome": self.outcome, "steps": self.steps,
               "kinematic_outcome": self.kinematic_outcome, "kinematic_steps": self.kinematic_steps,
               "files": self.files}
        return out | ({"error": self.error} if self.error else {})


def kinematic_rows(mission: Mission, dec: build.Decisions) -> list[list[dict[str, float]]]:
    """Per searcher, its CSV rows at every decision point, as a MAVLink vehicle of the kinematic world reports
    them (position, cruise altitude and speed, true course)."""
    from aerosurv_fdm.geodesy import point_true_course

    frame, dt = build.frame_of(mission), mission.dt_h * 3600.0
    alt, speed = mission.jsbsim.altitude_m, mission.searchers.speed_kmh / 3.6
    rows: list[list[dict[str, float]]] = [[] for _ in range(dec.searcher_xy.shape[1])]
    for t, (xy, heading) in enumerate(zip(dec.searcher_xy.tolist(), dec.searcher_heading.tolist())):
        for i, ((x, y), h) in enumerate(zip(xy, heading)):
            lat, lon, rot = frame.point_geodetic_rotation(x, y)
            rows[i].append(dict(t_s=t * dt, lat_deg=lat, lon_deg=lon, alt_m=alt, tas_ms=speed,
                                track_true_deg=point_true_course(h, rot), roll_deg=0.0, x_km=x, y_km=y))
    return rows


def write_logs(out: Path | None, e: int, kin: Trajectory, rows: list[list[dict]], ufv: np.ndarray | list[np.ndarray],
               outcome: int, mission: Mission, backend: str, flown: str, heading: str) -> list[Path]:
    """One flown episode's logs: a CSV per searcher and the flown-over-kinematic picture (none without `out`)."""
    from aerosurv_fdm.plots import draw_flown

    if out is None:
        return []
    out.mkdir(parents=True, exist_ok=True)
    files = [out / f"episode{e:03d}-searcher{i + 1}.csv" for i in range(len(rows))]
    for path, track in zip(files, rows):
        write_csv(path, track)
    files.append(out / f"episode{e:03d}-{backend}-vs-kinematic.png")
    draw_flown(files[-1], kin, rows, ufv, outcome, mission.detection.radius_km, flown, heading=heading)
    return files


def _decisions(tr: Trajectory, headings: np.ndarray | None = None) -> build.Decisions:
    n = tr.searcher_xy.shape[1]
    return build.Decisions(tr.searcher_xy, headings if headings is not None else np.zeros((len(tr.ufv_xy), n)),
                           tr.ufv_xy, tr.entry_xy, tr.dest_xy)


def fly_direct(mission: Mission, policy: Policy, policy_name: str, backend: str, episodes: int, seed: int,
               workers: Any, out: Path | None, files: FlightFiles | None = None,
               on_episode: Callable[[FlownEpisode], None] | None = None,
               ufv_policy: Any = None) -> tuple[list[FlownEpisode], Any]:
    """Fly `episodes` seeded episodes on `backend` with their logs in `out`; (episodes, the runner).
    `ufv_policy`: a trained evader (`evasion.world.Evader`) flies the UFV in both worlds instead of the force law."""
    from aerosurv_fdm import parallel
    from aerosurv_fdm.evaluate import EvalTask, evaluate, stream
    from aerosurv_fdm.evasion.world import evaded
    from aerosurv_fdm.results import outcome_name
    from aerosurv_fdm.sentinel import Sentinel
    from aerosurv_fdm.world.episodes import draw_episodes, rng
    from aerosurv_fdm.world.kinematic import KinematicWorld

    draws = draw_episodes(rng(seed, "episodes"), episodes, seed)
    track = DecisionTrack()
    kinematic = evaluate(evaded(lambda: KinematicWorld(mission), ufv_policy), policy, Sentinel.for_mission(mission),
                         draws, seed, record=episodes, on_step=track if backend == "kinematic" else None)
    flown: list[FlownEpisode] = []
    runner = None
    results: Any = [kinematic]
    if backend != "kinematic":
        task = EvalTask(mission, "jsbsim", policy, draws, seed, record=episodes, recorder=FlightLog,
                        ufv_policy=ufv_policy)
        runner = parallel.Runner(workers)
    kin_decisions = track.episodes()
    try:
        if runner is not None:
            runner.__enter__()
            results = stream(task, runner, chunk=1)
        e = 0
        for result in results:
            for j in range(len(result.outcomes)):
                kin = kinematic.trajectories[e]
                heading = f"{mission.name}, policy {policy_name}, episode {e}"
                code, steps = int(result.outcomes[j]), int(result.steps[j])
                name = outcome_name(code)
                ep = FlownEpisode(e, name, steps, outcome_name(kin.outcome), len(kin.ufv_xy) - 1)
                if backend == "kinematic":
                    d = kin_decisions[e]
                    dec = build.Decisions(d["searcher_xy"], d["searcher_heading"], d["ufv_xy"], kin.entry_xy,
                                          kin.dest_xy)
                    rows = kinematic_rows(mission, dec)
                    paths = write_logs(out, e, kin, rows, kin.ufv_xy, code, mission, backend,
                                       "kinematic, direct guidance", heading)
                    record = build.kinematic_episode(mission, e, dec, name, steps) if files else None
                elif result.trajectories:
                    flew = result.trajectories[j]
                    rows = result.records[j]
                    paths = write_logs(out, e, kin, rows, flew.ufv_xy, flew.outcome, mission, backend, "JSBSim",
                                       heading)
                    record = build.jsbsim_episode(mission, e, rows, _decisions(flew), name, steps) if files else None
                else:  # the aircraft could not even be trimmed
                    paths, record = [], None
                ep.files = [str(p) for p in paths]
                if result.errors:
                    ep.error = next(iter(result.errors.values()))
                if files and record is not None:
                    files.add(record)
                flown.append(ep)
                if on_episode:
                    on_episode(ep)
                e += 1
    finally:
        if runner is not None:
            runner.__exit__(None, None, None)
        if files:
            files.close()
    return flown, runner


def fly_options(guidance: str | None, gcs: list[str], speed: float | None, tlog: Path | None,
                signing_key: Path | None, pilot_link: str | None) -> FlyOptions:
    """How a MAVLink flight is wired, from the `fly` options (speed None: 1 with a ground station, else max)."""
    from aerosurv_fdm.errors import AerosurvError
    from aerosurv_fdm.mavlink.session import FlyOptions
    from aerosurv_fdm.mavlink.signing import load_key

    guidance = guidance or "direct"
    if pilot_link and guidance != "mavlink":
        raise AerosurvError("--pilot-link needs --guidance mavlink")
    key = load_key(signing_key) if signing_key else None
    speed = speed if speed is not None else (1.0 if gcs else math.inf)
    return FlyOptions(guidance, list(gcs), None if math.isinf(speed) else speed, tlog, key, pilot_link)


def _mavlink_record(mission: Mission, rec: FlightRecorder, e: int, outcome: str, steps: int) -> EpisodeRecord:
    entry, dest = rec.entry_dest
    dec = build.Decisions(np.array(rec.xy), np.array(rec.headings), np.array(rec.ufv), entry, dest)
    if rec.backend == "jsbsim":
        return build.jsbsim_episode(mission, e, rec.rows, dec, outcome, steps)
    return build.kinematic_episode(mission, e, dec, outcome, steps)


def fly_mavlink(mission: Mission, policy: Policy, policy_name: str, opts: FlyOptions, backend: str, episodes: int,
                seed: int, out: Path | None, files: FlightFiles | None = None,
                on_episode: Callable[[int, int, int], None] | None = None,
                notify: Callable[[str], None] | None = None) -> dict[str, Any]:
    """`fly` through the MAVLink fleet; the session's summary with the files written per episode."""
    from aerosurv_fdm.evaluate import evaluate
    from aerosurv_fdm.mavlink.session import fly
    from aerosurv_fdm.results import outcome_name
    from aerosurv_fdm.sentinel import Sentinel
    from aerosurv_fdm.world.episodes import draw_episodes, rng
    from aerosurv_fdm.world.kinematic import KinematicWorld

    draws = draw_episodes(rng(seed, "episodes"), episodes, seed)
    recorder = FlightRecorder(backend)
    written: list[list[str]] = []
    flown = "JSBSim" if backend == "jsbsim" else f"kinematic, {opts.guidance} guidance"

    def episode_done(e: int, outcome: int, steps: int) -> None:
        kin = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission),
                       draws.take(slice(e, e + 1)), seed, record=1).trajectories[0]
        paths = write_logs(out, e, kin, recorder.rows, recorder.ufv, outcome, mission, backend, flown,
                           f"{mission.name}, policy {policy_name}, episode {e}")
        written.append([str(p) for p in paths])
        if files:
            files.add(_mavlink_record(mission, recorder, e, outcome_name(outcome), steps))
            recorder.entry_dest = None
        if on_episode:
            on_episode(e, outcome, steps)

    try:
        summary = fly(mission, policy, opts, episodes, seed, backend, on_episode=episode_done, notify=notify,
                      on_flight=recorder.attach, on_decision=recorder.decision)
    finally:
        if files:
            partial = None
            if recorder.entry_dest is not None and recorder.xy:  # stopped inside an episode
                partial = _mavlink_record(mission, recorder, len(written), "unfinished", len(recorder.xy) - 1)
            files.close(partial)
    summary["files"] = written
    summary.pop("final_searcher_xy_km")
    return summary
