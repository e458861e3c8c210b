"""Planning a bench (every policy resolved on every scenario first) and running its cells, resumably.

Why this shape: every policy is made for every scenario before any episode runs, so an unknown policy stops
the bench at once, and a policy that cannot fly a scenario (a network made for another team size or state) is a
"not applicable" cell with the resolver's reason. The cells still to compute then go to `parallel.Runner`:
in this process, or one cell per Ray task; each cell is the evaluation `aerosurv evaluate` makes, so its
numbers do not depend on where it ran, and it is stored the moment it comes back.
"""

from __future__ import annotations

import copy
import subprocess
import time
from collections.abc import Iterator
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm import parallel
from aerosurv_fdm.bench import cells as cells_mod
from aerosurv_fdm.bench.cells import Cell
from aerosurv_fdm.bench.suites import Suite, SuiteError
from aerosurv_fdm.compiled import deferred_interrupt
from aerosurv_fdm.errors import AerosurvError, require
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.scenario_rules import CONDITIONS
from aerosurv_fdm.seeds import SPACE
from aerosurv_fdm.storage import mission_hash

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def commit() -> str:
    """The code a row was computed with: `git describe` of the source tree, else the package version."""
    from aerosurv_fdm import __version__

    root = Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file():
        try:
            done = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=root,
                                  capture_output=True, text=True, timeout=10)
        except (OSError, subprocess.SubprocessError):
            done = None
        if done is not None and done.returncode == 0 and done.stdout.strip():
            return done.stdout.strip()
    return f"v{__version__}"


def _resolve(spec: str, suite: Suite) -> list[tuple[Any, str]]:
    """(policy, "") or (None, reason) per scenario; a policy that no scenario accepts for a reason other than a
    checkpoint's fit is not a policy at all: that error is raised (one line, exit code 2)."""
    from aerosurv_fdm.api.missions import make_policy

    made: list[tuple[Any, str]] = []
    errors: list[AerosurvError] = []
    built: dict[str, tuple[Any, str]] = {}  # one policy per mission that differs in more than its conditions
    for scenario in suite.scenarios:
        key = _policy_key(scenario.mission)
        if key in built:
            made.append(built[key])
            continue
        try:
            made.append((make_policy(spec, scenario.mission), ""))
        except CheckpointError as exc:
            made.append((None, str(exc)))
        except AerosurvError as exc:
            errors.append(exc)
            made.append((None, str(exc)))
        built[key] = made[-1]
    if errors and len(errors) == len(suite.scenarios):
        raise errors[0]
    return made


def _policy_key(mission: Mission) -> str:
    """What building a policy may read of a mission: everything but its name and its operating conditions
    (a policy sees only states, so the weather presets of one base mission share one policy, loaded once)."""
    sections = [k for k in mission.to_dict() if k not in (*CONDITIONS, "name")]
    return mission_hash(mission, sections)


def plan(suite: Suite, specs: list[str], seeds: list[int], episodes: int, backend: str,
         ufv_policy: str | None = None) -> list[Cell]:
    """Every cell, scenario by scenario, policy by policy, seed by seed; all checked before anything runs.
    `ufv_policy`: a learned evader's run folder or checkpoint that flies the UFV of every cell."""
    if not specs or any(not s.strip() for s in specs):
        raise SuiteError(f"--policies {','.join(specs)!r}: expected a comma-separated list of policies")
    if len(set(specs)) != len(specs):
        raise SuiteError(f"--policies {','.join(specs)!r}: a policy is named twice")
    if any(s >= SPACE for s in seeds):
        raise SuiteError(f"--seeds: a bench seed is below 2**32, got {max(seeds)}")
    if backend == "jsbsim":
        require("jsbsim", "--backend jsbsim")
    from aerosurv_fdm.api.evaluation import make_evader

    evader = make_evader(ufv_policy)
    hashes = [mission_hash(s.mission) for s in suite.scenarios]
    made = {spec: _resolve(spec, suite) for spec in specs}
    return [Cell(scenario, spec, policy, seed, episodes, backend, h, reason, str(ufv_policy or ""), evader)
            for scenario, h, i in zip(suite.scenarios, hashes, range(len(hashes)))
            for spec in specs for policy, reason in [made[spec][i]] for seed in seeds]


@dataclass(frozen=True)
class CellTask:
    """A `parallel.Task` over cells: the cell's evaluation, exactly as `api.evaluate_policy` makes it."""

    commit: str

    def __call__(self, cell: Cell, progress: parallel.Ticker | None = None) -> tuple[dict[str, Any], float]:
        from aerosurv_fdm.api.evaluation import evaluate_policy

        start = time.perf_counter()
        policy = copy.deepcopy(cell.policy)  # a fresh policy per cell, as every `evaluate` makes its own
        # A Ctrl-C waits for a kinematic cell's end (under a second), never breaking a compiled kernel.
        with deferred_interrupt() if cell.backend == "kinematic" else nullcontext():
            result = evaluate_policy(cell.scenario.mission, policy, episodes=cell.episodes,
                                     seed=cells_mod.root_seed(cell.seed), backend=cell.backend, progress=progress,
                                     ufv_policy=cell.ufv_policy)
        return cell.row(result, self.commit), time.perf_counter() - start


@dataclass
class Tally:
    """How a bench went: cells read back, computed now, and not applicable."""

    reused: int = 0
    computed: int = 0
    not_applicable: int = 0


def run(cells: list[Cell], out: Path, workers: parallel.Workers, progress: parallel.Ticker | None = None,
        tally: Tally | None = None) -> list[dict[str, Any]]:
    """The row of every cell, in plan order: stored ones read back, the others computed and stored."""
    tally = tally if tally is not None else Tally()
    rows: dict[int, dict[str, Any]] = {}
    todo: list[int] = []
    for i, cell in enumerate(cells):
        if cell.policy is None:
            rows[i] = cell.not_applicable()
            tally.not_applicable += 1
        elif (stored := cells_mod.read(cell, out)) is not None:
            rows[i] = stored
            tally.reused += 1
        else:
            todo.append(i)
    done = sum(c.episodes for i, c in enumerate(cells) if i in rows and c.policy is not None)  # read back
    shifted = parallel._Shifted(progress, done) if progress and done else progress
    for i, (row, wall_s) in zip(todo, _compute([cells[i] for i in todo], workers, shifted)):
        cells_mod.write(cells[i], out, row, wall_s)
        rows[i] = row
        tally.computed += 1
    return [rows[i] for i in range(len(cells))]


def _compute(todo: list[Cell], workers: parallel.Workers,
             progress: parallel.Ticker | None) -> Iterator[tuple[dict[str, Any], float]]:
    if not todo:
        return
    task = CellTask(commit())
    with parallel.Runner(workers) as runner:
        yield from runner.map(task, todo, [c.episodes for c in todo], progress)
