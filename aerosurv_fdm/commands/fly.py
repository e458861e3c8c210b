"""`aerosurv fly MISSION --policy P`: fly episodes in JSBSim, log every searcher, draw JSBSim over kinematic.

Why: the sim-to-sim numbers say how often the outcome changes; this shows one flight in detail. Per
episode it writes a CSV per searcher (time, lat, lon, alt, TAS, track, bank at every sample) and a
PNG with the JSBSim tracks drawn over the kinematic model's tracks for the same episode and policy.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from aerosurv_fdm.commands import fly_mavlink
from aerosurv_fdm.commands.common import (
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    seed_of,
)
from aerosurv_fdm.evaluate import Trajectory, evaluate
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes, Outcome
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.jsbsim.world import JsbsimWorld
from aerosurv_fdm.world.kinematic import KinematicWorld

CSV_FIELDS = ("t_s", "lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg", "x_km", "y_km")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fly", help="fly episodes in JSBSim: per-searcher CSV logs, JSBSim-vs-kinematic PNGs")
    add_mission_argument(p)
    p.add_argument("--policy", required=True, help="random | pursuit | intercept | RUN_DIR | CHECKPOINT")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    p.add_argument("--out", default=None, help="output folder (default runs/<mission>-fly)")
    add_episode_options(p, episodes=1)
    fly_mavlink.add_arguments(p)
    p.set_defaults(func=main)


def fly_episode(mission: Mission, policy_spec: str, greedy: bool, episode: Episodes, seed: int
                ) -> tuple[JsbsimWorld, list[list[dict]], list[np.ndarray]]:
    """One JSBSim episode: the world at its end, per-searcher sample rows, and the UFV per sample."""
    policy = make_policy(policy_spec, mission, greedy=greedy)
    sentinel = Sentinel.for_mission(mission)
    world = JsbsimWorld(mission)
    truth = world.reset(episode)
    n = truth.searcher_xy.shape[1]
    rows: list[list[dict]] = [[] for _ in range(n)]
    ufv: list[np.ndarray] = [truth.ufv_xy[0].copy()]

    def log(w: JsbsimWorld) -> None:
        for i in range(n):
            state = w.flight_state(0, i)
            state["t_s"] = w.time_s
            rows[i].append(state)

    log(world)
    world.on_sample = log
    while truth.running.any():
        truth = world.step(policy.act(sentinel.observe(truth), decision_uniforms(seed, episode.index, truth.t, n)))
        ufv.append(truth.ufv_xy[0].copy())
    return world, rows, ufv


def kinematic_episode(mission: Mission, policy_spec: str, greedy: bool, episode: Episodes, seed: int
                      ) -> Trajectory:
    """The same episode and policy on the kinematic model, recorded per decision step."""
    policy = make_policy(policy_spec, mission, greedy=greedy)
    result = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episode,
                      seed, record=1)
    return result.trajectories[0]


def write_csv(path: Path, rows: list[dict]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for r in rows:
            w.writerow([f"{r[k]:.7f}" if k in ("lat_deg", "lon_deg") else f"{r[k]:.3f}" for k in CSV_FIELDS])


def draw(path: Path, kin: Trajectory, rows: list[list[dict]], ufv: list[np.ndarray], outcome: int,
         detect_km: float) -> None:
    """JSBSim tracks (solid, per sample) over the kinematic tracks (dashed, per decision)."""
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
        ax.plot(xy[:, 0], xy[:, 1], "-", color=c, lw=1.6, label=f"searcher {i + 1} JSBSim")
        ax.add_patch(plt.Circle(tuple(xy[-1]), detect_km, fill=False, color=c, ls=":", lw=0.8))
    ax.plot(kin.ufv_xy[:, 0], kin.ufv_xy[:, 1], "--^", color="tab:red", ms=3, lw=1.0, alpha=0.6,
            label="UFV kinematic")
    u = np.array(ufv)
    ax.plot(u[:, 0], u[:, 1], "-^", color="darkred", ms=3, lw=1.6, label="UFV (JSBSim episode)")
    ax.set_title(f"JSBSim: {Outcome(outcome).name.lower()} after {len(u) - 1} steps; kinematic: "
                 f"{Outcome(kin.outcome).name.lower()} after {len(kin.ufv_xy) - 1} steps", fontsize=10)
    ax.legend(loc="upper right", fontsize=6)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    if fly_mavlink.wants_mavlink(args):
        emit(args, *fly_mavlink.run_command(args, mission, seed))
        return 0
    out = Path(args.out) if args.out else RUNS_DIR / f"{mission.name}-fly"
    out.mkdir(parents=True, exist_ok=True)
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes)
    flown = []
    for e in range(args.episodes):
        one = episodes.take(slice(e, e + 1))
        world, rows, ufv = fly_episode(mission, args.policy, args.greedy, one, seed)
        kin = kinematic_episode(mission, args.policy, args.greedy, one, seed)
        files = []
        for i, track in enumerate(rows):
            files.append(out / f"episode{e:03d}-searcher{i + 1}.csv")
            write_csv(files[-1], track)
        files.append(out / f"episode{e:03d}-jsbsim-vs-kinematic.png")
        draw(files[-1], kin, rows, ufv, int(world.truth.outcome[0]), mission.detection.radius_km)
        flown.append({"episode": e, "outcome": Outcome(int(world.truth.outcome[0])).name.lower(),
                      "steps": int(world.truth.t[0]), "kinematic_outcome": Outcome(kin.outcome).name.lower(),
                      "kinematic_steps": len(kin.ufv_xy) - 1, "files": [str(f) for f in files]})
    text = "\n".join(f"episode {f['episode']}: JSBSim {f['outcome']} after {f['steps']} steps, kinematic "
                     f"{f['kinematic_outcome']} after {f['kinematic_steps']}; files in {out}" for f in flown)
    emit(args, {"mission": mission.name, "policy": args.policy, "seed": seed, "episodes": flown}, text)
    return 0
