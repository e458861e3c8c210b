"""Checkpoints: exact round trip in both forms, and clear rejection of corrupt or foreign files."""

from __future__ import annotations

import hashlib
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


@pytest.mark.parametrize("version", [1, 99])
def test_other_format_version_is_refused_in_one_line(trained, tmp_path, version):
    """Version 1 (E as a bitmask) is no longer read: refused with the reason, like any unknown version."""
    mission, run, trainer = trained
    tables, meta = checkpoint.load(run, trainer.grid, mission)
    path = tmp_path / "v.npz"
    checkpoint.save(path, trainer.grid, tables, {"mission_hash": meta["mission_hash"]})
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    record = json.loads(bytes(arrays["meta"]).decode())
    record["version"] = version
    arrays["meta"] = np.frombuffer(json.dumps(record).encode(), np.uint8)
    np.savez(path, **arrays)
    with pytest.raises(CheckpointError, match=f"format version {version}, this program reads only version 2") as e:
        checkpoint.load(path, trainer.grid, mission)
    assert "\n" not in str(e.value)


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


# The sections whose hash a PSw/EV checkpoint carries, as the code before the learner frame wrote them.
OLD_LEARNT = ("dt_h", "area", "searchers", "actions", "ufv", "detection", "failures", "reward", "state", "learner")


def _sha(array: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(array).view(np.uint8)).hexdigest()


def _write_old_layout(path, mission, tables, meta) -> None:
    """A format-2 checkpoint (weights as non-zero rows) laid out by hand with numpy, json and hashlib only:
    what a run folder written before the learner frame holds, independent of checkpoint.save."""
    data = mission.to_dict()
    del data["state"]["observation"]  # a field added later: earlier versions never wrote it
    digest = hashlib.sha256(json.dumps({k: data[k] for k in OLD_LEARNT}, sort_keys=True).encode()).hexdigest()
    cells = np.flatnonzero(tables.e_cnt).astype(np.int64)
    rows = tables.w.any(axis=1)
    arrays = {"e_idx": cells, "e_sum": tables.e_sum[cells], "e_cnt": tables.e_cnt[cells],
              "w_mask": np.packbits(rows), "w_rows": tables.w[rows]}
    grid = {"inputs": 7, "centres": mission.learner.centres_per_input, "sigma": mission.learner.sigma,
            "eps": mission.learner.eps, "n_actions": len(mission.actions.deltas_deg)}
    record = {"format": "aerosurv-rbf-psev", "version": 2, "grid": grid, "weights": "rows",
              "sha256": {k: _sha(v) for k, v in arrays.items()}, **meta, "mission_hash": digest}
    np.savez(path, **arrays, meta=np.frombuffer(json.dumps(record).encode(), np.uint8))


def test_a_run_checkpointed_in_the_old_layout_resumes_to_the_uninterrupted_result(trained, tmp_path):
    mission, run, trainer = trained  # 300 episodes without a stop

    def stop_at_200(done, total, success):
        if done == 200:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        Trainer(mission, tmp_path / "stopped", episodes=300, progress=stop_at_200).run()
    tables, meta = checkpoint.load(tmp_path / "stopped", trainer.grid, mission)
    kept = ("seed", "episodes_done", "episodes_planned", "stage", "eta", "rng_episodes", "rng_policy", "metrics")
    old = tmp_path / "old"
    old.mkdir()
    _write_old_layout(old / checkpoint.FILENAME, mission, tables, {k: meta[k] for k in kept})
    shutil.copy(tmp_path / "stopped" / "mission.yaml", old / "mission.yaml")

    resumed = Trainer(mission, old)
    summary = resumed.run(resume=True)
    assert summary.trained_now == 100 and summary.episodes == 300
    assert np.array_equal(resumed.tables.w, trainer.tables.w)
    assert np.array_equal(resumed.tables.e_sum, trainer.tables.e_sum)

    def without_wall(rows):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]

    assert without_wall(checkpoint.read_meta(old)["metrics"]) == without_wall(checkpoint.read_meta(run)["metrics"])
