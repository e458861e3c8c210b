"""`aerosurv fly MISSION --policy P`: fly episodes in JSBSim, log every searcher, draw JSBSim over kinematic.

Why: the sim-to-sim numbers say how often the outcome changes; this shows one flight in detail. Per
episode it writes a CSV per searcher (time, lat, lon, alt, TAS, track, bank at every sample) and a
PNG with the JSBSim tracks drawn over the kinematic model's tracks for the same episode and policy.
The episodes run through evaluate() (in-process, or on Ray workers with --workers N); the files are
written here, in episode order, as each episode comes back.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from aerosurv_fdm import parallel
from aerosurv_fdm.commands import fly_mavlink
from aerosurv_fdm.commands.common import (
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    out_folder,
    plural,
    seed_of,
)
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.evaluate import EvalResult, EvalTask, Trajectory, evaluate, outcome_name, stream
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.recorders import FlightLog
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

CSV_FIELDS = ("t_s", "lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg", "x_km", "y_km")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fly", help="fly episodes in JSBSim: per-searcher CSV logs, JSBSim-vs-kinematic PNGs")
    add_mission_argument(p)
    p.add_argument("--policy", required=True,
                   help="random | pursuit | intercept | encircle | RUN_DIR | CHECKPOINT | module:Name (baselines.md)")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    p.add_argument("--out", type=out_folder, default=None, help="output folder (default runs/<mission>-fly)")
    add_episode_options(p, episodes=1)
    add_worker_options(p)
    fly_mavlink.add_arguments(p)
    p.set_defaults(func=main)


def write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for r in rows:
            w.writerow([f"{r[k]:.7f}" if k in ("lat_deg", "lon_deg") else f"{r[k]:.3f}" for k in CSV_FIELDS])


def draw(path: Path, kin: Trajectory, rows: list[list[dict]], ufv: np.ndarray | list[np.ndarray], outcome: int,
         detect_km: float, flown: str = "JSBSim", heading: str = "") -> None:
    """The flown tracks (solid: JSBSim per sample, or `flown`) over the kinematic tracks (dashed, per decision);
    `heading` (mission, policy, episode) tops the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import SEARCHER_COLOURS, draw_area

    fig, ax = plt.subplots(figsize=(7, 7))
    draw_area(ax, kin.radius_km, kin.entry_xy, kin.dest_xy)
    for i, track in enumerate(rows):
        c = SEARCHER_COLOURS[i % len(SEARCHER_COLOURS)]
        k = kin.searcher_xy[:, i]
        ax.plot(k[:, 0], k[:, 1], "--o", color=c, ms=3, lw=1.0, alpha=0.6,
                label=f"searcher {i + 1} kinematic")
        xy = np.array([(s["x_km"], s["y_km"]) for s in track])
        ax.plot(xy[:, 0], xy[:, 1], "-", color=c, lw=1.6, label=f"searcher {i + 1} {flown}")
        ax.add_patch(plt.Circle(tuple(xy[-1]), detect_km, fill=False, color=c, ls=":", lw=0.8))
    ax.plot(kin.ufv_xy[:, 0], kin.ufv_xy[:, 1], "--^", color="tab:red", ms=3, lw=1.0, alpha=0.6,
            label="UFV kinematic")
    u = np.asarray(ufv)
    ax.plot(u[:, 0], u[:, 1], "-^", color="darkred", ms=3, lw=1.6, label=f"UFV ({flown} episode)")
    ax.set_title((f"{heading}\n" if heading else "") + f"{flown}: {outcome_name(outcome)} after {len(u) - 1} "
                 f"steps; kinematic: {outcome_name(kin.outcome)} after {len(kin.ufv_xy) - 1} steps", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def write_episode(out: Path, e: int, kin: Trajectory, jsb: EvalResult, detect_km: float, heading: str = ""
                  ) -> list[Path]:
    """One flown episode's files: a CSV per searcher and the JSBSim-over-kinematic picture (none if the
    aircraft could not even be trimmed)."""
    if not jsb.trajectories:
        return []
    rows = jsb.records[0]
    files = []
    for i, track in enumerate(rows):
        files.append(out / f"episode{e:03d}-searcher{i + 1}.csv")
        write_csv(files[-1], track)
    files.append(out / f"episode{e:03d}-jsbsim-vs-kinematic.png")
    flown = jsb.trajectories[0]
    draw(files[-1], kin, rows, flown.ufv_xy, flown.outcome, detect_km, heading=heading)
    return files


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    workers = workers_of(args)
    if fly_mavlink.wants_mavlink(args):
        if workers.uses_ray:
            raise AerosurvError("--workers N > 1 flies plain JSBSim episodes only: a MAVLink session (--gcs, "
                                "--guidance, --tlog, --speed, --pilot-link, ...) stays one process")
        emit(args, *fly_mavlink.run_command(args, mission, seed))
        return 0
    out = Path(args.out) if args.out else RUNS_DIR / f"{mission.name}-fly"
    out.mkdir(parents=True, exist_ok=True)
    policy = make_policy(args.policy, mission, greedy=args.greedy)
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes)
    kinematic = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episodes, seed,
                         record=args.episodes)
    task = EvalTask(mission, "jsbsim", policy, episodes, seed, record=args.episodes, recorder=FlightLog)
    flown = []
    with parallel.Runner(workers) as runner:
        for e, jsb in enumerate(stream(task, runner, chunk=1)):
            kin = kinematic.trajectories[e]
            files = write_episode(out, e, kin, jsb, mission.detection.radius_km,
                                  f"{mission.name}, policy {args.policy}, episode {e}")
            flown.append({"episode": e, "outcome": outcome_name(int(jsb.outcomes[0])), "steps": int(jsb.steps[0]),
                          "kinematic_outcome": outcome_name(kin.outcome), "kinematic_steps": len(kin.ufv_xy) - 1,
                          "files": [str(f) for f in files]})
            if jsb.errors:
                flown[-1]["error"] = next(iter(jsb.errors.values()))
            if not args.quiet:
                print(f"episode {e + 1}/{args.episodes}: JSBSim {flown[-1]['outcome']} after {flown[-1]['steps']} "
                      f"steps, kinematic {flown[-1]['kinematic_outcome']} after {flown[-1]['kinematic_steps']}"
                      + (f" ({flown[-1]['error']})" if jsb.errors else ""), file=sys.stderr, flush=True)
    counts = Counter(f["outcome"] for f in flown)
    text = (f"flew {plural(len(flown), 'episode')} of {mission.name} (seed {seed}) in JSBSim with policy "
            f"{args.policy}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
            + f"; CSV logs and pictures in {out}")
    summary = {"mission": mission.name, "policy": args.policy, "seed": seed, "episodes": flown}
    if workers.uses_ray:
        summary["ray"] = {"workers": workers.count, "address": workers.address or "local",
                          "startup_s": round(runner.startup_s, 3), **runner.placement.summary()}
    emit(args, summary, text)
    return 0
