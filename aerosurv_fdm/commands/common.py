"""What every episode-running command shares: --seed/--episodes/--json/--quiet/--set, validation and output."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from aerosurv_fdm import api
from aerosurv_fdm.api import Mission
from aerosurv_fdm.errors import Interrupted

RUNS_DIR = Path("runs")


def _whole(text: str, least: int, problem: str) -> int:
    """`text` as a whole number of at least `least`; else argparse's one-line error, `problem` naming the rule."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"{problem}, got {value}")
    return value


def positive_int(text: str) -> int:
    """argparse type of a count that must be at least 1 (episodes): rejected before anything runs."""
    return _whole(text, 1, "must be at least 1")


def non_negative_int(text: str) -> int:
    """argparse type of a count where 0 means none (pictures, flights)."""
    return _whole(text, 0, "must be 0 or more")


def seed_value(text: str) -> int:
    """argparse type of a root seed (numpy's SeedSequence takes no negative numbers)."""
    return _whole(text, 0, "a seed is 0 or more")


def out_folder(text: str) -> str:
    """argparse type of an output folder: an existing file there is rejected before anything runs."""
    if Path(text).exists() and not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a file, not a folder")
    return text


def out_file(text: str) -> str:
    """argparse type of an output file: a folder there is rejected before anything runs (and nothing is lost
    at the end of a long run)."""
    if Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder, not a file")
    parent = next((q for q in Path(text).absolute().parents if q.exists()), None)
    if parent is not None and not parent.is_dir():
        raise argparse.ArgumentTypeError(f"{parent} is a file, not a folder")
    return text


def add_seed_option(p: argparse.ArgumentParser, default: str = "the mission's seed") -> None:
    p.add_argument("--seed", type=seed_value, default=None, help=f"root seed (default: {default})")


HELD_OUT = "the mission's held-out seed, whose episodes no training run sees; the output names it"


def add_output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object as the last stdout line")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def add_mission_argument(p: argparse.ArgumentParser, optional: bool = False) -> None:
    """MISSION: required, or (optional) defaulting to the quick start's preset."""
    what = f"mission YAML file or preset name ({', '.join(api.mission_presets())})"
    p.add_argument("mission", nargs="?" if optional else None, default=None,
                   help=f"{what}; default: {api.DEFAULT_MISSION}" if optional else what)
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a mission field, e.g. --set ufv.far_field=continuous (repeatable)")


def add_policy_options(p: argparse.ArgumentParser) -> None:
    """--policy and --greedy: the policy a command runs."""
    p.add_argument("--policy", required=True,
                   help="random | pursuit | intercept | encircle | pretrained:NAME (aerosurv policies) | RUN_DIR | "
                   "CHECKPOINT | module:Name (baselines.md)")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")


def add_ufv_policy_option(p: argparse.ArgumentParser) -> None:
    """--ufv-policy: a trained evader flies the UFV instead of the paper's force law."""
    p.add_argument("--ufv-policy", default=None, metavar="RUN_OR_CHECKPOINT",
                   help="a learned evader (aerosurv train --side ufv) flies the UFV instead of the force law")


def add_episode_options(p: argparse.ArgumentParser, episodes: int | None, seed: str = "the mission's seed",
                        what: str = "episodes to run") -> None:
    """The options of every command that runs episodes: --seed (default `seed`), --episodes, --json, --quiet."""
    add_seed_option(p, seed)
    default = f"default {episodes}" if episodes is not None else "default: the mission's plan"
    p.add_argument("--episodes", type=positive_int, default=episodes, help=f"{what} ({default})")
    add_output_options(p)


def load_mission(args: argparse.Namespace) -> Mission:
    return api.load_mission(args.mission, args.overrides)


def seed_of(args: argparse.Namespace, mission: Mission) -> int:
    """--seed, or the held-out evaluation seed of the mission (`api.default_seed`, as every command defaults to)."""
    return api.default_seed(mission, args.seed)


def emit(args: argparse.Namespace, result: dict[str, Any], text: str) -> None:
    """Human text, or (with --json) the text on stderr and one JSON object as the last stdout line."""
    if getattr(args, "json", False):
        if text and not args.quiet:
            print(text, file=sys.stderr)
        print(json.dumps(result, sort_keys=False))
    else:
        print(text)


def plural(n: int, word: str) -> str:
    """'1 episode', '2 episodes'."""
    return f"{n:,} {word}" if n == 1 else f"{n:,} {word}s"


RATE_COLUMNS = (("success", "success_rate"), ("reached", "reached_rate"), ("escaped", "escaped_rate"),
                ("timeout", "timeout_rate"), ("mean steps", "mean_steps"), ("episodes/s", "episodes_per_s"))


def rates_table(rows: dict[str, dict[str, Any]], title: str) -> str:
    """A titled table of outcome rates, one row per policy or backend; the name column fits the longest name."""
    width = max(len("policy"), *(len(name) for name in rows))
    lines = [title, f"{'policy':<{width}}" + "".join(f"{head:>12}" for head, _ in RATE_COLUMNS)]
    for name, r in rows.items():
        cells = "".join(f"{100 * r[key]:>11.2f}%" if key.endswith("_rate") else f"{r[key]:>12,.1f}"
                        for _, key in RATE_COLUMNS)
        lines.append(f"{name:<{width}}{cells}")
    return "\n".join(lines)


def resume_command(args: argparse.Namespace, run_dir: Path, *flags: str) -> str:
    """The command line the user typed, pinned to its run folder and with `flags` added: how to continue it."""
    words = ["aerosurv", *args.argv]
    if getattr(args, "out", None) is None:
        words += ["--out", str(run_dir)]
    words += [f for f in flags if f not in words]
    return shlex.join(words)


@contextmanager
def resumable(args: argparse.Namespace, run_dir: Path, *flags: str) -> Iterator[None]:
    """Ctrl-C inside the block leaves a resumable run folder: tell the user the command that continues it."""
    try:
        yield
    except KeyboardInterrupt as exc:
        if isinstance(exc, Interrupted):
            raise
        raise Interrupted(resume_command(args, run_dir, *flags)) from None
