"""The MAVLink options of `aerosurv fly` and the run they start (the library side is flylog.py and
mavlink/session.py).

Whatever the wiring, `fly` writes the same files: per episode a CSV per searcher and the picture of
the flown tracks over the kinematic model's, and the flight files asked for.
"""

from __future__ import annotations

import argparse
import logging
import math
import sys
from pathlib import Path
from typing import Any

from aerosurv_fdm import api
from aerosurv_fdm.commands.common import RUNS_DIR, plural
from aerosurv_fdm.commands.flight_files import files_of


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
        "--link-loss",
        default=None,
        metavar="P",
        help="the pilot's link drops each datagram, both ways, with probability P in [0, 1), seeded by --seed; "
        "the pilot resends what is not ACKed (implies --guidance mavlink)",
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
        help="world flown (kinematic: fast; without MAVLink options it flies directly, logged at every decision "
        "point; behind MAVLink vehicles its legs are interpolated)",
    )


def wants_mavlink(args: argparse.Namespace) -> bool:
    """True if any MAVLink option was given (the direct path on --backend is taken otherwise)."""
    return bool(args.guidance or args.gcs or args.tlog or args.speed or args.signing_key or args.pilot_link
                or args.link_loss is not None)


def run_command(args: argparse.Namespace, mission: api.Mission, seed: int) -> tuple[dict[str, Any], str]:
    """`aerosurv fly` with MAVLink options: (JSON summary, human text)."""
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s"
    )
    guidance = args.guidance or ("mavlink" if args.link_loss is not None else None)  # a lossy link is the pilot's
    opts = api.fly_options(guidance, args.gcs, args.speed, args.tlog, args.signing_key, args.pilot_link,
                           args.link_loss or 0.0)
    policy = api.make_policy(args.policy, mission, greedy=args.greedy)
    quiet = getattr(args, "quiet", False)
    out = Path(args.out) if args.out else RUNS_DIR / f"{mission.name}-fly"
    files = files_of(args, mission, f"{mission.name}, policy {args.policy}")

    def progress(e: int, outcome: int, steps: int) -> None:
        if not quiet:
            print(f"episode {e}: {api.outcome_name(outcome)} after {steps} steps", file=sys.stderr, flush=True)

    def notify(text: str) -> None:
        print(f"aerosurv fly: {text}", file=sys.stderr, flush=True)

    summary = api.fly_mavlink_logged(mission, policy, opts, backend=args.backend, episodes=args.episodes, seed=seed,
                                     out=out, files=files, on_episode=progress, notify=notify,
                                     name=args.policy)
    sent = ", ".join(f"{name} {n:,} B" for name, n in summary["bytes_by_link"].items()) or "none"
    events = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in summary["counters"].items()) or "none"
    if files:
        summary["flight_files"] = [str(p) for p in files.paths]
    link = summary.get("link")
    lossy = (f"link loss {link['loss']:g}: {link['lost_commands']} commands lost"
             + (f", {link['resent']} resent" if "resent" in link else "") + "\n") if link else ""
    text = (
        f"{opts.guidance} guidance, {args.backend} world, {plural(args.episodes, 'episode')} "
        f"in {summary['wall_s']:.2f} s: success {100 * summary['success_rate']:.1f} %\n{lossy}"
        f"sent per link: {sent}; refused or unusual MAVLink events (see --verbose): {events}\n"
        f"CSV logs and pictures in {out}" + (f"; flight files {', '.join(summary['flight_files'])}" if files else "")
    )
    return summary, text
