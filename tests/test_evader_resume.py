"""An evader training run killed with SIGKILL and resumed ends exactly where an uninterrupted run does; Ctrl-C
exits 130 with the command that resumes it."""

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

from aerosurv_fdm import api
from aerosurv_fdm.learn.evader import CHECKPOINT, EvaderTrainer
from aerosurv_fdm.policies.baselines import InterceptPolicy

EPISODES = 10_240  # ten iterations of the default 1024 episodes
ROOT = Path(__file__).resolve().parents[1]


def _train(out: Path, *extra: str) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "train", "paper-cond2", "--side", "ufv", "--against",
           "intercept", "--episodes", str(EPISODES), "--out", str(out), "--quiet", *extra]
    return subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _done(out: Path) -> int:
    try:
        meta = torch.load(out / CHECKPOINT, map_location="cpu", weights_only=True)["meta"]
        return json.loads(meta)["episodes_done"]
    except Exception:  # not written yet, or being renamed into place
        return 0


@pytest.mark.e2e
def test_kill_and_resume_is_identical(tmp_path):
    mission = api.load_mission("paper-cond2")
    EvaderTrainer(mission, tmp_path / "ref", "intercept", InterceptPolicy(mission), episodes=EPISODES).run()
    out = tmp_path / "killed"
    kill_and_resume(lambda *extra: _train(out, *extra), lambda: _done(out), 2048, EPISODES)
    assert metrics_rows(out) == metrics_rows(tmp_path / "ref")
    ref = torch.load(tmp_path / "ref" / CHECKPOINT, weights_only=True)["tensors"]["nets"]
    got = torch.load(out / CHECKPOINT, weights_only=True)["tensors"]["nets"]
    assert all(torch.equal(ref[k], got[k]) for k in ref)


@pytest.mark.e2e
def test_ctrl_c_exits_130_with_the_command_that_resumes(tmp_path):
    out = tmp_path / "stopped"
    proc = _train(out)
    wait_until(lambda: _done(out), 1024, proc)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "resume with: aerosurv train paper-cond2 --side ufv" in err, err
    assert 0 < _done(out) < EPISODES
