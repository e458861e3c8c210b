"""KML for Google Earth: a folder per episode with a gx:Track per aircraft, the circle and the events.

Why: planners look at areas and tracks on the globe. Each aircraft is one gx:Track (a <when> and a
<gx:coord> per point, absolute altitude), so Google Earth's time slider plays the flight; the surveillance
circle and the UFV's destination are drawn once per episode, each detection, arrival or escape is a
placemark at its instant. Episodes keep their own times (each starts at the reference time): switch
folders on and off to compare them.
"""

from __future__ import annotations

from datetime import timedelta
from pathlib import Path
from xml.sax.saxutils import escape

from aerosurv_fdm.flightfiles.record import SEARCHER, SENTINEL, UFV, EpisodeRecord, FlightRecord, Track, ring

KML_NS = "http://www.opengis.net/kml/2.2"
GX_NS = "http://www.google.com/kml/ext/2.2"
COLOURS = {SEARCHER: "ffff7f1f", UFV: "ff2828d6", SENTINEL: "ffcfbe17", "area": "ffc277e3"}  # aabbggrr


def _when(record: FlightRecord, t_s: float) -> str:
    return (record.reference_time + timedelta(seconds=float(t_s))).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


def _style(role: str, width: float = 2.0) -> str:
    return (f'<Style id="{role}"><LineStyle><color>{COLOURS[role]}</color><width>{width}</width></LineStyle>'
            f"<PolyStyle><fill>0</fill></PolyStyle><IconStyle><color>{COLOURS[role]}</color></IconStyle></Style>")


def _track(record: FlightRecord, tr: Track, ep: int) -> str:
    whens = "".join(f"<when>{_when(record, t)}</when>" for t in tr.t_s)
    coords = "".join(f"<gx:coord>{lon:.7f} {lat:.7f} {alt:.1f}</gx:coord>"
                     for lat, lon, alt in zip(tr.lat_deg, tr.lon_deg, tr.alt_m))
    angles = "".join(f"<gx:angles>{yaw % 360.0:.1f} {pitch:.1f} {roll:.1f}</gx:angles>"
                     for roll, pitch, yaw in zip(tr.roll_deg, tr.pitch_deg, tr.yaw_deg))
    return (f"<Placemark><name>{escape(tr.name)} (episode {ep})</name><styleUrl>#{tr.role}</styleUrl>"
            f"<gx:Track><altitudeMode>absolute</altitudeMode>{whens}{coords}{angles}</gx:Track></Placemark>")


def _ring(name: str, points: list[tuple[float, float]], style: str) -> str:
    coords = " ".join(f"{lon:.7f},{lat:.7f},0" for lat, lon in points)
    return (f"<Placemark><name>{escape(name)}</name><styleUrl>#{style}</styleUrl><LineString>"
            f"<tessellate>1</tessellate><coordinates>{coords}</coordinates></LineString></Placemark>")


def _point(name: str, lat: float, lon: float, style: str, when: str = "", text: str = "") -> str:
    stamp = f"<TimeStamp><when>{when}</when></TimeStamp>" if when else ""
    what = f"<description>{escape(text)}</description>" if text else ""
    return (f"<Placemark><name>{escape(name)}</name>{what}{stamp}<styleUrl>#{style}</styleUrl>"
            f"<Point><coordinates>{lon:.7f},{lat:.7f},0</coordinates></Point></Placemark>")


def episode_folder(record: FlightRecord, ep: EpisodeRecord) -> str:
    """One episode: its tracks (a gx:Track per moving object), the circle, the destination, the events."""
    parts = [f"<Folder><name>episode {ep.index}: {escape(ep.outcome)} after {ep.steps} steps</name>"]
    parts += [_track(record, tr, ep.index) for tr in ep.tracks if tr.role != SENTINEL]
    parts.append(_ring("surveillance area", record.circle(), "area"))
    parts += [_point("sentinel", float(tr.lat_deg[0]), float(tr.lon_deg[0]), SENTINEL) for tr in ep.track(SENTINEL)]
    if ep.destination is not None:
        parts.append(_point("UFV destination", *ep.destination, UFV))
    for ev in ep.events:
        parts.append(_point(ev.kind, ev.lat_deg, ev.lon_deg, UFV, _when(record, ev.t_s), ev.text))
        if ev.kind == "detection":
            for tr in ep.track(SEARCHER):
                k = int(min(range(len(tr)), key=lambda j: abs(tr.t_s[j] - ev.t_s)))
                parts.append(_ring(f"{tr.name} detection disk", ring(float(tr.lat_deg[k]), float(tr.lon_deg[k]),
                                                                      record.detect_m, 36), SEARCHER))
    parts.append("</Folder>")
    return "".join(parts)


def _head(record: FlightRecord) -> str:
    styles = "".join(_style(role) for role in COLOURS)
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="{KML_NS}" xmlns:gx="{GX_NS}"><Document>'
            f"<name>{escape(record.title)}</name>{styles}\n")


TAIL = "</Document></kml>\n"


class KmlWriter:
    """A KML file that is a whole document after every episode: each `add` writes the episode's folder over
    the closing tags and writes them again after it (never the whole file again)."""

    def __init__(self, path: str | Path, record: FlightRecord) -> None:
        self.path, self.record = Path(path), record
        self._file = self.path.open("w+", encoding="utf-8", newline="\n")
        self._file.write(_head(record))
        self._end = self._file.tell()
        self._finish()

    def _finish(self) -> None:
        self._file.write(TAIL)
        self._file.truncate()
        self._file.flush()

    def add(self, ep: EpisodeRecord) -> None:
        self._file.seek(self._end)
        self._file.write(episode_folder(self.record, ep) + "\n")
        self._end = self._file.tell()
        self._finish()

    def close(self) -> None:
        self._file.close()


def kml_text(record: FlightRecord) -> str:
    folders = "".join(episode_folder(record, ep) + "\n" for ep in record.episodes)
    return _head(record) + folders + TAIL


def write_kml(path: str | Path, record: FlightRecord) -> Path:
    """The whole record as one KML file."""
    path = Path(path)
    path.write_text(kml_text(record), encoding="utf-8")
    return path
