"""The error family the CLI reports as a one-line message instead of a traceback."""


class AerosurvError(Exception):
    """Something the user can fix (a mission, a checkpoint, a flight, a link); the message says what."""
