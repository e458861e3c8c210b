"""The `aerosurv` command: parse, hand over to one subcommand module, turn user errors into exit code 2."""

from __future__ import annotations

import argparse
import importlib
import sys

from aerosurv_fdm import compiled
from aerosurv_fdm.errors import AerosurvError, Interrupted, user_error

COMMANDS = ("run", "check", "evaluate", "train", "sweep", "fly", "pilot", "keygen", "replay", "export", "bench",
            "policies")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="aerosurv",
        description="Cooperative searcher UAVs against an evading target: train, evaluate, fly, watch.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"aerosurv_fdm.commands.{name}").register(sub)
    return parser


def _compile_notice() -> None:
    """One line before the first run's wait for numba (later runs load the kernels from its cache)."""
    print("compiling kernels (first run only)…", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    compiled.on_next_compile(None if getattr(args, "quiet", False) else _compile_notice)
    try:
        return int(args.func(args) or 0)
    except (AerosurvError, OSError, ImportError) as exc:  # OSError: a path; ImportError: an optional package
        line = user_error(exc)
        if line is None:
            raise
        print(f"aerosurv {args.command}: error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        hint = f", resume with: {exc.resume}" if isinstance(exc, Interrupted) else ""
        print(f"aerosurv {args.command}: interrupted{hint}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
