"""Telemetry logs (.tlog): every frame sent or received, each behind an 8-byte big-endian µs time.

Why: .tlog is what MAVProxy, QGroundControl and mavlogdump replay, so a flight can be
inspected with the same tools as a real aircraft's. Frames are written whole and unchanged.
"""

from __future__ import annotations

import struct
import time
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink.constants import Message
from aerosurv_fdm.mavlink.parser import Parser

_STAMP = struct.Struct(">Q")


def frame_length(buf: bytes, start: int = 0) -> int:
    """Length of the MAVLink frame starting at `start` (0 if no frame marker there)."""
    if len(buf) - start < 3:
        return 0
    marker, plen, flags = buf[start], buf[start + 1], buf[start + 2]
    if marker == 0xFD:
        return 10 + plen + 2 + (13 if flags & mav.SIGNED_FLAG else 0)
    if marker == 0xFE:
        return 6 + plen + 2
    return 0


class TlogWriter:
    """Appends frames with wall-clock µs timestamps; flushes on close."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: BinaryIO = self.path.open("wb")
        self.frames = 0

    def write(self, frame: bytes, t_s: float | None = None) -> None:
        stamp = int((time.time() if t_s is None else t_s) * 1e6)
        self._file.write(_STAMP.pack(stamp) + frame)
        self.frames += 1

    def close(self) -> None:
        self._file.close()


def read(path: str | Path) -> Iterator[tuple[float, Message]]:
    """(time s, message) for every decodable frame of a tlog."""
    data = Path(path).read_bytes()
    parser = Parser()
    i = 0
    while i + 8 < len(data):
        (stamp,) = _STAMP.unpack_from(data, i)
        n = frame_length(data, i + 8)
        if n == 0:
            break
        for msg in parser.feed(data[i + 8 : i + 8 + n]):
            yield stamp / 1e6, msg
        i += 8 + n
