"""The flight files a flight writes as it goes: ACMI and KML appended per episode (each a whole file after every
episode), HTML at the end, and whatever was flown of an episode that stopped part-way written on close.

Why: a long flight that fails (a crash in JSBSim, a lost pilot, Ctrl-C) must still leave files a viewer
opens; every path is opened before the first episode, so a bad path fails before anything is flown.
"""

from __future__ import annotations

from pathlib import Path

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.flightfiles.acmi import AcmiWriter
from aerosurv_fdm.flightfiles.kml import KmlWriter
from aerosurv_fdm.flightfiles.record import EpisodeRecord, FlightRecord


def check_path(path: str | Path) -> Path:
    """An output file's path, refused in one line if it is a folder or its folder is missing."""
    path = Path(path)
    if path.is_dir():
        raise AerosurvError(f"{path} is a folder, not a file")
    if not path.parent.is_dir():
        raise AerosurvError(f"{path}: no folder {path.parent}")
    return path


class FlightFiles:
    """ACMI, KML and HTML outputs of one flight (any of them None); `add` each episode, `close` at the end."""

    def __init__(self, record: FlightRecord, acmi: str | Path | None = None, kml: str | Path | None = None,
                 html: str | Path | None = None) -> None:
        self.record = record
        self.acmi, self.kml, self.html = (check_path(p) if p else None for p in (acmi, kml, html))
        self._acmi = AcmiWriter(self.acmi, record) if self.acmi else None
        self._kml = KmlWriter(self.kml, record) if self.kml else None
        if self.html:
            self.html.open("a").close()  # unwritable: fail now, not after the flight
        self._closed = False

    @property
    def paths(self) -> list[Path]:
        return [p for p in (self.acmi, self.kml, self.html) if p]

    def add(self, ep: EpisodeRecord) -> None:
        self.record.episodes.append(ep)
        for writer in (self._acmi, self._kml):
            if writer:
                writer.add(ep)

    def close(self, partial: EpisodeRecord | None = None) -> None:
        """Finish every file; `partial` is the episode that was being flown when the flight stopped."""
        if self._closed:
            return
        self._closed = True
        try:
            if partial is not None and partial.tracks and any(len(t) for t in partial.tracks):
                self.add(partial)
        finally:
            for writer in (self._acmi, self._kml):
                if writer:
                    writer.close()
            if self.html:
                from aerosurv_fdm.flightfiles.html_replay import write_html

                write_html(self.html, self.record)
