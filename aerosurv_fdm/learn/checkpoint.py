"""Compact, validated, atomically written checkpoints of the learner.

Why: the dense tables are 290 MB for K = 10^7, but W is known exactly from either the rows ever
touched (with a bitmask) or the log of every update (replayed on load), whichever is smaller, and E
only from the cells visited. One .npz (no pickles) holds those arrays and a JSON metadata record with a
format version, the grid, a hash of the mission sections that define what was learnt and a SHA-256
of every array, so a truncated, corrupt or foreign file raises CheckpointError, never garbage weights.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.psev import Tables, replay
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.mission import Mission

FORMAT = "aerosurv-rbf-psev"
VERSION = 1
FILENAME = "checkpoint.npz"
# sections that decide what a weight means; training (episodes, curriculum) and name/seed may differ
LEARNT_SECTIONS = ("dt_h", "area", "searchers", "actions", "ufv", "detection", "failures", "reward",
                   "state", "learner")


class CheckpointError(AerosurvError):
    """A checkpoint that cannot be used, with the reason."""


def mission_hash(mission: Mission) -> str:
    """SHA-256 of the mission sections that define the learnt weights."""
    data = mission.to_dict()
    text = json.dumps({k: data[k] for k in LEARNT_SECTIONS}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _digest(array: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(array).view(np.uint8)).hexdigest()


def save(path: Path, grid: RbfGrid, tables: Tables, meta: dict[str, Any]) -> int:
    """Write the checkpoint atomically (temporary file, fsync, os.replace); return its size in bytes.

    W is stored in the smaller of two exact forms: the update log (replayed on load) or the touched rows.
    """
    seen = tables.e_cnt > 0
    arrays = {"e_mask": np.packbits(seen), "e_sum": tables.e_sum[seen], "e_cnt": tables.e_cnt[seen]}
    if tables.log is not None and tables.log.nbytes < tables.rows_nbytes:
        form = "log"
        arrays["log_s"], arrays["log_a"], arrays["log_step"] = tables.log.arrays()
    else:
        form = "rows"
        arrays["w_mask"], arrays["w_rows"] = np.packbits(tables.touched), tables.w[tables.touched]
    record = {"format": FORMAT, "version": VERSION, "grid": asdict(grid), "weights": form,
              "sha256": {k: _digest(v) for k, v in arrays.items()}, **meta}
    arrays["meta"] = np.frombuffer(json.dumps(record).encode(), np.uint8)
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path.stat().st_size


def read_meta(path: Path) -> dict[str, Any]:
    """The metadata record alone (cheap), validated as far as it goes."""
    return _open(Path(path))[1]


def _open(path: Path) -> tuple[Any, dict[str, Any]]:
    if path.is_dir():
        path = path / FILENAME
    if not path.is_file():
        raise CheckpointError(f"{path}: no checkpoint file")
    try:
        data = np.load(path, allow_pickle=False)
        record = json.loads(bytes(data["meta"]).decode())
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{path}: not a readable checkpoint ({exc})") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not an {FORMAT} checkpoint")
    if record.get("version") != VERSION:
        raise CheckpointError(f"{path}: format version {record.get('version')}, this program reads {VERSION}")
    return data, record


def load(path: Path, grid: RbfGrid, mission: Mission | None) -> tuple[Tables, dict[str, Any]]:
    """Tables and metadata of a checkpoint for `grid`; `mission` (if given) must be the one it learnt."""
    path = Path(path)
    data, record = _open(path)
    where = path / FILENAME if path.is_dir() else path
    if record.get("grid") != asdict(grid):
        raise CheckpointError(
            f"{where}: trained on grid {record.get('grid')}, the mission needs {asdict(grid)}"
        )
    if mission is not None and record.get("mission_hash") != mission_hash(mission):
        raise CheckpointError(f"{where}: trained on another mission (physics, state or learner differ)")
    try:
        arrays = {k: data[k] for k in record["sha256"]}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise CheckpointError(f"{where}: damaged ({exc})") from None
    for name, digest in record["sha256"].items():
        if _digest(arrays[name]) != digest:
            raise CheckpointError(f"{where}: array '{name}' fails its checksum (corrupt file)")
    tables = Tables.zeros(grid)
    try:
        seen = np.unpackbits(arrays["e_mask"], count=grid.units).astype(bool)
        tables.e_sum[seen] = arrays["e_sum"]
        tables.e_cnt[seen] = arrays["e_cnt"]
        if record.get("weights") == "log":
            log_s, log_a, log_step = arrays["log_s"], arrays["log_a"], arrays["log_step"]
            if log_s.ndim != 2 or log_s.shape[1] != grid.inputs or not len(log_s) == len(log_a) == len(
                log_step
            ):
                raise ValueError("update log arrays of inconsistent shapes")
            if len(log_a) and (log_a.min() < 0 or log_a.max() >= grid.n_actions):
                raise ValueError("update log names an action the grid does not have")
            replay(tables.w, tables.touched, log_s, log_a, log_step, grid.centres, grid.r_cut, grid.sigma,
                   *grid.scratch(), np.empty(grid.box, np.int64), np.empty(grid.box))
            tables.log.append(log_s, log_a, log_step)
        else:
            tables.touched[:] = np.unpackbits(arrays["w_mask"], count=grid.units).astype(bool)
            tables.w[tables.touched] = arrays["w_rows"]
            tables.log = None
    except (ValueError, IndexError, KeyError) as exc:
        raise CheckpointError(f"{where}: arrays do not fit the grid ({exc})") from None
    return tables, record
