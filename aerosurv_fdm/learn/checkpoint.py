"""Compact, validated, atomically written checkpoints of the learner.

Why: the dense tables are 280 MB for K = 10^7, but W is known exactly from the log of every update
(replayed on load) while that is smaller than the table, and after that from its non-zero rows (with a
bitmask); E only from the cells visited. The log is append-only, so it lives in segment files beside the
checkpoint (`checkpoint-log/`), each written once: a block's checkpoint then writes only that block's
updates instead of the whole history. Every file is an .npz (no pickles) written to a temporary name,
fsynced and renamed; the checkpoint's JSON record holds a format version, the grid, a hash of the
mission sections that define what was learnt and a SHA-256 of every array (its own and its segments'),
so a truncated, corrupt, incomplete or foreign checkpoint raises CheckpointError, never garbage weights.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import zipfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.psev import Tables, replay
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.learn.registry import PSEV_CHECKPOINT as FILENAME
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.storage import atomic_write
from aerosurv_fdm.storage import mission_hash as _sections_hash

FORMAT = "aerosurv-rbf-psev"
VERSION = 2  # 1 (E as a K-bit mask of visited cells) is no longer read: such a run is refused, to retrain
# sections that decide what a weight means; training (episodes, curriculum) and name/seed may differ
LEARNT_SECTIONS = ("dt_h", "area", "searchers", "actions", "ufv", "detection", "failures", "reward",
                   "state", "learner")
_READ_ERRORS = (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, UnicodeDecodeError)


class CheckpointError(AerosurvError):
    """A checkpoint that cannot be used, with the reason."""


def mission_hash(mission: Mission) -> str:
    """SHA-256 of the mission sections that define the learnt weights."""
    return _sections_hash(mission, LEARNT_SECTIONS)


def _digest(array: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(array).view(np.uint8)).hexdigest()


def _file(path: Path) -> Path:
    path = Path(path)
    return path / FILENAME if path.is_dir() else path


def _log_dir(path: Path) -> Path:
    return path.with_name(f"{path.stem}-log")


def _write(path: Path, arrays: dict[str, np.ndarray]) -> None:
    atomic_write(path, lambda fh: np.savez(fh, **arrays))


def size(path: Path) -> int:
    """Bytes of a checkpoint with its log segments."""
    path = _file(path)
    segments = _log_dir(path)
    return path.stat().st_size + sum(f.stat().st_size for f in segments.glob("*.npz") if segments.is_dir())


def _save_log(path: Path, tables: Tables) -> list[dict]:
    """Write the log's parts not yet in this checkpoint's segments as one new segment; list them all."""
    log = tables.log
    done, entries = log.saved.get(str(path), (0, []))
    if done < len(log.parts):
        s, a, step = log.arrays(done)
        folder = _log_dir(path)
        folder.mkdir(exist_ok=True)
        name = f"{len(entries):05d}.npz"
        arrays = {"log_s": s, "log_a": a, "log_step": step}
        _write(folder / name, arrays)
        digests = {k: _digest(v) for k, v in arrays.items()}
        entries = [*entries, {"file": name, "records": len(a), "sha256": digests}]
        log.saved[str(path)] = (len(log.parts), entries)
    return entries


def save(path: Path, grid: RbfGrid, tables: Tables, meta: dict[str, Any]) -> int:
    """Write the checkpoint (and a new log segment) atomically; return the checkpoint's total bytes."""
    path = Path(path)
    cells = tables.e_cells
    arrays = {"e_idx": cells, "e_sum": tables.e_sum[cells], "e_cnt": tables.e_cnt[cells]}
    record: dict[str, Any] = {"format": FORMAT, "version": VERSION, "grid": asdict(grid)}
    if tables.log is not None:
        record["weights"], record["log_segments"] = "log", _save_log(path, tables)
    else:
        record["weights"] = "rows"
        nonzero = tables.w.any(axis=1)  # a zero row is what loading leaves anyway: exact
        arrays["w_mask"], arrays["w_rows"] = np.packbits(nonzero), tables.w[nonzero]
    record["sha256"] = {k: _digest(v) for k, v in arrays.items()}
    arrays["meta"] = np.frombuffer(json.dumps({**record, **meta}).encode(), np.uint8)
    _write(path, arrays)
    if record["weights"] == "rows" and _log_dir(path).is_dir():
        shutil.rmtree(_log_dir(path))  # segments of an earlier log form, no longer referenced
    return size(path)


