"""The error family the CLI reports as a one-line message instead of a traceback."""


class AerosurvError(Exception):
    """Something the user can fix (a mission, a checkpoint, a flight, a link); the message says what."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C in a command whose work so far is saved; `resume` is the command line that continues it."""

    def __init__(self, resume: str) -> None:
        super().__init__(resume)
        self.resume = resume
