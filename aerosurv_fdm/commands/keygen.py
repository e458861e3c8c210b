"""`aerosurv keygen FILE`: make a MAVLink2 signing key file for `--signing-key` (and MAVProxy)."""

from __future__ import annotations

import argparse
from pathlib import Path

from aerosurv_fdm import api


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("keygen", help="make a MAVLink2 signing key file (mode 0600)")
    p.add_argument("file", type=Path, help="where to write the key (keep it out of mission files and git)")
    p.add_argument("--force", action="store_true", help="replace an existing key file")
    p.add_argument("--parents", action="store_true", help="create the key's folder if it does not exist")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    passphrase = api.make_signing_key(args.file, force=args.force, parents=args.parents)
    print(f"wrote {args.file} (mode 0600). MAVProxy operators: `signing key {passphrase}`")
    return 0
