"""Tacview ACMI 2.2 (text): every episode one after another in one file, each object declared, moved, removed.

Why: Tacview is the viewer that air-combat and surveillance people already use. Episodes follow each other
on the timeline with a pause of `GAP_S` between them, so one file scrubs through a whole evaluation; every
episode's objects get their own ids and are removed at its end (the UFV where it was detected, arrived or
escaped). The surveillance circle is the sentinel's EngagementRange, each detection disk a searcher's.
The writer appends episode by episode and flushes, so a flight that stops part-way leaves a file of what
was flown.
"""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

from aerosurv_fdm.flightfiles.record import SEARCHER, SENTINEL, UFV, EpisodeRecord, FlightRecord, Track

GAP_S = 60.0  # timeline pause between two episodes
STYLE = {  # role -> Type, Color, Coalition
    SEARCHER: ("Air+FixedWing", "Blue", "Allies"),
    SENTINEL: ("Ground+Static", "Cyan", "Allies"),
    UFV: ("Air+FixedWing", "Red", "Enemies"),
}


def escape(text: str) -> str:
    """A property value with its commas escaped (ACMI separates properties by commas)."""
    return text.replace("\\", "\\\\").replace(",", "\\,").replace("\n", " ")


class AcmiWriter:
    """An ACMI file being written: the header at once, then `add(episode)` appends one episode's frames."""

    def __init__(self, path: str | Path, record: FlightRecord) -> None:
        self.path, self.record = Path(path), record
        self._file: TextIO = self.path.open("w", encoding="utf-8", newline="\n")
        self._next_id, self._t0 = 1, 0.0
        ref = record.reference_time.strftime("%Y-%m-%dT%H:%M:%SZ")
        self._write(["FileType=text/acmi/tacview", "FileVersion=2.2", f"0,ReferenceTime={ref}",
                     f"0,ReferenceLongitude={record.centre_lon_deg:.7f}",
                     f"0,ReferenceLatitude={record.centre_lat_deg:.7f}", f"0,Title={escape(record.title)}",
                     "0,Author=aerosurv_fdm"])

    def _write(self, lines: list[str]) -> None:
        self._file.write("\n".join(lines) + "\n")
        self._file.flush()

    def _t(self, track: Track, k: int) -> str:
        lon = track.lon_deg[k] - self.record.centre_lon_deg
        lat = track.lat_deg[k] - self.record.centre_lat_deg
        roll, pitch, yaw = (round(float(v), 1) + 0.0 for v in (track.roll_deg[k], track.pitch_deg[k],
                                                                track.yaw_deg[k] % 360.0))  # + 0.0: never -0.0
        return f"T={lon:.7f}|{lat:.7f}|{track.alt_m[k]:.1f}|{roll:.1f}|{pitch:.1f}|{yaw % 360.0:.1f}"

    def add(self, ep: EpisodeRecord) -> None:
        """Append one episode after the ones written so far."""
        ids = {}
        for tr in ep.tracks:
            ids[tr.name] = f"{self._next_id:x}"
            self._next_id += 1
        frames: dict[float, list[str]] = {}

        def at(t: float) -> list[str]:
            return frames.setdefault(round(self._t0 + t, 2), [])

        for tr in ep.tracks:
            kind, colour, side = STYLE[tr.role]
            extra = ""
            if tr.role == SEARCHER:
                extra = f",EngagementRange={self.record.detect_m:.0f}"
            elif tr.role == SENTINEL:
                extra = f",EngagementRange={self.record.radius_m:.0f}"
            name = escape(f"{tr.name} (episode {ep.index})")
            for k in range(len(tr)):
                line = f"{ids[tr.name]},{self._t(tr, k)}"
                if k == 0:
                    line += f",Name={name},Type={kind},Color={colour},Coalition={side}{extra}"
                at(float(tr.t_s[k])).append(line)
        end = ep.duration_s
        if ep.destination is not None:
            dest = f"{self._next_id:x}"
            self._next_id += 1
            lat, lon = ep.destination
            at(0.0).append(f"{dest},T={lon - self.record.centre_lon_deg:.7f}|{lat - self.record.centre_lat_deg:.7f}|0,"
                           f"Name=UFV destination (episode {ep.index}),Type=Navaid+Static+Waypoint,Color=Red,"
                           "Coalition=Enemies")
            ids["destination"] = dest
        at(0.0).append(f"0,Event=Bookmark|episode {ep.index} begins")
        for ev in ep.events:
            target = ids.get(ev.subject, "")
            at(ev.t_s).append(f"0,Event=Message|{target}|{escape(f'episode {ep.index}: {ev.text}')}")
        for tr in ep.tracks:  # every object leaves with its last point (the UFV where the episode ended for it)
            at(float(tr.t_s[-1]) if tr.role == UFV else end).append(f"-{ids[tr.name]}")
        if "destination" in ids:
            at(end).append(f"-{ids['destination']}")
        lines = []
        for t in sorted(frames):
            lines.append(f"#{t:.2f}")
            body = frames[t]
            lines += [ln for ln in body if not ln.startswith("-")] + [ln for ln in body if ln.startswith("-")]
        self._write(lines)
        self._t0 = round(self._t0 + end + GAP_S, 2)

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> AcmiWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_acmi(path: str | Path, record: FlightRecord) -> Path:
    """The whole record as one ACMI file."""
    with AcmiWriter(path, record) as w:
        for ep in record.episodes:
            w.add(ep)
    return Path(path)
