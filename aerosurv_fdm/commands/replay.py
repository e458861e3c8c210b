"""`aerosurv replay TLOG`: draw the flight recorded in a .tlog, write its flight files, or stream it again.

With `--to URL` the vehicles' frames are sent again with their recorded timing (scaled by --speed),
so MAVProxy or QGroundControl can watch a recorded flight headless (mavplayback.py needs a display).
With --acmi, --kml or --html the flight is written in those formats too (docs/flight-files.md).
The reading and drawing are the library's (mavlink/tlog_episodes.py, plots.py, flightfiles/).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from aerosurv_fdm import api
from aerosurv_fdm.commands.common import plural
from aerosurv_fdm.commands.flight_files import add_flight_file_options, wanted
from aerosurv_fdm.errors import AerosurvError

MAX_PANELS = 12


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="plot the flight recorded in a .tlog, or write its flight files")
    p.add_argument("tlog", type=Path, help="a .tlog written by `aerosurv fly --tlog` (or MAVProxy)")
    p.add_argument("--out", type=Path, default=None, help="PNG to write (default: TLOG with .png)")
    p.add_argument("--to", default=None, metavar="URL", help="stream the vehicles' frames to a GCS instead")
    p.add_argument("--speed", type=float, default=1.0, help="with --to: playback speed factor (default 1)")
    p.add_argument("--mission", default=None, metavar="MISSION",
                   help="the mission flown (path or preset): its name in the title, its system ids for the vehicles, "
                        "its area and detection radius in the flight files")
    add_flight_file_options(p)
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    if args.tlog.is_dir() or not args.tlog.is_file():
        raise AerosurvError(f"{args.tlog}: no such tlog")
    if args.to:
        if not args.speed > 0:
            raise AerosurvError("--speed must be > 0")
        print(f"{args.tlog}: sent {api.stream_tlog(args.tlog, args.to, args.speed)} frames to {args.to}")
        return 0
    mission = api.load_mission(args.mission) if args.mission else None
    episodes, frames, cfg = api.replay_episodes(args.tlog, mission)
    if not episodes:
        raise AerosurvError(f"{args.tlog}: no vehicle positions (GLOBAL_POSITION_INT) to draw")
    what = f"mission {mission.name}" if mission else args.tlog.name
    written = []
    if wanted(args):
        record = api.replay_record(episodes, cfg, what, mission)
        for path, write in ((args.acmi, api.write_acmi), (args.kml, api.write_kml), (args.html, api.write_html)):
            if path:
                written.append(str(write(record, path)))
    shown = episodes[:MAX_PANELS]
    more = f", the first {len(shown)} drawn" if len(shown) < len(episodes) else ""
    out = args.out or args.tlog.with_suffix(".png")
    api.draw_replay(shown, cfg, f"{what}: {plural(len(episodes), 'episode')}{more}", out)
    files = "; flight files " + ", ".join(written) if written else ""
    print(f"{args.tlog}: {plural(len(episodes), 'episode')}{more}, {plural(frames, 'frame')}; wrote {out}{files}")
    return 0
