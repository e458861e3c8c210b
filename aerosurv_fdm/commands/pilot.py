"""`aerosurv pilot MISSION --policy P --link URL`: the policy as its own MAVLink process.

It connects to an `aerosurv fly --guidance mavlink --pilot-link URL` fleet and flies it from
telemetry alone until the fleet announces the end of the run.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from aerosurv_fdm.commands.common import add_mission_argument, add_seed_option, load_mission, plural
from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.session import make_pilot
from aerosurv_fdm.mavlink.signing import load_key
from aerosurv_fdm.policies.resolve import make_policy


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pilot", help="fly a MAVLink fleet with a policy, from telemetry alone")
    add_mission_argument(p)
    p.add_argument("--policy", required=True,
                   help="random | pursuit | intercept | encircle | RUN_DIR | CHECKPOINT | module:Name (baselines.md)")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    p.add_argument(
        "--link",
        default="udpout:127.0.0.1:14560",
        help="the fleet's --pilot-link, seen from here (default udpout:127.0.0.1:14560)",
    )
    add_seed_option(p)
    p.add_argument(
        "--signing-key", type=Path, default=None, metavar="FILE", help="sign commands with this key"
    )
    p.add_argument(
        "--idle-timeout", type=_seconds, default=30.0, help="give up after this long without traffic (s)"
    )
    p.add_argument("--json", action="store_true", help="print the pilot's counters as JSON at the end")
    p.add_argument("--verbose", action="store_true", help="log rejected input and refused commands")
    p.set_defaults(func=main)


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError("must be > 0")
    return value


def main(args: argparse.Namespace) -> int:
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s"
    )
    mission = load_mission(args)
    seed = mission.seed if args.seed is None else args.seed
    key = load_key(args.signing_key) if args.signing_key else None
    transport = link.open_link(args.link)
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    pilot = make_pilot(
        mission, make_policy(args.policy, mission, greedy=args.greedy), transport, seed, key, frame
    )
    print(f"aerosurv pilot: waiting for the fleet at {args.link}", file=sys.stderr, flush=True)
    try:
        pilot.run(idle_timeout_s=args.idle_timeout, what=f"the fleet at {args.link}")
    finally:
        transport.close()
    result = {
        "decisions": pilot.stats["decisions"],
        "outcomes": pilot.outcomes,
        "counters": dict(pilot.stats),
    }
    print(
        json.dumps(result)
        if args.json
        else f"pilot: {plural(pilot.stats['decisions'], 'decision')} in "
        f"{plural(len(pilot.outcomes), 'episode')}; the last: {'; '.join(pilot.outcomes[-3:]) or 'none'}"
    )
    return 0
