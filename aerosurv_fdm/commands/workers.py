"""--workers N and --ray-address: the options of every command (and tool) that can spread its work over Ray."""

from __future__ import annotations

import argparse

from aerosurv_fdm.api import Workers
from aerosurv_fdm.commands.common import positive_int


def ray_address(text: str) -> str:
    """argparse type: `auto`, HOST:PORT or ray://HOST:PORT."""
    if text != "auto":
        host, _, port = text.removeprefix("ray://").rpartition(":")
        if not host or not port.isdigit():
            raise argparse.ArgumentTypeError(f"expected auto, HOST:PORT or ray://HOST:PORT, got {text!r}")
    return text


def add_worker_options(p: argparse.ArgumentParser, what: str = "episodes") -> None:
    g = p.add_argument_group("parallel runs (Ray)")
    g.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help=f"run {what} in N parallel Ray workers (default 1: in this process, no Ray)")
    g.add_argument("--ray-address", type=ray_address, default=None, metavar="ADDR",
                   help="join a running Ray cluster (auto, HOST:PORT or ray://HOST:PORT) instead of starting "
                        "a local one; see docs/usage.md, 'Running on a cluster'")


def workers_of(args: argparse.Namespace) -> Workers:
    return Workers(args.workers, args.ray_address)
