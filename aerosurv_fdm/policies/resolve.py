"""Turning a --policy argument into a policy: a baseline name, or a trained run folder / checkpoint."""

from __future__ import annotations

from pathlib import Path

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.baselines import BASELINES


def make_policy(spec: str, mission, greedy: bool = False) -> Policy:  # noqa: ANN001 - Mission
    """`random`, `pursuit`, `intercept`, or the path of a training run or checkpoint."""
    if spec in BASELINES:
        return BASELINES[spec](mission)
    if not Path(spec).exists():
        raise AerosurvError(
            f"--policy {spec!r}: not a baseline ({', '.join(BASELINES)}) and no such run folder or checkpoint"
        )
    from aerosurv_fdm.learn.policy import load_policy

    return load_policy(Path(spec), mission, greedy=greedy)
