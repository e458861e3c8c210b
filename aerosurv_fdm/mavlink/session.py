"""A flight session: the fleet, its links, the pilot (in-process or external) and the tlog, wired once.

Why: `aerosurv fly` (both guidance modes), the tests and the benchmark must run exactly the
same episodes the same way; only the guidance path differs (direct: the policy turns the
searchers; mavlink: the pilot commands them over MAVLink and the fleet obeys what it ACKs).
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.fleet import Fleet
from aerosurv_fdm.mavlink.flight import make_flight
from aerosurv_fdm.mavlink.pilot import Pilot
from aerosurv_fdm.mavlink.signing import load_key
from aerosurv_fdm.mavlink.tlog import TlogWriter
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


@dataclass
class FlyOptions:
    """What `aerosurv fly` adds for MAVLink (see `add_arguments`)."""

    guidance: str = "direct"
    gcs: list[str] | None = None
    speed: float | None = None  # None = max
    tlog: Path | None = None
    key: bytes | None = None
    pilot_link: str | None = None  # None = in-process pilot over a memory link


def parse_speed(text: str) -> float:
    """--speed: a positive factor of real time, or 'max' (infinity: lock-stepped, unpaced)."""
    if text == "max":
        return math.inf
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'max', got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError("speed must be > 0")
    return value


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The MAVLink options of `aerosurv fly`; any of them sends the flight through `run_command`."""
    g = p.add_argument_group("MAVLink (docs/mavlink.md)")
    g.add_argument(
        "--guidance",
        choices=("direct", "mavlink"),
        default=None,
        help="direct: the policy turns the searchers; mavlink: the pilot commands them over MAVLink",
    )
    g.add_argument(
        "--gcs",
        action="append",
        default=[],
        metavar="URL",
        help="stream the fleet to a ground station, e.g. udpout:127.0.0.1:14550 (repeatable)",
    )
    g.add_argument(
        "--speed",
        type=parse_speed,
        default=None,
        metavar="X|max",
        help="1 = real time, 60 = a minute per second, max = lock-stepped as fast as possible "
        "(default: 1 with --gcs, else max)",
    )
    g.add_argument(
        "--tlog", type=Path, default=None, help="write every frame sent and received to this .tlog"
    )
    g.add_argument(
        "--signing-key",
        type=Path,
        default=None,
        metavar="FILE",
        help="MAVLink2 signing key file (aerosurv keygen FILE); commands must then be signed",
    )
    g.add_argument(
        "--pilot-link",
        default=None,
        metavar="URL",
        help="with --guidance mavlink: serve an external `aerosurv pilot` here "
        "(e.g. udpin:127.0.0.1:14560); default: in-process pilot",
    )
    g.add_argument(
        "--verbose",
        action="store_true",
        help="log every kind of rejected input (first three of each, then every 1000th)",
    )
    g.add_argument(
        "--backend",
        choices=("jsbsim", "kinematic"),
        default="jsbsim",
        help="world flown behind the MAVLink vehicles (kinematic: fast, legs interpolated)",
    )


def wants_mavlink(args: argparse.Namespace) -> bool:
    """True if any MAVLink option was given (the plain JSBSim logging path is taken otherwise)."""
    return bool(
        args.guidance
        or args.gcs
        or args.tlog
        or args.speed
        or args.signing_key
        or args.pilot_link
        or args.backend != "jsbsim"
    )


def options_from(args: argparse.Namespace) -> FlyOptions:
    guidance = args.guidance or "direct"
    if args.pilot_link and guidance != "mavlink":
        raise AerosurvError("--pilot-link needs --guidance mavlink")
    key = load_key(args.signing_key) if args.signing_key else None
    speed = args.speed if args.speed is not None else (1.0 if args.gcs else math.inf)
    return FlyOptions(
        guidance, list(args.gcs), None if math.isinf(speed) else speed, args.tlog, key, args.pilot_link
    )


