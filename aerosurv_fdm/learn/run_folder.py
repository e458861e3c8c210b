"""The run folder every learner trains into: mission.yaml, metrics.csv, a checkpoint, the learning curve.

Why one component: what a folder promises does not depend on the learner. It holds the resolved
mission it began with (a resume with other learnt settings is refused, naming the fields), one
metrics row per block rewritten atomically after each checkpoint, and a checkpoint written
atomically at each block's end; a Ctrl-C is held until the block's checkpoint is written
(`block()`), so a killed or interrupted run resumes from its last block to the very result an
uninterrupted run gives. A learner only says how to save and load its own checkpoint.
"""

from __future__ import annotations

import csv
import dataclasses
import io
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.compiled import deferred_interrupt
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.report import plot_curve
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.storage import atomic_write_text
from aerosurv_fdm.world.base import Outcome

OUTCOMES = (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED, Outcome.TIMEOUT)
MISSION_FILE, METRICS_FILE, CURVE_FILE = "mission.yaml", "metrics.csv", "learning_curve.png"


class RunError(AerosurvError):
    """A run folder that cannot be used as asked (exists without --resume, nothing to resume...)."""


@dataclass(frozen=True)
class TrainingSummary:
    """What a training call did: the run folder's size, this call's share, the learning curve."""

    run_dir: Path
    episodes: int  # episodes the run folder holds now
    trained_now: int  # of those, trained by this call (0: the run was already complete)
    block_success: tuple[float, ...]  # success rate per metrics block, first to last
    wall_s: float
    cpu_s: float
    learner: str = "psev"
    eta: float | None = None  # PSw/EV's learning rate
    details: dict[str, Any] = field(default_factory=dict)  # learner-specific figures for --json (device, ...)

    @property
    def final_success_rate(self) -> float | None:
        return self.block_success[-1] if self.block_success else None

    @property
    def episodes_per_s(self) -> float | None:
        """Training speed of this call (None when it trained nothing)."""
        return round(self.trained_now / self.wall_s, 1) if self.trained_now and self.wall_s > 0 else None

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (`--json`)."""
        eta = {} if self.eta is None else {"eta": self.eta}
        return {"learner": self.learner, "episodes": self.episodes, "trained_now": self.trained_now,
                "blocks": list(self.block_success), "final_success_rate": self.final_success_rate,
                "wall_s": self.wall_s, "cpu_s": self.cpu_s, "episodes_per_s": self.episodes_per_s, **eta,
                **self.details, "run_dir": str(self.run_dir)}


def default_run_dir(mission: Mission) -> Path:
    """runs/<mission>__s<seed>: where a run of this mission and seed goes unless told otherwise."""
    return Path("runs") / f"{mission.name}__s{mission.seed}"


def with_seed(mission: Mission, seed: int | None) -> Mission:
    """The mission with its root seed replaced (the run folder records the seed it used)."""
    return mission if seed is None else dataclasses.replace(mission, seed=seed)


def write_metrics(path: Path, rows: list[dict[str, Any]]) -> None:
    """metrics.csv, one row per block (rewritten whole: it is small and then always consistent)."""
    if not rows:
        return
    buf = io.StringIO(newline="")
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def read_metrics(path: Path) -> list[dict[str, float]]:
    """metrics.csv (of a run folder, or the file itself) back as rows of numbers."""
    path = Path(path)
    with open(path / METRICS_FILE if path.is_dir() else path, newline="", encoding="utf-8") as fh:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(fh)]


class RunFolder:
    """One run folder of `mission`, whose checkpoint file is `checkpoint` (the learner's own format)."""

    def __init__(self, path: Path, mission: Mission, checkpoint: str) -> None:
        self.path, self.mission = Path(path), mission
        self.checkpoint = self.path / checkpoint

    def resuming(self, resume: bool) -> bool:
        """Whether training continues the folder's checkpoint; refuses a folder that may not be used."""
        if not self.checkpoint.exists():
            return False
        if not resume:
            raise RunError(f"{self.path} already holds a run; pass --resume or choose another --out")
        check_same_mission(self.path, self.mission)
        return True

    def check_seed(self, meta: dict[str, Any]) -> None:
        """A checkpoint continues only the seed it was trained with."""
        if meta.get("seed") != self.mission.seed:
            raise RunError(f"{self.checkpoint}: trained with seed {meta.get('seed')}, not {self.mission.seed}")

    def check_plan(self, done: int, total: int, block: int = 1) -> None:
        """A run continues to a plan that holds its episodes, from a whole block."""
        if total < done:
            raise RunError(f"{self.checkpoint}: has {done} episodes; cannot continue to {total}")
        if total > done and done % block:
            raise RunError(f"{self.checkpoint}: has {done} episodes, which ends inside a block of {block}; it "
                           f"cannot continue to {total} (only a run stopped at a block's end can be extended)")

    def begin(self) -> None:
        """Create the folder and record the mission it trains."""
        self.path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.path / MISSION_FILE, mission_io.dumps(self.mission))

    @contextmanager
    def block(self) -> Iterator[None]:
        """One block's work and checkpoint: a Ctrl-C inside waits for the block's end (never inside numba)."""
        with deferred_interrupt():
            yield

    def write_metrics(self, rows: list[dict[str, Any]]) -> None:
        write_metrics(self.path / METRICS_FILE, rows)

    def finish(self, rows: list[dict[str, Any]], title: str) -> None:
        """The final metrics table and the learning curve."""
        self.write_metrics(rows)
        plot_curve(self.path / CURVE_FILE, rows, title)


def check_same_mission(run_dir: Path, mission: Mission) -> None:
    """A resumed run continues the mission it began with (any learner); only how far it goes may change.

    The jsbsim and mavlink sections are free: they do not touch training.
    """
    saved_path = run_dir / MISSION_FILE
    if not saved_path.is_file():
        return
    saved = mission_io.load(saved_path)
    differ = _differences(saved.to_dict(), mission.to_dict(), skip=("jsbsim", "mavlink"))
    if differ:
        shown = ", ".join(differ[:4]) + (f" and {len(differ) - 4} more" if len(differ) > 4 else "")
        asked = ("with other settings" if (saved.name, saved.seed) == (mission.name, mission.seed)
                 else f"as mission '{mission.name}' (seed {mission.seed})")
        raise RunError(f"{run_dir} holds a run of mission '{saved.name}' (seed {saved.seed}); it cannot be "
                       f"resumed {asked}: {shown} differ{'s' if len(differ) == 1 else ''}. "
                       "Choose another --out (or change only --episodes)")


def _differences(a: dict[str, Any], b: dict[str, Any], skip: tuple[str, ...] = (), prefix: str = "") -> list[str]:
    """Dotted paths of the fields where two mission dicts differ."""
    out: list[str] = []
    for key in sorted(set(a) | set(b)):
        if key in skip:
            continue
        va, vb = a.get(key), b.get(key)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += _differences(va, vb, prefix=f"{prefix}{key}.")
        elif va != vb:
            out.append(f"{prefix}{key}")
    return out
