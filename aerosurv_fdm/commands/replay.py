"""`aerosurv replay TLOG`: draw the flight recorded in a .tlog, or stream it again to a ground station.

With `--to URL` the vehicles' frames are sent again with their recorded timing (scaled by --speed),
so MAVProxy or QGroundControl can watch a recorded flight headless (mavplayback.py needs a display).
"""

from __future__ import annotations

import argparse
import math
import re
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.commands.common import plural
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import tlog
from aerosurv_fdm.mavlink.config import MavlinkConfig

EPISODE_END = re.compile(r"episode (\d+): (\w+) after (\d+) steps")  # the fleet's STATUSTEXT at each episode end
MAX_PANELS = 12


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="plot the flight recorded in a .tlog")
    p.add_argument("tlog", type=Path, help="a .tlog written by `aerosurv fly --tlog` (or MAVProxy)")
    p.add_argument("--out", type=Path, default=None, help="PNG to write (default: TLOG with .png)")
    p.add_argument("--to", default=None, metavar="URL", help="stream the vehicles' frames to a GCS instead")
    p.add_argument("--speed", type=float, default=1.0, help="with --to: playback speed factor (default 1)")
    p.add_argument("--mission", default=None, metavar="MISSION",
                   help="the mission flown (path or preset): its name in the title, its system ids for the vehicles")
    p.set_defaults(func=main)


def stream(path: Path, url: str, speed: float) -> int:
    """Send every vehicle frame (component 1) of the tlog to `url`, paced by its timestamps."""
    from aerosurv_fdm.mavlink import link

    out = link.open_link(url)
    sent, first, start = 0, None, time.monotonic()
    try:
        for t, msg in tlog.read(path):
            if msg.get_srcComponent() != 1:
                continue
            first = t if first is None else first
            delay = (t - first) / speed - (time.monotonic() - start)
            if delay > 0:
                time.sleep(delay)
            out.send(link.frame_bytes(msg))
            sent += 1
    finally:
        out.close()
    return sent


@dataclass
class Episode:
    """One episode's tracks from a tlog, (lon, lat) per point, keyed by system id."""

    title: str = "unfinished episode"
    vehicles: dict[int, list[tuple[float, float]]] = field(default_factory=lambda: defaultdict(list))
    ufv: list[tuple[float, float]] = field(default_factory=list)
    ufv_name: str = "UFV"


def read_episodes(path: Path, cfg: MavlinkConfig) -> tuple[list[Episode], int]:
    """The tlog cut into episodes at the fleet's end-of-episode messages; also the number of frames."""
    episodes, frames = [Episode()], 0
    for _, msg in tlog.read(path):
        frames += 1
        kind, ep = msg.get_type(), episodes[-1]
        if kind == "GLOBAL_POSITION_INT" and msg.get_srcComponent() == 1:
            ep.vehicles[msg.get_srcSystem()].append((msg.lon / 1e7, msg.lat / 1e7))
        elif kind == "ADSB_VEHICLE" and msg.ICAO_address == cfg.ufv_icao:
            point = (msg.lon / 1e7, msg.lat / 1e7)
            if not ep.ufv or ep.ufv[-1] != point:  # every vehicle reports the same target: keep one
                ep.ufv.append(point)
            ep.ufv_name = f"UFV ({msg.callsign.strip()})" if msg.callsign.strip() else "UFV"
        elif kind == "STATUSTEXT" and (end := EPISODE_END.match(msg.text)):
            ep.title = f"episode {end[1]}: {end[2].lower()} after {end[3]} steps"
            episodes.append(Episode())
    return [e for e in episodes if e.vehicles], frames


def vehicle_name(sysid: int, cfg: MavlinkConfig) -> str:
    if sysid == cfg.sentinel_sysid:
        return "sentinel"
    return f"searcher {sysid - cfg.first_searcher_sysid + 1}" if sysid >= cfg.first_searcher_sysid else f"sysid {sysid}"


def draw(episodes: list[Episode], cfg: MavlinkConfig, heading: str, out: Path) -> None:
    """One panel per episode: every vehicle's track as a line, the UFV in red, the end points marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.plots import SEARCHER_COLOURS

    cols = min(3, len(episodes))
    rows = math.ceil(len(episodes) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 5.5 * rows), squeeze=False)
    for ax, ep in zip(axes.flat, episodes):
        for sysid, pts in sorted(ep.vehicles.items()):
            name = vehicle_name(sysid, cfg)
            colour = "grey" if name == "sentinel" else SEARCHER_COLOURS[(sysid - 1) % len(SEARCHER_COLOURS)]
            xs, ys = zip(*pts)
            ax.plot(xs, ys, "-", color=colour, lw=1.4, label=name)
            ax.plot(xs[-1], ys[-1], "o", color=colour, ms=4)
        if ep.ufv:
            xs, ys = zip(*ep.ufv)
            ax.plot(xs, ys, "-", color="tab:red", lw=1.6, label=ep.ufv_name)
            ax.plot(xs[-1], ys[-1], "^", color="tab:red", ms=6)
        ax.set_title(ep.title, fontsize=10)
        ax.set_xlabel("longitude (deg)")
        ax.set_ylabel("latitude (deg)")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    for ax in list(axes.flat)[len(episodes):]:
        ax.set_visible(False)
    fig.suptitle(heading, fontsize=12)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(args: argparse.Namespace) -> int:
    if not args.tlog.is_file():
        raise AerosurvError(f"{args.tlog}: no such tlog")
    if args.to:
        if not args.speed > 0:
            raise AerosurvError("--speed must be > 0")
        print(f"{args.tlog}: sent {stream(args.tlog, args.to, args.speed)} frames to {args.to}")
        return 0
    mission = mission_mod.load(args.mission) if args.mission else None
    cfg = mission.mavlink if mission else MavlinkConfig()
    episodes, frames = read_episodes(args.tlog, cfg)
    if not episodes:
        raise AerosurvError(f"{args.tlog}: no vehicle positions (GLOBAL_POSITION_INT) to draw")
    shown = episodes[:MAX_PANELS]
    what = f"mission {mission.name}" if mission else args.tlog.name
    more = f", the first {len(shown)} drawn" if len(shown) < len(episodes) else ""
    out = args.out or args.tlog.with_suffix(".png")
    draw(shown, cfg, f"{what}: {plural(len(episodes), 'episode')}{more}", out)
    print(f"{args.tlog}: {plural(len(episodes), 'episode')}{more}, {plural(frames, 'frame')}; wrote {out}")
    return 0
