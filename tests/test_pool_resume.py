"""A pool run killed with SIGKILL in any phase and resumed ends exactly where an uninterrupted run does (the
team, every evader, the phases recorded); Ctrl-C exits 130 with the command that resumes it."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from support.cli import metrics_rows
from support.resume import kill_and_resume, wait_until

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.learn.evader import CHECKPOINT as EVADER
from aerosurv_fdm.learn.mappo_config import CHECKPOINT as TEAM
from aerosurv_fdm.learn.pool import PoolTrainer

ROOT = Path(__file__).resolve().parents[1]
SETS = ("training.learner=mappo", "mappo.episodes=1024", "mappo.envs=512", "mappo.hidden=32", "mappo.embed=8",
        "pool.rounds=1", "pool.team_episodes=2048", "pool.evader_episodes=3072")


def _train(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "train", "paper-cond2", "--opponents", "pool",
           *(a for s in SETS for a in ("--set", s)), "--out", str(out), "--quiet", *extra]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _done(file: Path) -> int:
    try:
        return json.loads(torch.load(file, map_location="cpu", weights_only=True)["meta"])["episodes_done"]
    except Exception:  # not written yet, or being renamed into place
        return 0


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("pool") / "ref"
    mission = mission_io.load(mission_io.MISSIONS_DIR / "paper-cond2.yaml", overrides=SETS)
    PoolTrainer(mission, out).run()
    return out


def _same(a: Path, b: Path) -> None:
    assert json.loads((a / "pool.json").read_text()) == json.loads((b / "pool.json").read_text())
    for folder, name in (("", TEAM), ("evaders/1", EVADER)):
        assert metrics_rows(a / folder) == metrics_rows(b / folder)
        ref = torch.load(a / folder / name, weights_only=True)["tensors"]["nets"]
        got = torch.load(b / folder / name, weights_only=True)["tensors"]["nets"]
        assert all(torch.equal(ref[k], got[k]) for k in ref)


@pytest.mark.e2e
@pytest.mark.parametrize("phase,file,least,total", [("evader-1", f"evaders/1/{EVADER}", 1024, 3072),
                                                    ("team-1", TEAM, 1536, 3072)])
def test_kill_and_resume_in_any_phase_is_identical(reference, tmp_path, phase, file, least, total):
    out = tmp_path / "killed"
    kill_and_resume(lambda *extra: _train(out, *extra), lambda: _done(out / file), least, total)
    _same(reference, out)


@pytest.mark.e2e
def test_ctrl_c_exits_130_with_the_command_that_resumes(tmp_path):
    out = tmp_path / "stopped"
    proc = _train(out)
    wait_until(lambda: _done(out / "evaders" / "1" / EVADER), 1024, proc)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "resume with: aerosurv train paper-cond2 --opponents pool" in err, err
    assert json.loads((out / "pool.json").read_text())["done"] == ["team-0"]
