"""One cell of a bench: a policy on a scenario for one seed; its key, its file, and its row.

Why a file per cell: a finished cell is written atomically the moment it is known, so a bench stopped by
Ctrl-C or `kill -9` loses at most the cells that were running, and a rerun reads back every cell whose key
(mission hash, policy, seed, episodes, world) is unchanged instead of computing it again.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm import seeds as seeds_mod
from aerosurv_fdm.results import RATED, Evaluation
from aerosurv_fdm.storage import atomic_write_text
from aerosurv_fdm.world.base import Outcome

if TYPE_CHECKING:
    from aerosurv_fdm.bench.suites import Scenario
    from aerosurv_fdm.policies import Policy

CELLS_DIR = "cells"
RATES = tuple(f"{o.label}_rate" for o in RATED)


def root_seed(seed: int) -> int:
    """The root seed bench seed `seed` draws its episodes from: the held-out seed of a mission seeded `seed`,
    so no bench seed ever replays a training run's episodes (docs/bench.md)."""
    return seeds_mod.held_out(seed)


def _slug(text: str) -> str:
    """A folder name for `text`, kept apart from any other text by a short digest."""
    digest = hashlib.sha256(text.encode()).hexdigest()[:8]
    return f"{re.sub(r'[^A-Za-z0-9._=+-]', '_', text)[:40]}-{digest}"


@dataclass(frozen=True)
class Cell:
    """Everything one evaluation needs, resolved (a Ray worker gets objects, not paths)."""

    scenario: Scenario = field(repr=False)
    spec: str  # the policy as the user named it
    policy: Policy | None = field(repr=False)  # None: the policy cannot fly this scenario
    seed: int
    episodes: int
    backend: str
    mission_hash: str
    reason: str = ""  # why the policy cannot fly it
    ufv_spec: str = ""  # a learned evader flying the UFV (--ufv-policy as named), "" for the force law
    ufv_policy: Any = field(default=None, repr=False)  # that evader, loaded

    @property
    def key(self) -> dict[str, Any]:
        """What makes a stored cell this cell: a change of any of it computes the cell again."""
        evader = {"ufv_policy": self.ufv_spec} if self.ufv_spec else {}  # force-law cells keep their old keys
        return {"scenario": self.scenario.name, "mission_hash": self.mission_hash, "policy": self.spec,
                "seed": self.seed, "episodes": self.episodes, "backend": self.backend, **evader}

    def path(self, out: Path) -> Path:
        return out / CELLS_DIR / _slug(self.scenario.name) / _slug(self.spec) / f"seed{self.seed}.json"

    def base_row(self) -> dict[str, Any]:
        """The row's labels: what was evaluated, and where its episodes come from."""
        return {"scenario": self.scenario.name, "mission": self.scenario.mission.name, "policy": self.spec,
                "seed": self.seed, "root_seed": root_seed(self.seed), "backend": self.backend,
                "episodes": self.episodes}

    def row(self, result: Evaluation, commit: str) -> dict[str, Any]:
        """The bench row of this cell's evaluation."""
        won = result.outcomes == Outcome.SUCCESS
        steps = float(result.steps[won].mean()) if won.any() else None
        dt_h = self.scenario.mission.dt_h
        return {**self.base_row(), "applicable": True, "reason": "", **result.rates(), "successes": int(won.sum()),
                "mean_detection_steps": steps, "mean_detection_h": None if steps is None else steps * dt_h,
                "commit": commit, "mission_hash": self.mission_hash}

    def not_applicable(self) -> dict[str, Any]:
        """The row of a policy that cannot fly the scenario: no rates, the reason."""
        return {**self.base_row(), "applicable": False, "reason": self.reason, **dict.fromkeys(RATES),
                "successes": None, "mean_detection_steps": None, "mean_detection_h": None, "commit": "",
                "mission_hash": self.mission_hash}


def read(cell: Cell, out: Path) -> dict[str, Any] | None:
    """The stored row of `cell`, or None when it is missing, unreadable or another cell's."""
    try:
        stored = json.loads(cell.path(out).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return stored.get("row") if isinstance(stored, dict) and stored.get("key") == cell.key else None


def write(cell: Cell, out: Path, row: dict[str, Any], wall_s: float) -> None:
    """Store a finished cell (its wall time only here: the bench files stay the same on every machine)."""
    path = cell.path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps({"key": cell.key, "row": row, "wall_s": round(wall_s, 3)}, indent=1))


def pooled(rows: list[dict[str, Any]]) -> tuple[int, int]:
    """(successes, episodes) over the applicable rows of one policy on one scenario."""
    rows = [r for r in rows if r["applicable"]]
    return sum(r["successes"] for r in rows), sum(r["episodes"] for r in rows)