def run_command(args: argparse.Namespace, mission: Mission, seed: int) -> tuple[dict[str, Any], str]:
    """`aerosurv fly` with MAVLink options: (JSON summary, human text)."""
    from aerosurv_fdm.policies.resolve import make_policy

    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s"
    )
    opts = options_from(args)
    policy = make_policy(args.policy, mission, greedy=args.greedy)
    quiet = getattr(args, "quiet", False)

    def progress(e: int, outcome: int, steps: int) -> None:
        if not quiet:
            print(
                f"episode {e}: {Outcome(outcome).name.lower()} after {steps} steps",
                file=sys.stderr,
                flush=True,
            )

    summary = fly(mission, policy, opts, args.episodes, seed, args.backend, on_episode=progress)
    summary.pop("final_searcher_xy_km")
    text = (
        f"{opts.guidance} guidance, {args.backend} world, {args.episodes} episodes "
        f"in {summary['wall_s']:.2f} s: "
        f"success {100 * summary['success_rate']:.1f} %; bytes sent per link {summary['bytes_by_link']}; "
        f"counters {summary['counters']}"
    )
    return summary, text


def make_pilot(
    mission: Mission, policy: Policy, transport: link.Transport, seed: int, key: bytes | None, frame: Any
) -> Pilot:
    """A pilot for `mission` whose policy draws the same per-decision numbers as direct mode does."""
    return Pilot(
        mission.mavlink,
        policy,
        Sentinel.for_mission(mission),
        frame,
        mission.actions.deltas_deg,
        mission.dt_h * 3600.0,
        mission.searchers.count,
        transport,
        seed,
        key,
    )


def fly(
    mission: Mission,
    policy: Policy,
    opts: FlyOptions,
    episodes: int,
    seed: int,
    backend: str = "kinematic",
    on_episode: Callable[[int, int, int], None] | None = None,
) -> dict[str, Any]:
    """Fly `episodes` seeded episodes one after another; a summary with outcomes and counters."""
    flight = make_flight(mission, backend)
    tlog = TlogWriter(opts.tlog) if opts.tlog else None
    fleet = Fleet(mission.mavlink, flight, mission.searchers.count, opts.key, tlog, opts.speed)
    links: list[link.Transport] = []
    pilot = None
    try:
        for i, url in enumerate(opts.gcs or []):
            links.append(link.open_link(url))
            fleet.add_link(f"gcs{i}", links[-1])
        if opts.guidance == "mavlink":
            if opts.pilot_link:
                links.append(link.open_link(opts.pilot_link))
                fleet.add_link("pilot", links[-1])
            else:
                fleet_end, pilot_end = link.memory_pair()
                fleet.add_link("pilot", fleet_end)
                pilot = make_pilot(mission, policy, pilot_end, seed, opts.key, flight.frame)
                fleet.peers.append(pilot.poll)
        sentinel = Sentinel.for_mission(mission)
        deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        draws = draw_episodes(rng(seed, "episodes"), episodes)

        def act() -> np.ndarray:
            tr = flight.truth
            uniforms = decision_uniforms(seed, np.array([e]), tr.t, tr.searcher_heading.shape[1])
            return np.asarray(policy.act(sentinel.observe(tr), uniforms))

        outcomes, steps, final_xy = [], [], []
        start = time.perf_counter()
        for e in range(episodes):
            outcome, n_steps = fleet.fly_episode(
                draws.take(slice(e, e + 1)), e, act if opts.guidance == "direct" else None, deltas
            )
            outcomes.append(outcome)
            steps.append(n_steps)
            final_xy.append(flight.truth.searcher_xy[0].round(6).tolist())
            if on_episode:
                on_episode(e, outcome, n_steps)
        wall = time.perf_counter() - start
        fleet.finish()
    finally:
        for transport in links:
            transport.close()
        if tlog:
            tlog.close()
    counts = np.bincount(outcomes, minlength=len(Outcome)) / max(len(outcomes), 1)
    summary: dict[str, Any] = {
        "guidance": opts.guidance,
        "backend": backend,
        "episodes": episodes,
        "seed": seed,
        **{f"{o.name.lower()}_rate": float(counts[o]) for o in Outcome if o != Outcome.RUNNING},
        "outcomes": [Outcome(o).name for o in outcomes],
        "steps": steps,
        "final_searcher_xy_km": final_xy,
        "wall_s": round(wall, 4),
        "sim_s": fleet.sim_s,
        "bytes_by_link": {p.name: p.transport.bytes_sent for p in fleet.ports},
        "counters": fleet.counters(),
    }
    if pilot is not None:
        summary["pilot"] = dict(pilot.stats) | {f"parser.{k}": v for k, v in pilot.parser.stats.items()}
    if tlog:
        summary["tlog"] = str(opts.tlog)
        summary["tlog_frames"] = tlog.frames
    return summary
