"""The `aerosurv` command: parse, hand over to one subcommand module, turn user errors into exit code 2."""

from __future__ import annotations

import argparse
import importlib
import sys

from aerosurv_fdm.errors import AerosurvError

COMMANDS = ("run", "check", "evaluate", "train", "sweep", "fly", "pilot", "keygen", "replay")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="aerosurv",
        description="Cooperative searcher UAVs against an evading target: train, evaluate, fly, watch.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"aerosurv_fdm.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except AerosurvError as exc:
        print(f"aerosurv {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"aerosurv {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
