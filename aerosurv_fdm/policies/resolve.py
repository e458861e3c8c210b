"""Turning a --policy argument into a policy: a built-in name, a shipped `pretrained:NAME` team, a trained run
folder / checkpoint, a user's `module:Name`, or the name of an installed package's entry point."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.mappo_config import is_mappo
from aerosurv_fdm.policies import Policy
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.policies.pretrained import is_pretrained, team
from aerosurv_fdm.policies.user import installed, is_spec, load_user_policy

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def make_policy(spec: str, mission: Mission, greedy: bool = False, strict: bool = True) -> Policy:
    """`random`, `pursuit`, `intercept`, `encircle`, `pretrained:NAME` (policies.pretrained), the path of a
    training run or checkpoint (PSw/EV or MAPPO), `package.module:Name` (policies.user), or an entry point of
    the `aerosurv_fdm.policies` group.

    `strict`: a PSw/EV checkpoint must come from this very mission (its hash); a MAPPO one is always checked
    by its interface only (states and actions), so it plays under other rules and team sizes. A pretrained
    team's weights pass their card's checksum first, and it plays as its card was measured (its `greedy`).
    """
    if spec in BASELINES:
        return BASELINES[spec](mission)
    if is_pretrained(spec):
        shipped = team(spec)
        spec, greedy = str(shipped.verified()), greedy or bool(shipped.card["greedy"])
    if not Path(spec).exists():
        if is_spec(spec):
            return load_user_policy(spec, mission)
        plugins = installed()
        if spec in plugins:
            return load_user_policy(plugins[spec], mission)
        raise AerosurvError(
            f"--policy {spec!r}: not a baseline ({', '.join(BASELINES)}), pretrained:NAME (aerosurv policies), an "
            f"installed policy ({', '.join(plugins) or 'none installed'}), a package.module:Name, or a run folder "
            "or checkpoint"
        )
    if is_mappo(Path(spec)):
        from aerosurv_fdm.learn.mappo_policy import load_policy as load_mappo  # torch only when it is used

        return load_mappo(Path(spec), mission, greedy=greedy)
    from aerosurv_fdm.learn.policy import load_policy

    return load_policy(Path(spec), mission, greedy=greedy, strict=strict)
