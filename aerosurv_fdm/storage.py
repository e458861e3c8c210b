"""Files that must never be seen half-written, and the fingerprint of a mission.

Why one module: checkpoints, metrics tables and sweep records are all read back by a later run (a
resume, a rerun of a sweep), so each is written to a temporary name, fsynced and renamed (a crash
leaves the old file or the new, never a torn one), and each says which mission it belongs to by the
same hash of the mission's sections.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO

from aerosurv_fdm.mission import HASH_QUIET, Mission


def atomic_write(path: Path, write: Callable[[IO[bytes]], object]) -> None:
    """Call `write(fh)` on a temporary file beside `path`, fsync it, then rename it onto `path`."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        write(fh)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """`data` into `path`, atomically."""
    atomic_write(path, lambda fh: fh.write(data))


def atomic_write_text(path: Path, text: str) -> None:
    """`text` (UTF-8, newlines as given) into `path`, atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def mission_hash(mission: Mission, sections: Iterable[str] | None = None) -> str:
    """SHA-256 of the mission's `sections` (all of them when None) as sorted-key JSON.

    A checkpoint stores the hash of the sections that define what it learnt, so a change of those
    sections (and only those) makes a resume refuse it; the layout is pinned by tests, because
    checkpoints written by earlier versions carry it. A field added later is left out while at its
    `mission.HASH_QUIET` value, so the hash of every mission that does not use it stays what it was.
    """
    data = mission.to_dict()
    for dotted, quiet in HASH_QUIET.items():
        section, _, name = dotted.partition(".")
        if data[section].get(name) == quiet:
            del data[section][name]
    chosen = data if sections is None else {k: data[k] for k in sections}
    return hashlib.sha256(json.dumps(chosen, sort_keys=True).encode()).hexdigest()
