"""A training run killed with SIGKILL and resumed ends exactly where an uninterrupted run does."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support.cli import metrics_rows as _metrics
from support.resume import kill_and_resume

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.learn import checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.learn.trainer import Trainer

EPISODES = 20_000
ROOT = Path(__file__).resolve().parents[1]


def _train(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "train", "smoke", "--episodes", str(EPISODES),
           "--out", str(out), "--quiet", *extra]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _done(out: Path) -> int:
    try:
        return checkpoint.read_meta(out)["episodes_done"]
    except CheckpointError:
        return 0


@pytest.mark.e2e
def test_kill_and_resume_is_identical(tmp_path):
    mission = mission_mod.load("smoke")
    reference = Trainer(mission, tmp_path / "ref", episodes=EPISODES)
    reference.run()

    out = tmp_path / "killed"
    kill_and_resume(lambda *extra: _train(out, *extra), lambda: _done(out), 500, EPISODES)
    assert _metrics(out) == _metrics(tmp_path / "ref")
    grid = RbfGrid.from_mission(mission)
    tables, meta = checkpoint.load(out, grid, mission)
    assert meta["episodes_done"] == EPISODES
    assert np.array_equal(tables.w, reference.tables.w)
    assert np.array_equal(tables.e_sum, reference.tables.e_sum)
