"""The error family the CLI reports as a one-line message instead of a traceback."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import NoReturn


class AerosurvError(Exception):
    """Something the user can fix (a mission, a checkpoint, a flight, a link); the message says what."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a command whose work so far is saved; `resume` is the command line that continues it."""

    def __init__(self, resume: str) -> None:
        super().__init__(resume)
        self.resume = resume


def user_error(exc: BaseException) -> str | None:
    """The one line for a mistake the user can fix, or None for anything else (a bug: let it raise).

    An AerosurvError says what; an OSError with a file name is a path that cannot be read or written.
    """
    if isinstance(exc, AerosurvError):
        return str(exc)
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror}"
    return None


def run_tool(name: str, main: Callable[[], int | None]) -> NoReturn:
    """Run a tools/ script's main as the CLI runs a command: a user's mistake is one line and exit code 2."""
    try:
        code = main()
    except (AerosurvError, OSError) as exc:
        line = user_error(exc)
        if line is None:
            raise
        print(f"{name}: error: {line}", file=sys.stderr)
        sys.exit(2)
    sys.exit(code or 0)
