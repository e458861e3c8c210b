"""What the fleet announces to its clients (the pilot, a replay, a person at a ground station), as records.

Why STATUSTEXT: every ground station shows it and every tlog keeps it, so the end of an episode is
readable by a person and by a program alike. Why one module: the fleet writes these texts, the pilot
and the replay read them back, and the wording is a wire format (tlogs written since the first
release must still replay), so it is written and parsed in this one place:

    decode("episode 3: SUCCESS after 17 steps")  -> EpisodeEnd(episode=3, outcome="SUCCESS", steps=17)
    decode("aerosurv: run complete")             -> RunComplete()
    decode("anything else")                      -> None
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_EPISODE_END = re.compile(r"episode (\d+): (\w+) after (\d+) steps")
_RUN_COMPLETE = "aerosurv: run complete"


@dataclass(frozen=True)
class EpisodeEnd:
    """Episode `episode` (0-based, the order flown) ended with `outcome` (an `Outcome` name) after `steps` steps."""

    episode: int
    outcome: str
    steps: int


@dataclass(frozen=True)
class RunComplete:
    """The last episode has been flown: a client may stop (sent by the sentinel, three times)."""


Announcement = EpisodeEnd | RunComplete


def encode(record: Announcement) -> str:
    """The STATUSTEXT text of an announcement."""
    if isinstance(record, EpisodeEnd):
        return f"episode {record.episode}: {record.outcome} after {record.steps} steps"
    return _RUN_COMPLETE


def decode(text: str | bytes) -> Announcement | None:
    """The announcement a STATUSTEXT text carries, None if it is not one (any other text a vehicle sends)."""
    if isinstance(text, bytes):
        text = text.decode(errors="replace")
    text = text.rstrip("\x00")
    if text == _RUN_COMPLETE:
        return RunComplete()
    end = _EPISODE_END.fullmatch(text)
    return EpisodeEnd(int(end[1]), end[2], int(end[3])) if end else None
