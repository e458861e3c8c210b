"""MAPPO checkpoints: exact round trip, rejection of corrupt or foreign files, kill -9 and --resume."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from support.cli import metrics_rows as _metrics

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.mappo import MappoTrainer
from aerosurv_fdm.learn.mappo_policy import load_policy

ROOT = Path(__file__).resolve().parents[1]
TINY = ("mappo.envs=128", "mappo.hidden=32", "mappo.embed=8", "mappo.epochs=2", "mappo.minibatches=2")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    mission = mission_mod.load("paper-cond2", ("training.learner=mappo", *TINY))
    run = tmp_path_factory.mktemp("mappo") / "run"
    trainer = MappoTrainer(mission, run, episodes=256)
    trainer.run()
    return mission, run, trainer


def test_round_trip_gives_the_same_actions(trained):
    mission, run, trainer = trained
    states = np.random.default_rng(4).random((300, 3, 7))
    u = np.random.default_rng(5).random((300, 3))
    for greedy in (False, True):
        loaded = load_policy(run, mission, greedy=greedy)
        assert np.array_equal(loaded.act(states, u), trainer.policy(greedy=greedy).act(states, u))
    meta = mappo_checkpoint.load(run)[1]
    assert meta["episodes_done"] == 256 and meta["mission_hash"] == mappo_checkpoint.mission_hash(mission)


def _damaged(run: Path, tmp_path: Path, how: str) -> Path:
    data = bytearray((run / mappo_checkpoint.FILENAME).read_bytes())
    if how == "truncated":
        data = data[: len(data) // 2]
    elif how == "flipped":  # a byte inside the largest tensor's storage
        data[len(data) // 2] ^= 0x5A
    elif how == "foreign":
        data = bytearray(np.random.default_rng(0).bytes(4096))
    path = tmp_path / f"{how}.pt"
    path.write_bytes(bytes(data))
    return path


@pytest.mark.parametrize("how", ["truncated", "flipped", "foreign"])
def test_a_corrupt_or_foreign_checkpoint_is_a_clear_error(trained, tmp_path, how):
    mission, run, _ = trained
    path = _damaged(run, tmp_path, how)
    with pytest.raises(CheckpointError):
        load_policy(path, mission)


def test_the_cli_rejects_a_corrupt_checkpoint_in_one_line(trained, tmp_path, capsys):
    _, run, _ = trained
    path = _damaged(run, tmp_path, "flipped")
    assert main(["evaluate", "paper-cond2", "--policy", str(path), "--episodes", "5", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and "Traceback" not in err


def test_a_psev_file_named_pt_is_foreign(tmp_path):
    path = tmp_path / "psev.pt"
    np.savez(path.open("wb"), meta=np.zeros(3))
    with pytest.raises(CheckpointError, match="not a readable MAPPO checkpoint"):
        mappo_checkpoint.load(path)


def test_a_policy_for_other_states_or_actions_is_refused(trained):
    _, run, _ = trained
    for override in ("actions.deltas_deg=[-30,0,30]", "state.condition=1", "state.distance_scale_km=300"):
        with pytest.raises(CheckpointError, match="trained for other states or actions"):
            load_policy(run, mission_mod.load("paper-cond2", (override,)))
    assert load_policy(run, mission_mod.load("paper-cond2", ("searchers.count=5",))) is not None


def test_resume_refuses_another_mission(trained, tmp_path):
    mission, run, _ = trained
    other = mission_mod.load("paper-cond2", ("training.learner=mappo", *TINY, "ufv.speed_kmh=400"))
    with pytest.raises(AerosurvError, match="with other settings: ufv.speed_kmh differs"):
        MappoTrainer(other, run, episodes=512).run(resume=True)


# The sections whose hash a MAPPO checkpoint carries, as the code before the learner frame wrote them.
OLD_SECTIONS = ("dt_h", "area", "searchers", "actions", "ufv", "detection", "failures", "reward", "state", "mappo")


def test_a_checkpoint_in_the_old_layout_resumes_as_the_new_one_does(trained, tmp_path):
    """mappo.pt as written before the learner frame: {"tensors": state_dicts, "meta": JSON text}, its mission
    hash the SHA-256 of the learnt sections' sorted JSON; re-laid out here by hand, it resumes identically."""
    mission, run, _ = trained
    data = torch.load(run / mappo_checkpoint.FILENAME, map_location="cpu", weights_only=True)
    meta = json.loads(data["meta"])
    sections = mission.to_dict()
    del sections["state"]["observation"]  # a field added later: earlier versions never wrote it
    meta["mission_hash"] = hashlib.sha256(json.dumps({k: sections[k] for k in OLD_SECTIONS},
                                                     sort_keys=True).encode()).hexdigest()
    old = tmp_path / "old"
    old.mkdir()
    torch.save({"tensors": data["tensors"], "meta": json.dumps(meta)}, old / mappo_checkpoint.FILENAME)
    (old / "mission.yaml").write_bytes((run / "mission.yaml").read_bytes())
    new = tmp_path / "new"
    new.mkdir()
    for name in (mappo_checkpoint.FILENAME, "mission.yaml"):
        (new / name).write_bytes((run / name).read_bytes())
    summaries = [MappoTrainer(mission, folder, episodes=512).run(resume=True) for folder in (old, new)]
    assert summaries[0].trained_now == 256 and summaries[0].block_success == summaries[1].block_success
    assert _metrics(old) == _metrics(new)



def _done(out: Path) -> int:
    try:
        return mappo_checkpoint.load(out)[1]["episodes_done"]
    except CheckpointError:
        return 0


@pytest.mark.e2e
def test_kill_and_resume_gives_identical_metrics(tmp_path):
    episodes, sets = 128 * 14, [a for o in TINY for a in ("--set", o)]
    reference = MappoTrainer(mission_mod.load("paper-cond2", ("training.learner=mappo", *TINY)), tmp_path / "ref",
                             episodes=episodes)
    reference.run()
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "train", "paper-cond2", "--learner", "mappo", "--episodes",
           str(episodes), "--out", str(out), "--quiet", *sets]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while _done(out) < 128 * 3 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = _done(out)
    assert 0 < killed_at < episodes, f"killed at {killed_at}: the run was not interrupted mid-way"
    resumed = subprocess.run([*cmd, "--resume"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert _metrics(out) == _metrics(tmp_path / "ref")
    states = np.random.default_rng(1).random((50, 3, 7))
    again = load_policy(out, reference.mission)
    assert np.array_equal(again.probabilities(states), reference.policy().probabilities(states))


@pytest.mark.e2e
def test_ctrl_c_ends_training_resumably(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "train", "paper-cond2", "--learner", "mappo", "--episodes",
           "1000000", "--out", str(out), "--quiet", *[a for o in TINY for a in ("--set", o)]]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while _done(out) == 0 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "resume with: aerosurv train" in err and err.count("\n") == 1
    done = _done(out)
    assert 0 < done < 1_000_000 and done % 128 == 0
