"""Checkpoints: exact round trip in both forms, and clear rejection of corrupt or foreign files."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.learn import checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.policy import load_policy
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.learn.trainer import Trainer

FINE = ("learner.centres_per_input=6",)  # 6^7 units: the update log stays smaller than the table


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    mission = mission_mod.load("smoke", FINE)
    run = tmp_path_factory.mktemp("ckpt") / "run"
    trainer = Trainer(mission, run)
    trainer.run()
    return mission, run, trainer


def _states(mission, count=400):
    grid = RbfGrid.from_mission(mission)
    return np.random.default_rng(5).random((count, mission.searchers.count, grid.inputs))


def test_round_trip_gives_identical_weights_and_actions(trained, tmp_path):
    mission, run, trainer = trained
    assert checkpoint.read_meta(run)["weights"] == "log"
    tables, meta = checkpoint.load(run, trainer.grid, mission)
    assert meta["episodes_done"] == 300
    assert np.array_equal(tables.w, trainer.tables.w) and np.array_equal(tables.e_cnt, trainer.tables.e_cnt)
    assert np.array_equal(trainer.tables.e_cells, np.flatnonzero(trainer.tables.e_cnt))  # kept incrementally
    # the other form: non-zero rows
    tables.log = None
    checkpoint.save(tmp_path / "rows.npz", trainer.grid, tables, {"mission_hash": meta["mission_hash"]})
    assert checkpoint.read_meta(tmp_path / "rows.npz")["weights"] == "rows"
    again, _ = checkpoint.load(tmp_path / "rows.npz", trainer.grid, mission)
    assert np.array_equal(again.w, trainer.tables.w) and np.array_equal(again.e_sum, trainer.tables.e_sum)
    states = _states(mission)
    for greedy in (False, True):
        live = trainer.policy(greedy=greedy)
        loaded = load_policy(run, mission, greedy=greedy)
        u = np.random.default_rng(1).random(states.shape[:2])
        a = loaded.act(states, u)
        assert a.shape == (400, 3) and a.dtype == np.int64
        assert np.array_equal(a, live.act(states, u))
    assert np.abs(loaded.weights(states)).max() > 0


def _broken(run, tmp_path, damage):
    path = tmp_path / "bad.npz"
    shutil.copy(run / checkpoint.FILENAME, path)
    data = bytearray(path.read_bytes())
    path.write_bytes(damage(data))
    return path


@pytest.mark.parametrize("damage", [
    lambda d: bytes(d[: len(d) // 2]),  # truncated
    lambda d: bytes(d[:2000] + bytes(b ^ 0xFF for b in d[2000:2100]) + d[2100:]),  # flipped bytes
    lambda d: b"not a checkpoint at all",
    lambda d: b"",
])
def test_corrupt_checkpoint_is_rejected(trained, tmp_path, damage):
    mission, run, trainer = trained
    with pytest.raises(CheckpointError):
        checkpoint.load(_broken(run, tmp_path, damage), trainer.grid, mission)


def test_mismatched_checkpoint_is_rejected(trained, tmp_path):
    mission, run, trainer = trained
    other = mission_mod.load("smoke", (*FINE, "ufv.b1=30"))
    with pytest.raises(CheckpointError, match="another mission"):
        load_policy(run, other)
    load_policy(run, other, strict=False)  # asked for: same grid, other world
    with pytest.raises(CheckpointError, match="grid"):
        load_policy(run, mission_mod.load("smoke", ("learner.centres_per_input=5",)))
    with pytest.raises(CheckpointError, match="no checkpoint"):
        load_policy(tmp_path, mission)


def test_other_format_version_is_rejected(trained, tmp_path):
    mission, run, trainer = trained
    tables, meta = checkpoint.load(run, trainer.grid, mission)
    path = tmp_path / "v.npz"
    checkpoint.save(path, trainer.grid, tables, {"mission_hash": meta["mission_hash"]})
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    record = json.loads(bytes(arrays["meta"]).decode())
    record["version"] = 99
    arrays["meta"] = np.frombuffer(json.dumps(record).encode(), np.uint8)
    np.savez(path, **arrays)
    with pytest.raises(CheckpointError, match="version 99"):
        checkpoint.load(path, trainer.grid, mission)


@pytest.mark.parametrize("damage", ["delete", "corrupt"])
def test_missing_or_corrupt_log_segment_is_rejected(trained, tmp_path, damage):
    mission, run, trainer = trained
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    segment = sorted((copy / "checkpoint-log").glob("*.npz"))[-1]
    if damage == "delete":
        segment.unlink()
    else:
        data = bytearray(segment.read_bytes())
        data[len(data) // 2] ^= 0xFF
        segment.write_bytes(bytes(data))
    expected = "missing" if damage == "delete" else "segment|checksum|damaged"
    with pytest.raises(CheckpointError, match=expected):
        checkpoint.load(copy, trainer.grid, mission)
