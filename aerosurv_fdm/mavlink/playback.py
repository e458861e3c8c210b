"""Sending a recorded flight again: every vehicle frame of a tlog, paced by its timestamps.

Why: MAVProxy or QGroundControl can then watch a recorded flight headless (mavplayback.py needs a display).
"""

from __future__ import annotations

import time
from pathlib import Path

from aerosurv_fdm.mavlink import link, tlog


def stream(path: Path, url: str, speed: float) -> int:
    """Send every vehicle frame (component 1) of the tlog to `url` at `speed` times its recorded pace."""
    out = link.open_link(url)
    sent, first, start = 0, None, time.monotonic()
    try:
        for t, msg in tlog.read(path):
            if msg.get_srcComponent() != 1:
                continue
            first = t if first is None else first
            delay = (t - first) / speed - (time.monotonic() - start)
            if delay > 0:
                time.sleep(delay)
            out.send(link.frame_bytes(msg))
            sent += 1
    finally:
        out.close()
    return sent
