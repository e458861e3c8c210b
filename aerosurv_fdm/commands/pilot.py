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

from aerosurv_fdm import api
from aerosurv_fdm.commands import common


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pilot", help="fly a MAVLink fleet with a policy, from telemetry alone")
    common.add_mission_argument(p)
    common.add_policy_options(p)
    p.add_argument("--link", default="udpout:127.0.0.1:14560",
                   help="the fleet's --pilot-link, seen from here (default udpout:127.0.0.1:14560)")
    common.add_seed_option(p, "the fleet's default: " + common.HELD_OUT)
    p.add_argument("--signing-key", type=Path, default=None, metavar="FILE", help="sign commands with this key")
    p.add_argument("--idle-timeout", type=_seconds, default=30.0,
                   help="give up after this long without traffic (s)")
    p.add_argument("--link-loss", default=0.0, metavar="P",
                   help="this link drops each datagram, both ways, with probability P in [0, 1) (seeded by --seed)")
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
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    mission = common.load_mission(args)

    def ready() -> None:
        print(f"aerosurv pilot: waiting for the fleet at {args.link}", file=sys.stderr, flush=True)

    run = api.run_pilot(mission, args.policy, args.link, seed=args.seed, signing_key=args.signing_key,
                        greedy=args.greedy, idle_timeout_s=args.idle_timeout, on_ready=ready,
                        link_loss=args.link_loss)
    print(json.dumps(run.to_dict()) if args.json else
          f"pilot: {common.plural(run.decisions, 'decision')} in {common.plural(len(run.outcomes), 'episode')}; "
          f"the last: {'; '.join(run.outcomes[-3:]) or 'none'}")
    return 0
