"""`aerosurv replay TLOG`: draw the flight recorded in a .tlog (searchers, sentinel, UFV) from the log."""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict
from pathlib import Path

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import tlog


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="plot the flight recorded in a .tlog")
    p.add_argument("tlog", type=Path, help="a .tlog written by `aerosurv fly --tlog` (or MAVProxy)")
    p.add_argument("--out", type=Path, default=None, help="PNG to write (default: TLOG with .png)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not args.tlog.is_file():
        raise AerosurvError(f"{args.tlog}: no such tlog")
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
