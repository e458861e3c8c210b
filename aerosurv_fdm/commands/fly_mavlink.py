"""The MAVLink options of `aerosurv fly` and the run they start (the library side is mavlink/session.py).

Whatever the wiring, `fly` writes the same files: per episode a CSV per searcher and the picture of
the flown tracks over the kinematic model's, with the writers of commands/fly.py.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.commands.common import RUNS_DIR, plural
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink.flight import Flight
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.mavlink.signing import load_key
from aerosurv_fdm.world.base import Outcome

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission
    from aerosurv_fdm.world.jsbsim.world import JsbsimWorld


def parse_speed(text: str) -> float:
    """--speed: a positive factor of real time, or 'max' (infinity: lock-stepped, unpaced)."""
    if text == "max":
        return math.inf
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'max', got {text!r}") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError("speed must be a number > 0, or max")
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
    g.add_argument("--tlog", type=Path, default=None, help="write every frame sent and received to this .tlog")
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


class FlightRecorder:
    """Per episode: every searcher's rows (every JSBSim sample, or every kinematic decision point) and the
    positions at each decision point, as plain `fly` logs them."""

    def __init__(self, backend: str, alt_m: float, speed_ms: float) -> None:
        self.backend, self.alt_m, self.speed_ms = backend, alt_m, speed_ms
        self.rows: list[list[dict[str, float]]] = []
        self.ufv: list[np.ndarray] = []

    def attach(self, flight: Flight) -> None:
        if self.backend == "jsbsim":
            flight.world.on_sample = self._sample

    def _sample(self, world: JsbsimWorld) -> None:
        for i, rows in enumerate(self.rows):
            rows.append(world.flight_state(0, i) | {"t_s": world.time_s})

    def decision(self, flight: Flight) -> None:
        tr = flight.truth
        t = int(tr.t[0])
        if t == 0:
            self.rows = [[] for _ in range(tr.searcher_xy.shape[1])]
            self.ufv = []
            if self.backend == "jsbsim":
                self._sample(flight.world)
        self.ufv.append(tr.ufv_xy[0].copy())
        if self.backend != "jsbsim":
            for i, st in enumerate(flight.searchers()):
                x, y = tr.searcher_xy[0, i]
                self.rows[i].append(dict(t_s=t * flight.dt_s, lat_deg=st.lat_deg, lon_deg=st.lon_deg, alt_m=st.alt_m,
                                         tas_ms=st.groundspeed_ms, track_true_deg=st.course_deg, roll_deg=0.0,
                                         x_km=float(x), y_km=float(y)))


def run_command(args: argparse.Namespace, mission: Mission, seed: int) -> tuple[dict[str, Any], str]:
    """`aerosurv fly` with MAVLink options: (JSON summary, human text)."""
    from aerosurv_fdm.policies.resolve import make_policy

    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s"
    )
    opts = options_from(args)
    policy = make_policy(args.policy, mission, greedy=args.greedy)
    quiet = getattr(args, "quiet", False)

    from aerosurv_fdm.commands import fly as plain
    from aerosurv_fdm.evaluate import evaluate
    from aerosurv_fdm.sentinel import Sentinel
    from aerosurv_fdm.world.episodes import draw_episodes, rng
    from aerosurv_fdm.world.kinematic import KinematicWorld

    out = Path(args.out) if args.out else RUNS_DIR / f"{mission.name}-fly"
    draws = draw_episodes(rng(seed, "episodes"), args.episodes)
    recorder = FlightRecorder(args.backend, mission.jsbsim.altitude_m, mission.searchers.speed_kmh / 3.6)
    files: list[list[str]] = []

    def progress(e: int, outcome: int, steps: int) -> None:
        episode = draws.take(slice(e, e + 1))
        kin = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episode, seed,
                       record=1).trajectories[0]
        out.mkdir(parents=True, exist_ok=True)  # at the first episode flown: a run that fails to start leaves nothing
        written = [out / f"episode{e:03d}-searcher{i + 1}.csv" for i in range(len(recorder.rows))]
        for path, rows in zip(written, recorder.rows):
            plain.write_csv(path, rows)
        written.append(out / f"episode{e:03d}-{args.backend}-vs-kinematic.png")
        flown = "JSBSim" if args.backend == "jsbsim" else f"kinematic, {opts.guidance} guidance"
        plain.draw(written[-1], kin, recorder.rows, recorder.ufv, outcome, mission.detection.radius_km, flown,
                   heading=f"{mission.name}, policy {args.policy}, episode {e}")
        files.append([str(f) for f in written])
        if not quiet:
            print(f"episode {e}: {Outcome(outcome).name.lower()} after {steps} steps", file=sys.stderr, flush=True)

    def notify(text: str) -> None:
        print(f"aerosurv fly: {text}", file=sys.stderr, flush=True)

    summary = fly(mission, policy, opts, args.episodes, seed, args.backend, on_episode=progress, notify=notify,
                  on_flight=recorder.attach, on_decision=recorder.decision)
    summary["files"] = files
    summary.pop("final_searcher_xy_km")
    sent = ", ".join(f"{name} {n:,} B" for name, n in summary["bytes_by_link"].items()) or "none"
    events = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in summary["counters"].items()) or "none"
    text = (
        f"{opts.guidance} guidance, {args.backend} world, {plural(args.episodes, 'episode')} "
        f"in {summary['wall_s']:.2f} s: success {100 * summary['success_rate']:.1f} %\n"
        f"sent per link: {sent}; refused or unusual MAVLink events (see --verbose): {events}\n"
        f"CSV logs and pictures in {out}"
    )
    return summary, text
