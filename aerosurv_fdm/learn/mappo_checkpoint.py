"""MAPPO checkpoints: torch state_dicts in one atomically written file, loaded without unpickling code.

Why: a run folder may come from anyone, so it is read with `torch.load(weights_only=True)` (tensors,
numbers, strings, lists and dicts only) and checked before use: the format name and version, a
SHA-256 over every tensor (a flipped byte is rejected, not flown), and what the network's inputs
mean (the state condition, the distance scale, the observation and the action set: the `interface`; a
checkpoint from before `state.observation` read the paper's). The team size is not part of the
interface, since the teammate encoder takes any number of teammates. The mission
hash (every section that defines what was learnt) is checked on resume only: evaluating a policy
under other physics (another detection rule, UFV law or team size) is a legitimate experiment.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import torch

from aerosurv_fdm.learn.checkpoint import LEARNT_SECTIONS, CheckpointError
from aerosurv_fdm.learn.mappo_config import CHECKPOINT
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.storage import atomic_write
from aerosurv_fdm.storage import mission_hash as _sections_hash

FORMAT = "aerosurv-mappo"
VERSION = 1
FILENAME = CHECKPOINT
SECTIONS = tuple(s for s in LEARNT_SECTIONS if s != "learner") + ("mappo",)


def mission_hash(mission: Mission) -> str:
    """SHA-256 of the mission sections a MAPPO run learns from."""
    return _sections_hash(mission, SECTIONS)


def interface(mission: Mission) -> dict[str, Any]:
    """What the actor's inputs and outputs mean: it may act in any mission with the same interface."""
    return {"condition": mission.state.condition, "distance_scale_km": mission.state.distance_scale_km,
            "deltas_deg": list(mission.actions.deltas_deg), "observation": mission.state.observation}


def observation(meta: dict[str, Any]) -> str:
    """The observation a checkpoint's actor reads: 'paper' for those written before `state.observation`."""
    have = meta.get("interface")
    return have.get("observation", "paper") if isinstance(have, dict) else "paper"


def file_of(path: Path) -> Path:
    """The checkpoint file of a run folder (or the file itself)."""
    path = Path(path)
    return path / FILENAME if path.is_dir() else path


def _digest(tree: Any, h: Any = None) -> str:
    """SHA-256 over every tensor of a nested dict/list, in a fixed order (names, dtypes, shapes, bytes)."""
    top = h is None
    h = hashlib.sha256() if top else h
    if isinstance(tree, dict):
        for key in sorted(tree, key=str):
            h.update(str(key).encode())
            _digest(tree[key], h)
    elif isinstance(tree, (list, tuple)):
        for item in tree:
            _digest(item, h)
    elif isinstance(tree, torch.Tensor):
        t = tree.detach().cpu().contiguous()
        h.update(f"{t.dtype}{tuple(t.shape)}".encode())
        h.update(t.reshape(-1).view(torch.uint8).numpy().tobytes())
    else:
        h.update(repr(tree).encode())
    return h.hexdigest() if top else ""


def save(path: Path, tensors: dict[str, Any], meta: dict[str, Any]) -> None:
    """Write {tensors..., meta} to a temporary name, fsync, rename: a crash leaves the old file or the new."""
    record = {**meta, "format": FORMAT, "version": VERSION, "sha256": _digest(tensors)}
    atomic_write(path, lambda fh: torch.save({"tensors": tensors, "meta": json.dumps(record)}, fh))


def load(path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """(tensors, meta) of a checkpoint; CheckpointError for a missing, unreadable, foreign or corrupt one."""
    path = file_of(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: no MAPPO checkpoint file")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
        meta = json.loads(data["meta"])
        tensors = data["tensors"]
    except Exception as exc:  # torch raises many kinds for a damaged or foreign file; none may escape
        reason = str(exc).strip().splitlines()[0][:160] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(f"{path}: not a readable MAPPO checkpoint ({reason})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not an {FORMAT} checkpoint")
    if meta.get("version") != VERSION:
        raise CheckpointError(f"{path}: format version {meta.get('version')}, this program reads {VERSION}")
    if not isinstance(tensors, dict) or _digest(tensors) != meta.get("sha256"):
        raise CheckpointError(f"{path}: tensors fail their checksum (corrupt file)")
    return tensors, meta


def check_interface(path: Path, meta: dict[str, Any], mission: Mission) -> None:
    """Refuse a policy whose inputs or actions would mean something else in `mission`."""
    have, want = meta.get("interface"), interface(mission)
    if isinstance(have, dict):
        have = {**have, "observation": observation(meta)}
    if have != want:
        diff = ", ".join(f"{k} {have.get(k) if isinstance(have, dict) else None} vs {v}"
                         for k, v in want.items() if not isinstance(have, dict) or have.get(k) != v)
        raise CheckpointError(f"{file_of(path)}: trained for other states or actions ({diff}; trained vs mission)")
