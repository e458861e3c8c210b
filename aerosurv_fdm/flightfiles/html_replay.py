"""A replay in the browser: one self-contained HTML file (inline script, style and data; nothing fetched).

Why: reviewing a hundred episodes means scrubbing through them, not opening a hundred pictures, and the
file must open anywhere (from a USB stick, offline). The page (template `replay.html`, shipped with the
package) draws the area, the tracks, the UFV's path and destination and the detection disks on a canvas,
with a time slider, play/pause, speed and an episode picker. Positions are kept to 1e-5 degree (about a
metre) and thinned to one point per `HTML_STEP_S` of flight, so 100 episodes stay a few megabytes.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm.flightfiles.record import EpisodeRecord, FlightRecord, Track

HTML_STEP_S = 10.0
PLACEHOLDER = "/*FLIGHT_DATA*/"


def thin(t_s: np.ndarray, step_s: float = HTML_STEP_S) -> np.ndarray:
    """Indices of the points kept: the first, every one at least `step_s` after the last kept, and the last."""
    keep, last = [], -np.inf
    for i, t in enumerate(t_s):
        if t - last >= step_s - 1e-9:
            keep.append(i)
            last = t
    if len(t_s) and keep[-1] != len(t_s) - 1:
        keep.append(len(t_s) - 1)
    return np.array(keep, dtype=int)


def _track(tr: Track) -> dict[str, Any]:
    k = thin(tr.t_s)
    return {"name": tr.name, "role": tr.role, "t": [round(float(t), 1) for t in tr.t_s[k]],
            "lat": np.round(tr.lat_deg[k] * 1e5).astype(int).tolist(),
            "lon": np.round(tr.lon_deg[k] * 1e5).astype(int).tolist()}


def _episode(ep: EpisodeRecord) -> dict[str, Any]:
    return {"index": ep.index, "outcome": ep.outcome, "steps": ep.steps, "duration": round(ep.duration_s, 1),
            "dest": list(ep.destination) if ep.destination else None,
            "entry": list(ep.entry) if ep.entry else None, "tracks": [_track(tr) for tr in ep.tracks],
            "events": [{"t": round(ev.t_s, 1), "kind": ev.kind, "text": ev.text, "lat": ev.lat_deg,
                        "lon": ev.lon_deg} for ev in ep.events]}


def page_data(record: FlightRecord) -> dict[str, Any]:
    """What the page draws, as JSON-ready values."""
    return {"title": record.title, "centre": [record.centre_lat_deg, record.centre_lon_deg],
            "radius_m": record.radius_m, "detect_m": record.detect_m,
            "episodes": [_episode(ep) for ep in record.episodes]}


def html_text(record: FlightRecord) -> str:
    template = resources.files("aerosurv_fdm.flightfiles").joinpath("replay.html").read_text(encoding="utf-8")
    data = json.dumps(page_data(record), separators=(",", ":")).replace("</", "<\\/")  # never closes the script
    return template.replace(PLACEHOLDER, data)


def write_html(path: str | Path, record: FlightRecord) -> Path:
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(html_text(record), encoding="utf-8")
    tmp.replace(path)
    return path
