"""Readers of the flight files written here in the tests, from the formats' rules, not from the writers' code:
an ACMI 2.2 text parser that checks what a viewer relies on, KML via ElementTree, the HTML replay's data,
and the tlog via pymavlink."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

KML = "{http://www.opengis.net/kml/2.2}"
GX = "{http://www.google.com/kml/ext/2.2}"
SPLIT = re.compile(r"(?<!\\),")


@dataclass
class AcmiObject:
    props: dict[str, str]
    declared_s: float
    samples: list[tuple[float, ...]] = field(default_factory=list)  # (t, lon, lat, alt, roll, pitch, yaw)
    removed_s: float | None = None


@dataclass
class Acmi:
    globals: dict[str, str]
    frames: list[float]
    objects: dict[str, AcmiObject]
    events: list[tuple[float, str]]


def parse_acmi(path: Path) -> Acmi:
    """Parse and check: the two header lines, frame times that never go back, every object declared (Name
    and Type) before it is used, no line for an object after its removal, T of six fields."""
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0] == "FileType=text/acmi/tacview" and lines[1] == "FileVersion=2.2"
    glob: dict[str, str] = {}
    frames: list[float] = []
    objects: dict[str, AcmiObject] = {}
    events: list[tuple[float, str]] = []
    last: dict[str, list[float]] = {}
    t = None
    for line in lines[2:]:
        if line.startswith("#"):
            t = float(line[1:])
            assert not frames or t >= frames[-1], f"time goes back: {frames[-1]} -> {t}"
            frames.append(t)
            continue
        if line.startswith("-"):
            obj = objects[line[1:]]
            assert obj.removed_s is None and t is not None
            obj.removed_s = t
            continue
        oid, *props = SPLIT.split(line)
        kv = dict(p.split("=", 1) for p in props)
        if oid == "0":
            if "Event" in kv:
                assert t is not None
                events.append((t, kv["Event"]))
            else:
                assert t is None, "global properties after the first frame"
                glob.update(kv)
            continue
        assert t is not None, "an object before the first frame"
        if oid not in objects:
            assert "Name" in kv and "Type" in kv, f"object {oid} used before it is declared"
            objects[oid] = AcmiObject(kv, t)
            last[oid] = [math.nan] * 6
        obj = objects[oid]
        assert obj.removed_s is None, f"object {oid} used after its removal"
        if "T" in kv:
            parts = kv["T"].split("|")
            assert len(parts) in (3, 6, 9)
            values = [float(p) if p else last[oid][k] for k, p in enumerate(parts[:6])]
            last[oid][: len(values)] = values
            lon = float(glob["ReferenceLongitude"]) + values[0]
            lat = float(glob["ReferenceLatitude"]) + values[1]
            obj.samples.append((t, lon, lat, *values[2:]))
    assert {"ReferenceTime", "ReferenceLongitude", "ReferenceLatitude"} <= set(glob)
    return Acmi(glob, frames, objects, events)


def acmi_episode_starts(acmi: Acmi) -> dict[int, float]:
    """Episode number -> its start on the file's timeline (the bookmark at each episode's first frame)."""
    out = {}
    for t, ev in acmi.events:
        if ev.startswith("Bookmark|episode "):
            out[int(ev.split()[1])] = t
    return out


def acmi_track(acmi: Acmi, name: str, episode: int) -> list[tuple[float, float, float]]:
    """(t since the episode began, lat, lon) of the object of that name in that episode."""
    (obj,) = [o for o in acmi.objects.values() if o.props["Name"] == f"{name} (episode {episode})"]
    t0 = acmi_episode_starts(acmi)[episode]
    return [(round(s[0] - t0, 2), s[2], s[1]) for s in obj.samples]


def parse_kml(path: Path) -> list[dict[str, list[tuple[float, float, float, float]]]]:
    """Per episode folder: placemark name -> (t s since the first instant of the file, lat, lon, alt) of its
    gx:Track; asserts every track has as many <when> as <gx:coord>."""
    root = ET.parse(path).getroot()
    folders = root.find(f"{KML}Document").findall(f"{KML}Folder")
    out = []
    ref = datetime.fromisoformat("2026-01-01T00:00:00+00:00")
    for folder in folders:
        tracks = {}
        for pm in folder.findall(f"{KML}Placemark"):
            track = pm.find(f"{GX}Track")
            if track is None:
                continue
            whens = [datetime.fromisoformat(w.text.replace("Z", "+00:00")) for w in track.findall(f"{KML}when")]
            coords = [tuple(float(v) for v in c.text.split()) for c in track.findall(f"{GX}coord")]
            assert len(whens) == len(coords) > 0
            assert track.find(f"{KML}altitudeMode").text == "absolute"
            tracks[pm.find(f"{KML}name").text] = [((w - ref).total_seconds(), c[1], c[0], c[2])
                                                  for w, c in zip(whens, coords)]
        out.append(tracks)
    return out


def html_data(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    (blob,) = re.findall(r'<script id="flight-data" type="application/json">(.*?)</script>', text, re.S)
    return json.loads(blob)


def html_track(data: dict, name: str, episode: int) -> list[tuple[float, float, float]]:
    (ep,) = [e for e in data["episodes"] if e["index"] == episode]
    (tr,) = [t for t in ep["tracks"] if t["name"] == name]
    return [(t, la / 1e5, lo / 1e5) for t, la, lo in zip(tr["t"], tr["lat"], tr["lon"])]


def tlog_positions(path: Path) -> list[dict[int, list[tuple[float, float, float]]]]:
    """Per episode (cut at the fleet's "episode N: ..." STATUSTEXT): sysid -> (t since the episode's first
    report, lat, lon) of its GLOBAL_POSITION_INT, read by pymavlink."""
    from pymavlink import mavutil

    log = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    episodes: list[dict[int, list[tuple[float, float, float]]]] = [{}]
    start = None
    while (msg := log.recv_match(type=["GLOBAL_POSITION_INT", "STATUSTEXT"])) is not None:
        if msg.get_type() == "STATUSTEXT":
            if re.match(r"episode \d+: ", msg.text) and episodes[-1]:
                episodes.append({})
                start = None
            continue
        start = msg.time_boot_ms if start is None else start
        episodes[-1].setdefault(msg.get_srcSystem(), []).append(
            ((msg.time_boot_ms - start) / 1000.0, msg.lat / 1e7, msg.lon / 1e7))
    return [e for e in episodes if e]


def distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Great-circle distance on a sphere of the Earth's mean radius."""
    p1, p2 = math.radians(lat1), math.radians(lat2)
    dp, dl = p2 - p1, math.radians(lon2 - lon1)
    a = math.sin(dp / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2 * 6371008.8 * math.asin(math.sqrt(a))
