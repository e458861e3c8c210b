"""Benchmarks: every policy of a list on the same seeded episodes of every scenario of a suite.

Why two steps: `plan_bench` loads the suite and makes every policy for every scenario, so every mistake (a
missing mission, a bad override, an unknown policy) surfaces before any episode runs and the caller knows
the size of the work; `run_bench` then computes the cells not yet stored in `out` and writes the bench files.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm.parallel import Workers

if TYPE_CHECKING:
    from aerosurv_fdm.bench.cells import Cell
    from aerosurv_fdm.bench.suites import Suite
    from aerosurv_fdm.parallel import Ticker

DEFAULT_EPISODES = 1000


def bench_suites() -> list[str]:
    """The suites shipped with the package: paper, weather, evasion, teams, flight."""
    from aerosurv_fdm.bench.suites import suite_names

    return suite_names()


@dataclass(frozen=True)
class BenchPlan:
    """A checked bench: the suite, and one cell per scenario x policy x seed (n/a cells included)."""

    suite: Suite = field(repr=False)
    policies: list[str]
    seeds: list[int]
    episodes: int
    backend: str
    cells: list[Cell] = field(repr=False)

    @property
    def total_episodes(self) -> int:
        return sum(c.episodes for c in self.cells if c.policy is not None)


@dataclass(frozen=True)
class BenchRun:
    """What a bench wrote, and how much of it was computed now."""

    out: Path
    bench: dict[str, Any] = field(repr=False)  # the content of bench.json
    files: list[Path]
    reused: int  # cells read back from an earlier (interrupted) run
    computed: int
    not_applicable: int
    wall_s: float

    def to_dict(self) -> dict[str, Any]:
        return {"suite": self.bench["suite"], "out": str(self.out), "files": [str(p) for p in self.files],
                "cells": len(self.bench["rows"]), "reused": self.reused, "computed": self.computed,
                "not_applicable": self.not_applicable, "wall_s": round(self.wall_s, 3),
                "summary": self.bench["summary"]}


def plan_bench(suite: str | Path, policies: list[str] | str, *, seeds: list[int] | str = "1-3",
               episodes: int | None = None, backend: str | None = None,
               ufv_policy: str | Path | None = None) -> BenchPlan:
    """The bench of `policies` on suite `suite` (a shipped name or a YAML file), every cell checked.

    Bench seed s draws the episodes of root seed `seeds.held_out(s)`, the seed `aerosurv evaluate` uses by
    default for a mission seeded s; `episodes` and `backend` default to the suite's (else 1000, kinematic).
    `ufv_policy` (a learned evader's run folder or checkpoint) flies the UFV of every cell instead of the force law.
    """
    from aerosurv_fdm.bench.runner import plan
    from aerosurv_fdm.bench.suites import load_suite
    from aerosurv_fdm.sweep import parse_seeds

    loaded = load_suite(suite)
    specs = [p.strip() for p in policies.split(",")] if isinstance(policies, str) else list(policies)
    seed_list = parse_seeds(seeds) if isinstance(seeds, str) else list(seeds)
    n = episodes or loaded.episodes or DEFAULT_EPISODES
    world = backend or loaded.backend or "kinematic"
    return BenchPlan(loaded, specs, seed_list, n, world,
                     plan(loaded, specs, seed_list, n, world, None if ufv_policy is None else str(ufv_policy)))


def run_bench(bench: BenchPlan, out: str | Path, workers: int | Workers = 1,
              progress: Ticker | None = None) -> BenchRun:
    """Compute the cells not stored in `out` yet (each stored as it finishes), then write bench.csv,
    bench.json, report.md and heatmap.png; the same files for any `workers` and after any interruption."""
    from aerosurv_fdm.bench import report, runner

    start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tally = runner.Tally()
    workers = workers if isinstance(workers, Workers) else Workers(workers)
    rows = runner.run(bench.cells, out, workers, progress, tally)
    document = report.document(bench.suite, bench.policies, bench.seeds, bench.episodes, bench.backend, rows)
    evader = next((c.ufv_spec for c in bench.cells if c.ufv_spec), "")
    if evader:  # the UFV was a learned evader: the files say so (and the command that repeats them)
        document["ufv_policy"] = evader
    files = report.write(out, document)
    return BenchRun(out, document, files, tally.reused, tally.computed, tally.not_applicable,
                    time.perf_counter() - start)


def leaderboard(bench_json: dict[str, Any]) -> str:
    """The README's results block made from a bench.json: its success table and the command that made it."""
    from aerosurv_fdm.bench.report import readme_block

    return readme_block(bench_json)


def bench_table(bench_json: dict[str, Any]) -> str:
    """The success table of a bench.json (markdown): a row per scenario, a column per policy."""
    from aerosurv_fdm.bench.report import success_table

    return success_table(bench_json)
