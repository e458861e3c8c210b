"""Pretrained teams shipped with the package: `--policy pretrained:NAME` in every command and the API.

Why: choosing a policy should not start with minutes of MAPPO training. Each team is one folder
`aerosurv_fdm/pretrained/NAME/` with two files: the weights (the actor only: the critic and the
optimiser serve training, not play) and `card.yaml`, which says what trained it (the mission and its
hash, the exact `aerosurv train` command, the commit, wall time, episodes, seed), the SHA-256 of the
weights file and the team's measured evaluation. Adding a team is adding such a folder
(`tools/make_pretrained.py` writes one from a run folder); nothing lists the teams by name.

The file's checksum is checked on every load, so a damaged or swapped file is refused, never flown.
A team plays as its card's evaluation was measured (`greedy: true` for MAPPO, the argmax action).
"""

from __future__ import annotations

import hashlib
import importlib.resources
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from aerosurv_fdm.errors import AerosurvError

PREFIX = "pretrained:"
CARD = "card.yaml"
REQUIRED = ("name", "mission", "mission_hash", "learner", "command", "commit", "weights", "sha256", "greedy",
            "training", "evaluation")


def root() -> Path:
    """The folder holding one subfolder per shipped team."""
    return Path(str(importlib.resources.files("aerosurv_fdm.pretrained")))


def is_pretrained(spec: str) -> bool:
    """Whether a --policy names a shipped team."""
    return spec.startswith(PREFIX)


def names() -> tuple[str, ...]:
    """Every shipped team, sorted: each folder of `root()` that has a card."""
    return tuple(sorted(p.parent.name for p in root().glob(f"*/{CARD}")))


@dataclass(frozen=True)
class Team:
    """A shipped team: its card (as read) and the weights file, checked against the card's SHA-256."""

    name: str
    card: dict[str, Any]
    folder: Path

    @property
    def weights(self) -> Path:
        return self.folder / self.card["weights"]

    def verified(self) -> Path:
        """The weights file after its checksum has matched the card's; AerosurvError otherwise."""
        try:
            digest = hashlib.sha256(self.weights.read_bytes()).hexdigest()
        except OSError as exc:
            raise AerosurvError(f"{PREFIX}{self.name}: cannot read {self.weights} ({exc.strerror})") from None
        if digest != self.card["sha256"]:
            raise AerosurvError(f"{PREFIX}{self.name}: {self.weights} fails its SHA-256 checksum "
                                f"(card {self.card['sha256'][:12]}..., file {digest[:12]}...): corrupt or replaced")
        return self.weights


def team(spec: str) -> Team:
    """The team `pretrained:NAME` (or NAME) with its card read and checked for every field."""
    name = spec.removeprefix(PREFIX)
    folder = root() / name
    if not name or "/" in name or "\\" in name or not (folder / CARD).is_file():
        raise AerosurvError(f"--policy {PREFIX}{name}: no such pretrained team; shipped: "
                            f"{', '.join(names()) or 'none'} (aerosurv policies)")
    try:
        card = yaml.safe_load((folder / CARD).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise AerosurvError(f"{PREFIX}{name}: unreadable {CARD} ({str(exc).splitlines()[0][:120]})") from None
    missing = [k for k in REQUIRED if not isinstance(card, dict) or k not in card]
    if missing:
        raise AerosurvError(f"{PREFIX}{name}: {CARD} lacks {', '.join(missing)}")
    return Team(name, card, folder)


def teams() -> list[Team]:
    """Every shipped team, sorted by name."""
    return [team(name) for name in names()]


def summary(shipped: Team) -> dict[str, Any]:
    """One team's line: what trained it, how long, and its measured evaluation (success with its interval)."""
    card, ev = shipped.card, shipped.card["evaluation"]
    return {"policy": f"{PREFIX}{shipped.name}", "mission": card["mission"], "command": card["command"],
            "commit": card["commit"], "training_wall_s": card["training"]["wall_s"],
            "training_cpu_s": card["training"]["cpu_s"],
            "training_episodes": card["training"]["episodes"], "eval_seed": ev["seed"], "eval_episodes": ev["episodes"],
            **{f"{k}_rate": ev[k]["rate"] for k in ("success", "reached", "escaped", "timeout", "flight_error")},
            "success_wilson95": ev["success"]["wilson95"], "mean_steps_to_detection": ev["mean_steps_to_detection"]}
