"""The error family the CLI reports as a one-line message instead of a traceback."""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from types import ModuleType
from typing import NoReturn

# The optional packages by import name, and the extra of pyproject.toml that installs each.
EXTRAS = {"jsbsim": "flight", "torch": "mappo", "ray": "cluster", "pettingzoo": "env", "gymnasium": "env"}


class AerosurvError(Exception):
    """Something the user can fix (a mission, a checkpoint, a flight, a link); the message says what."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a command whose work so far is saved; `resume` is the command line that continues it."""

    def __init__(self, resume: str) -> None:
        super().__init__(resume)
        self.resume = resume


class MissingExtra(AerosurvError, ModuleNotFoundError):
    """An optional package is not installed: the message names the extra that installs it.

    Also a ModuleNotFoundError, so code that tries an import and falls back still catches it.
    """

    def __init__(self, package: str, needed_for: str = "") -> None:
        what = f"{needed_for} needs {package}" if needed_for else f"{package} is needed"
        super().__init__(f"{what}, which is not installed here: pip install 'aerosurv_fdm[{EXTRAS[package]}]'")
        self.name = package


def missing_extra(exc: BaseException) -> MissingExtra | None:
    """What a failed import of an optional package means for the user, or None for any other error."""
    if isinstance(exc, MissingExtra):
        return exc
    package = (getattr(exc, "name", None) or "").partition(".")[0]
    if isinstance(exc, ModuleNotFoundError) and package in EXTRAS:
        return MissingExtra(package)
    return None


def require(module: str, needed_for: str = "") -> ModuleType:
    """Import an optional package (or one of its modules), or raise MissingExtra naming its extra."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if missing_extra(exc) is None:  # the package is there but something it imports is not: a real bug
            raise
        raise MissingExtra(module.partition(".")[0], needed_for) from None


def user_error(exc: BaseException) -> str | None:
    """The one line for a mistake the user can fix, or None for anything else (a bug: let it raise).

    An AerosurvError says what; a missing optional package names its extra; an OSError with a file name
    is a path that cannot be read or written.
    """
    if isinstance(exc, AerosurvError):
        return str(exc)
    if (missing := missing_extra(exc)) is not None:
        return str(missing)
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror}"
    return None


def run_tool(name: str, main: Callable[[], int | None]) -> NoReturn:
    """Run a tools/ script's main as the CLI runs a command: a user's mistake is one line and exit code 2."""
    try:
        code = main()
    except (AerosurvError, OSError, ImportError) as exc:
        line = user_error(exc)
        if line is None:
            raise
        print(f"{name}: error: {line}", file=sys.stderr)
        sys.exit(2)
    sys.exit(code or 0)
