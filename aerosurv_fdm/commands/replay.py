"""`aerosurv replay TLOG`: draw the flight recorded in a .tlog, or stream it again to a ground station.

With `--to URL` the vehicles' frames are sent again with their recorded timing (scaled by --speed),
so MAVProxy or QGroundControl can watch a recorded flight headless (mavplayback.py needs a display).
"""

from __future__ import annotations

import argparse
import time
from collections import Counter, defaultdict
from pathlib import Path

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import tlog


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="plot the flight recorded in a .tlog")
    p.add_argument("tlog", type=Path, help="a .tlog written by `aerosurv fly --tlog` (or MAVProxy)")
    p.add_argument("--out", type=Path, default=None, help="PNG to write (default: TLOG with .png)")
    p.add_argument("--to", default=None, metavar="URL", help="stream the vehicles' frames to a GCS instead")
    p.add_argument("--speed", type=float, default=1.0, help="with --to: playback speed factor (default 1)")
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


def main(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not args.tlog.is_file():
        raise AerosurvError(f"{args.tlog}: no such tlog")
    if args.to:
        if not args.speed > 0:
            raise AerosurvError("--speed must be > 0")
        print(f"{args.tlog}: sent {stream(args.tlog, args.to, args.speed)} frames to {args.to}")
        return 0
    tracks: dict[int, list[tuple[float, float]]] = defaultdict(list)
    traffic: dict[int, list[tuple[float, float]]] = defaultdict(list)
    kinds: Counter[str] = Counter()
    for _, msg in tlog.read(args.tlog):
        kind = msg.get_type()
        kinds[kind] += 1
        if kind == "GLOBAL_POSITION_INT" and msg.get_srcComponent() == 1:
            tracks[msg.get_srcSystem()].append((msg.lon / 1e7, msg.lat / 1e7))
        elif kind == "ADSB_VEHICLE":
            traffic[msg.ICAO_address].append((msg.lon / 1e7, msg.lat / 1e7))
    if not tracks:
        raise AerosurvError(f"{args.tlog}: no GLOBAL_POSITION_INT frames to draw")
    fig, ax = plt.subplots(figsize=(7, 7))
    for sysid, pts in sorted(tracks.items()):
        xs, ys = zip(*pts)
        ax.plot(xs, ys, ".", markersize=1.5, label=f"sysid {sysid}")
    for icao, pts in traffic.items():
        xs, ys = zip(*pts)
        ax.plot(xs, ys, "x", markersize=2, color="red", label=f"ADSB {icao:06X}")
    ax.set_xlabel("longitude (deg)")
    ax.set_ylabel("latitude (deg)")
    ax.set_title(f"{args.tlog.name}: {sum(kinds.values())} frames")
    ax.legend(loc="best", fontsize=7, markerscale=5)
    out = args.out or args.tlog.with_suffix(".png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    top = ", ".join(f"{k} {v}" for k, v in kinds.most_common(8))
    print(f"{args.tlog}: {len(tracks)} vehicles, {len(traffic)} ADSB targets; {top}\nwrote {out}")
    return 0
