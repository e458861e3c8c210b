"""Compact, validated, atomically written checkpoints of the learner.

Why: the dense tables are 290 MB for K = 10^7, but an episode only touches rows near the states it
visited, so a checkpoint stores bitmasks of the touched weight rows and visited E cells plus those rows
only. One .npz (no pickles) holds the arrays and a JSON metadata record with a format version, the
grid, a hash of the mission sections that define what was learnt, and a SHA-256 of every array, so a
truncated, corrupt or foreign file raises CheckpointError instead of loading garbage weights.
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
from aerosurv_fdm.learn.psev import Tables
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
    """Write the checkpoint atomically (temporary file, fsync, os.replace); return its size in bytes."""
    seen = tables.e_cnt > 0
    arrays = {
        "w_mask": np.packbits(tables.touched),
        "w_rows": tables.w[tables.touched],
        "e_mask": np.packbits(seen),
        "e_sum": tables.e_sum[seen],
        "e_cnt": tables.e_cnt[seen],
    }
    record = {"format": FORMAT, "version": VERSION, "grid": asdict(grid),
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
    k = grid.units
    tables = Tables.zeros(grid)
    try:
        tables.touched[:] = np.unpackbits(arrays["w_mask"], count=k).astype(bool)
        seen = np.unpackbits(arrays["e_mask"], count=k).astype(bool)
        tables.w[tables.touched] = arrays["w_rows"]
        tables.e_sum[seen] = arrays["e_sum"]
        tables.e_cnt[seen] = arrays["e_cnt"]
    except (ValueError, IndexError) as exc:
        raise CheckpointError(f"{where}: arrays do not fit the grid ({exc})") from None
    return tables, record