def _open(path: Path) -> tuple[Any, dict[str, Any]]:
    """The open archive and its metadata record; any file that is not one of ours is "not a checkpoint"."""
    if not path.is_file():
        raise CheckpointError(f"{path}: no checkpoint file")
    not_ours = f"{path}: not a checkpoint (aerosurv train writes {FILENAME} into its run folder)"
    if not zipfile.is_zipfile(path):
        raise CheckpointError(not_ours)
    try:
        data = np.load(path, allow_pickle=False)
        if "meta" not in data.files:
            raise CheckpointError(not_ours)
        record = json.loads(bytes(data["meta"]).decode())
    except _READ_ERRORS:
        raise CheckpointError(f"{path}: a damaged or foreign archive, not a readable checkpoint") from None
    if not isinstance(record, dict) or record.get("format") != FORMAT:
        raise CheckpointError(not_ours)
    if record.get("version") != VERSION:
        raise CheckpointError(f"{path}: format version {record.get('version')}, this program reads only "
                              f"version {VERSION}; train the run again")
    return data, record


def read_meta(path: Path) -> dict[str, Any]:
    """The metadata record alone (cheap), validated as far as it goes."""
    return _open(_file(path))[1]


def _arrays(path: Path, data: Any, digests: dict[str, str]) -> dict[str, np.ndarray]:
    """The listed arrays of an open .npz, each checked against its SHA-256."""
    try:
        arrays = {k: data[k] for k in digests}
    except _READ_ERRORS as exc:
        raise CheckpointError(f"{path}: damaged ({exc})") from None
    for name, digest in digests.items():
        if _digest(arrays[name]) != digest:
            raise CheckpointError(f"{path}: array '{name}' fails its checksum (corrupt file)")
    return arrays


def _load_log(path: Path, grid: RbfGrid, tables: Tables, entries: list[dict]) -> None:
    shape, scratch, idx, phi = grid.shape(), grid.scratch(), np.empty(grid.box, np.int64), np.empty(grid.box)
    for entry in entries:
        seg = _log_dir(path) / entry["file"]
        if not seg.is_file():
            raise CheckpointError(f"{seg}: log segment of {path.name} is missing (copy the whole run folder)")
        try:
            data = np.load(seg, allow_pickle=False)
        except _READ_ERRORS as exc:
            raise CheckpointError(f"{seg}: not a readable log segment ({exc})") from None
        a = _arrays(seg, data, entry["sha256"])
        s, act, step = a["log_s"], a["log_a"], a["log_step"]
        if s.ndim != 2 or s.shape[1] != grid.inputs or not len(s) == len(act) == len(step) == entry[
            "records"
        ]:
            raise CheckpointError(f"{seg}: update log arrays of inconsistent shapes")
        if len(act) and (act.min() < 0 or act.max() >= grid.n_actions):
            raise CheckpointError(f"{seg}: update log names an action the grid does not have")
        replay(tables.w, s, act, step, shape, scratch, idx, phi)
        tables.log.append(s, act, step)
    tables.log.saved[str(path)] = (len(tables.log.parts), list(entries))


def load(path: Path, grid: RbfGrid, mission: Mission | None) -> tuple[Tables, dict[str, Any]]:
    """Tables and metadata of a checkpoint for `grid`; `mission` (if given) must be the one it learnt."""
    path = _file(path)
    data, record = _open(path)
    if record.get("grid") != asdict(grid):
        raise CheckpointError(f"{path}: trained on grid {record.get('grid')}, mission needs {asdict(grid)}")
    if mission is not None and record.get("mission_hash") != mission_hash(mission):
        raise CheckpointError(f"{path}: trained on another mission (physics, state or learner differ)")
    arrays = _arrays(path, data, record.get("sha256", {}))
    tables = Tables.zeros(grid)
    try:
        cells = arrays["e_idx"]
        if cells.dtype != np.int64 or np.any(np.diff(cells) <= 0) or (len(cells) and cells[0] < 0):
            raise ValueError("E cell indices not sorted, unique and non-negative")
        tables.e_sum[cells] = arrays["e_sum"]
        tables.e_cnt[cells] = arrays["e_cnt"]
        tables.e_cells = cells
        if record.get("weights") == "log":
            _load_log(path, grid, tables, record["log_segments"])
        else:
            tables.w[np.unpackbits(arrays["w_mask"], count=grid.units).astype(bool)] = arrays["w_rows"]
            tables.log = None
    except (ValueError, IndexError, KeyError, TypeError) as exc:
        raise CheckpointError(f"{path}: arrays do not fit the grid ({exc})") from None
    return tables, record
