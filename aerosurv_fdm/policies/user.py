"""Policies users write themselves: `--policy package.module:Name` or an installed entry point.

Why: a rule or a learner from outside the project must play on the same episodes, in every command,
exactly as the built-ins do. `Name` (dotted for a nested attribute) is a class or a factory called
with the mission, like the built-ins; what it returns needs an `act(states, uniforms)` method and may
have `reset(starting)` (`policies.start_episodes`). Installed packages may publish their policies
under the entry-point group `aerosurv_fdm.policies`; `--policy NAME` then finds them by name.
"""

from __future__ import annotations

import importlib
import sys
from importlib.metadata import entry_points
from pathlib import Path
from typing import TYPE_CHECKING

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.policies import Policy

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

GROUP = "aerosurv_fdm.policies"


def is_spec(spec: str) -> bool:
    """`module:Name`: a module path, one colon, a name (a Windows drive letter is not one)."""
    module, colon, name = spec.partition(":")
    return bool(colon) and len(module) > 1 and bool(name) and all(p.isidentifier() for p in module.split(".")) \
        and all(p.isidentifier() for p in name.split("."))


def installed() -> dict[str, str]:
    """Entry-point name -> `module:Name` of every installed package's policies."""
    return {ep.name: ep.value for ep in entry_points(group=GROUP)}


def load_user_policy(spec: str, mission: Mission) -> Policy:
    """The policy `module:Name` builds for `mission`; an AerosurvError that says what is wrong otherwise."""
    module_name, _, name = spec.partition(":")
    module = _import(spec, module_name)
    factory: object = module
    for part in name.split("."):
        if not hasattr(factory, part):
            raise AerosurvError(f"--policy {spec!r}: module {module_name!r} has no {name!r}")
        factory = getattr(factory, part)
    if not callable(factory):
        raise AerosurvError(f"--policy {spec!r}: {name!r} is not a class or factory (it is a {type(factory).__name__})")
    try:
        policy = factory(mission)
    except Exception as exc:  # a user's constructor: whatever it raises is their message
        raise AerosurvError(f"--policy {spec!r}: {name}(mission) failed: {type(exc).__name__}: {exc}") from None
    if not callable(getattr(policy, "act", None)):
        raise AerosurvError(f"--policy {spec!r}: {name}(mission) gave a {type(policy).__name__}, not a policy "
                            "(it has no act(states, uniforms) method)")
    return policy


def _import(spec: str, module_name: str) -> object:
    """The module, looked up as Python does and, failing that, in the current folder (a script beside the user:
    an installed `aerosurv` command does not look there by itself)."""
    try:
        try:
            return importlib.import_module(module_name)
        except ModuleNotFoundError:
            cwd = str(Path.cwd())
            if cwd in sys.path:
                raise
            sys.path.append(cwd)
            return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and (module_name == exc.name or module_name.startswith(exc.name + ".")):
            raise AerosurvError(f"--policy {spec!r}: no module named {exc.name!r}") from None
        raise AerosurvError(f"--policy {spec!r}: importing {module_name!r} failed: {exc}") from None
    except Exception as exc:  # the user's module itself fails to import
        raise AerosurvError(f"--policy {spec!r}: importing {module_name!r} failed: {type(exc).__name__}: {exc}") \
            from None
