"""--acmi, --kml, --html: the flight files of `aerosurv fly` and `aerosurv replay` (docs/flight-files.md)."""

from __future__ import annotations

import argparse

from aerosurv_fdm import api
from aerosurv_fdm.commands.common import out_file


def add_flight_file_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("flight files (docs/flight-files.md)")
    g.add_argument("--acmi", type=out_file, default=None, metavar="FILE", help="Tacview ACMI 2.2 text file")
    g.add_argument("--kml", type=out_file, default=None, metavar="FILE", help="KML for Google Earth")
    g.add_argument("--html", type=out_file, default=None, metavar="FILE",
                   help="self-contained replay in the browser")


def wanted(args: argparse.Namespace) -> bool:
    return bool(args.acmi or args.kml or args.html)


def files_of(args: argparse.Namespace, mission: api.Mission, title: str) -> api.FlightFiles | None:
    """The flight files asked for (None if none), opened now: a bad path fails before anything flies."""
    if not wanted(args):
        return None
    return api.flight_files(mission, title, args.acmi, args.kml, args.html)
