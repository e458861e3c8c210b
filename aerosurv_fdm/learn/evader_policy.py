"""A trained evader (`aerosurv train --side ufv`) as an `evasion.world.Evader`, loaded from its run folder.

Why float64 and greedy: an episode must play out the same however it is batched (evaluation batches of
100 000, JSBSim one at a time), so the actor runs in float64 (a float32 product may round differently per
batch size and move an argmax on a near tie), and it flies its most likely heading: a best response to a
fixed team needs no mixing. Anything that is not an evader checkpoint is refused with one line.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import torch

from aerosurv_fdm.evasion import view
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.evader import CHECKPOINT, SIDE
from aerosurv_fdm.learn.evader_net import EvaderActor
from aerosurv_fdm.learn.mappo_config import CHECKPOINT as TEAM_CHECKPOINT
from aerosurv_fdm.learn.mappo_policy import load_actor
from aerosurv_fdm.world.base import Truth
from aerosurv_fdm.world.params import PhysicsParams


class EvaderPolicy:
    """Greedy headings of a trained evader actor."""

    def __init__(self, actor: EvaderActor, source: str = "") -> None:
        self.actor = copy.deepcopy(actor).to("cpu", torch.float64).eval()
        self.source = source

    def actions(self, truth: Truth, params: PhysicsParams) -> np.ndarray:
        """(B,) the chosen heading offsets' indices (`view.OFFSETS_DEG`)."""
        with torch.no_grad():
            logits = self.actor(torch.from_numpy(view.observe(truth, params)))
        return logits.argmax(dim=1).numpy().astype(np.int64)

    def headings(self, truth: Truth, params: PhysicsParams) -> np.ndarray:
        return view.headings(truth, self.actions(truth, params))


def checkpoint_file(path: Path) -> Path:
    """The evader checkpoint of a run folder (or the file itself); CheckpointError for a team's folder."""
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"--ufv-policy {path}: no such run folder or checkpoint")
    if path.is_dir():
        if (path / CHECKPOINT).is_file():
            return path / CHECKPOINT
        what = "a MAPPO team's" if (path / TEAM_CHECKPOINT).is_file() else "not an evader's"
        raise CheckpointError(f"--ufv-policy {path}: {what} run folder (train one with --side ufv)")
    return path


def load_evader(path: str | Path) -> EvaderPolicy:
    """The evader of a run folder or checkpoint file; CheckpointError (one line) for anything else."""
    file = checkpoint_file(Path(path))
    tensors, meta = mappo_checkpoint.load(file)
    if meta.get("side") != SIDE:
        raise CheckpointError(f"--ufv-policy {file}: a team's checkpoint, not an evader's (train one with --side ufv)")
    if meta.get("interface") != view.interface():
        raise CheckpointError(f"--ufv-policy {file}: an evader of another observation or action set "
                              f"({meta.get('interface')} vs {view.interface()})")
    actor = EvaderActor(int(meta["config"]["hidden"]), torch.Generator().manual_seed(0))
    return EvaderPolicy(load_actor(actor, tensors, f"--ufv-policy {file}"), str(path))
