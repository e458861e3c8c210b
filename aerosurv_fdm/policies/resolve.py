"""Turning a --policy argument into a policy: a baseline name, or a trained run folder / checkpoint."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.mappo_config import is_mappo
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.baselines import BASELINES

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def make_policy(spec: str, mission: Mission, greedy: bool = False, strict: bool = True) -> Policy:
    """`random`, `pursuit`, `intercept`, or the path of a training run or checkpoint (PSw/EV or MAPPO).

    `strict`: a PSw/EV checkpoint must come from this very mission (its hash); a MAPPO one is always checked
    by its interface only (states and actions), so it plays under other rules and team sizes.
    """
    if spec in BASELINES:
        return BASELINES[spec](mission)
    if not Path(spec).exists():
        raise AerosurvError(
            f"--policy {spec!r}: not a baseline ({', '.join(BASELINES)}) and no such run folder or checkpoint"
        )
    if is_mappo(Path(spec)):
        from aerosurv_fdm.learn.mappo_policy import load_policy as load_mappo  # torch only when it is used

        return load_mappo(Path(spec), mission, greedy=greedy)
    from aerosurv_fdm.learn.policy import load_policy

    return load_policy(Path(spec), mission, greedy=greedy, strict=strict)
