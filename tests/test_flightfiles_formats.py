"""The same flight written as tlog, CSV, ACMI, KML and HTML shows the same positions at the same times, from
the kinematic world over MAVLink (fly, then replay of its tlog) and from JSBSim; each file passes its format's
checks (tests/flightfile_parsers.py)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from flightfile_parsers import (
    acmi_episode_starts,
    acmi_track,
    distance_m,
    html_data,
    html_track,
    parse_acmi,
    parse_kml,
    tlog_positions,
)

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main

EPISODES = 2
ACMI_DEG, KML_DEG, HTML_DEG, CSV_DEG = 1e-7, 1e-7, 1e-5, 1e-7  # each format's rounding of a coordinate


@pytest.fixture(scope="module")
def kinematic(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("kinematic")
    argv = ["fly", "smoke", "--policy", "pursuit", "--backend", "kinematic", "--episodes", str(EPISODES), "--seed", "7",
            "--tlog", str(tmp / "f.tlog"), "--out", str(tmp / "logs"), "--acmi", str(tmp / "f.acmi"),
            "--kml", str(tmp / "f.kml"), "--html", str(tmp / "f.html"), "--quiet"]
    assert main(argv) == 0
    assert main(["replay", str(tmp / "f.tlog"), "--mission", "smoke", "--acmi", str(tmp / "r.acmi"),
                 "--kml", str(tmp / "r.kml"), "--html", str(tmp / "r.html"), "--out", str(tmp / "r.png")]) == 0
    return tmp


@pytest.fixture(scope="module")
def jsbsim(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("jsbsim")
    argv = ["fly", "smoke", "--policy", "pursuit", "--episodes", "1", "--seed", "3", "--set", "failures.t_max=1",
            "--out", str(tmp / "logs"), "--acmi", str(tmp / "f.acmi"), "--kml", str(tmp / "f.kml"),
            "--html", str(tmp / "f.html"), "--quiet"]
    assert main(argv) == 0
    # the same mission over MAVLink (direct guidance, two steps), then its tlog replayed
    argv = ["fly", "smoke", "--policy", "pursuit", "--episodes", "1", "--seed", "3", "--set", "failures.t_max=2",
            "--tlog", str(tmp / "m.tlog"), "--out", str(tmp / "mlogs"), "--acmi", str(tmp / "m.acmi"), "--quiet"]
    assert main(argv) == 0
    assert main(["replay", str(tmp / "m.tlog"), "--mission", "smoke", "--out", str(tmp / "r.png"),
                 "--acmi", str(tmp / "r.acmi"), "--html", str(tmp / "r.html")]) == 0
    return tmp


def _csv(path: Path) -> list[tuple[float, float, float]]:
    with path.open() as f:
        return [(float(r["t_s"]), float(r["lat_deg"]), float(r["lon_deg"])) for r in csv.DictReader(f)]


def _agree(reference: list[tuple[float, float, float]], other: list[tuple[float, float, float]], tol_deg: float,
           what: str, every: bool = True) -> int:
    """Every point of `other` at a time of `reference` lies where the reference has it; returns how many were
    compared (with `every`, each reference time must be in `other`)."""
    at = {round(t, 1): (lat, lon) for t, lat, lon in other}
    compared = 0
    for t, lat, lon in reference:
        if round(t, 1) not in at:
            assert not every, f"{what}: no point at t = {t}"
            continue
        la, lo = at[round(t, 1)]
        assert abs(la - lat) <= tol_deg and abs(lo - lon) <= tol_deg, f"{what} at t = {t}: {(la, lo)} vs {(lat, lon)}"
        compared += 1
    return compared


def _agree_end(rows: list[tuple[float, float, float]], other: list[tuple[float, float, float]], tol_deg: float,
               what: str, step_s: float = 360.0) -> None:
    """All rows but the last at their times; the last (the CSV stamps it at the step count, while a detection
    ends an episode inside its last step) where the other format ends, at an instant inside the last step."""
    assert _agree(rows[:-1], other, tol_deg, what) == len(rows) - 1
    t, lat, lon = rows[-1]
    t_end, la, lo = other[-1]
    assert t - step_s < t_end <= t + 1e-6 and abs(la - lat) <= tol_deg and abs(lo - lon) <= tol_deg, what


def test_acmi_header_frames_objects_and_removals(kinematic, jsbsim):
    mission = mission_mod.load("smoke")
    radius = mission.area.radius_km * 1000.0
    step_m = mission.ufv.speed_kmh * mission.dt_h * 1000.0
    for tmp in (kinematic, jsbsim):
        for name in ("f.acmi",) + (("r.acmi",) if tmp is kinematic else ()):
            acmi = parse_acmi(tmp / name)
            assert float(acmi.globals["ReferenceLatitude"]) == mission.jsbsim.ref_lat_deg
            assert acmi.globals["ReferenceTime"].endswith("Z")
            kinds = {o.props["Name"].split(" (")[0]: o.props["Type"] for o in acmi.objects.values()}
            assert kinds["searcher 1"] == "Air+FixedWing" and kinds["sentinel"] == "Ground+Static"
            assert kinds["UFV"] == "Air+FixedWing"
            sides = {o.props["Name"].split(" (")[0]: o.props["Coalition"] for o in acmi.objects.values()}
            assert sides["searcher 2"] == sides["sentinel"] != sides["UFV"]
            assert all(o.removed_s is not None for o in acmi.objects.values())  # every object leaves the file
            for o in acmi.objects.values():
                limit = radius + (step_m if o.props["Name"].startswith("UFV") else 0.0)
                for _, lon, lat, *_ in o.samples:
                    assert distance_m(lat, lon, mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg) <= limit
            ends = [e for e in acmi.events if e[1].startswith("Message|")]
            assert len(ends) == len(acmi_episode_starts(acmi)) >= 1  # an end event per episode


def test_kinematic_frames_at_least_every_30_s_jsbsim_at_its_own_rate(kinematic, jsbsim):
    for tmp, most in ((kinematic, 30.0), (jsbsim, 1.0)):
        acmi = parse_acmi(tmp / "f.acmi")
        for o in acmi.objects.values():
            if o.props["Type"] == "Air+FixedWing" and o.props["Name"].startswith("searcher"):
                times = [s[0] for s in o.samples]
                assert max(b - a for a, b in zip(times, times[1:])) <= most + 1e-6


def test_kml_is_xml_with_one_track_per_aircraft_per_episode(kinematic, jsbsim):
    for tmp, episodes in ((kinematic, EPISODES), (jsbsim, 1)):
        folders = parse_kml(tmp / "f.kml")
        assert len(folders) == episodes
        for k, tracks in enumerate(folders):
            assert sorted(tracks) == [f"UFV (episode {k})"] + [f"searcher {i} (episode {k})" for i in (1, 2, 3)]


def test_the_same_kinematic_flight_in_every_format(kinematic):
    tlog = tlog_positions(kinematic / "f.tlog")
    acmi, replayed = parse_acmi(kinematic / "f.acmi"), parse_acmi(kinematic / "r.acmi")
    kml, html = parse_kml(kinematic / "f.kml"), html_data(kinematic / "f.html")
    replay_html = html_data(kinematic / "r.html")
    assert len(tlog) == EPISODES
    compared = 0
    for e in range(EPISODES):
        for i in (1, 2, 3):
            rows = _csv(kinematic / "logs" / f"episode{e:03d}-searcher{i}.csv")
            name = f"searcher {i}"
            # the fleet announces an episode's end instead of reporting its last decision point: all but the last
            assert _agree(rows, tlog[e][i], CSV_DEG + 1e-7, f"tlog {name} episode {e}", every=False) == len(rows) - 1
            _agree_end(rows, acmi_track(acmi, name, e), CSV_DEG + ACMI_DEG, f"ACMI {name} episode {e}")
            kml_points = [(t, lat, lon) for t, lat, lon, _ in kml[e][f"{name} (episode {e})"]]
            _agree_end(rows, kml_points, CSV_DEG + KML_DEG, f"KML {name} episode {e}")
            _agree_end(rows, html_track(html, name, e), CSV_DEG + HTML_DEG, f"HTML {name} episode {e}")
            compared += len(rows)
            # replay of the tlog: the same positions at the same times
            assert _agree(rows, acmi_track(replayed, name, e), CSV_DEG + 1e-7 + ACMI_DEG, f"replay ACMI {name}",
                          every=False) == len(rows) - 1
            assert _agree(rows, html_track(replay_html, name, e), CSV_DEG + HTML_DEG, f"replay HTML {name}",
                          every=False) == len(rows) - 1
    assert compared >= EPISODES * 3 * 2


def test_the_same_jsbsim_flight_in_every_format(jsbsim):
    acmi, kml, html = parse_acmi(jsbsim / "f.acmi"), parse_kml(jsbsim / "f.kml"), html_data(jsbsim / "f.html")
    for i in (1, 2, 3):
        rows = _csv(jsbsim / "logs" / f"episode000-searcher{i}.csv")
        name = f"searcher {i}"
        assert len(rows) == 361  # 1 Hz over one 0.1 h step
        assert _agree(rows, acmi_track(acmi, name, 0), CSV_DEG + ACMI_DEG, f"ACMI {name}") == 361
        kml_points = [(t, lat, lon) for t, lat, lon, _ in kml[0][f"{name} (episode 0)"]]
        assert _agree(rows, kml_points, CSV_DEG + KML_DEG, f"KML {name}") == 361
        assert _agree(rows, html_track(html, name, 0), CSV_DEG + HTML_DEG, f"HTML {name}", every=False) >= 36


def test_the_same_jsbsim_flight_over_mavlink_and_replayed(jsbsim):
    import aerosurv_fdm as af

    flown, replayed = parse_acmi(jsbsim / "m.acmi"), parse_acmi(jsbsim / "r.acmi")
    tlog = tlog_positions(jsbsim / "m.tlog")
    record = af.read_tlog(jsbsim / "m.tlog", af.load_mission("smoke"))
    assert [e.outcome for e in record.episodes] == ["timeout"] and len(tlog) == 1
    for i in (1, 2, 3):
        rows = _csv(jsbsim / "mlogs" / f"episode000-searcher{i}.csv")
        name = f"searcher {i}"
        assert len(rows) == 721  # 1 Hz over two 0.1 h steps
        assert _agree(rows, acmi_track(flown, name, 0), CSV_DEG + ACMI_DEG, f"fly ACMI {name}") == 721
        # the tlog holds the decision points but the last: t = 0 and 360 s
        assert _agree(rows, tlog[0][i], CSV_DEG + 1e-7, f"tlog {name}", every=False) == 2
        assert _agree(rows, acmi_track(replayed, name, 0), CSV_DEG + 1e-7 + ACMI_DEG, f"replay ACMI {name}",
                      every=False) == 2
        (track,) = [t for t in record.episodes[0].tracks if t.name == name]
        assert list(track.t_s) == [0.0, 360.0]


def test_a_detection_names_a_searcher_within_the_detection_radius(kinematic):
    mission = mission_mod.load("smoke")
    acmi = parse_acmi(kinematic / "f.acmi")
    starts = acmi_episode_starts(acmi)
    found = 0
    for t, ev in acmi.events:
        if " detection by " not in ev:
            continue
        episode = int(ev.split("episode ")[1].split(":")[0])
        who = ev.split(" by ")[1].split(" after")[0]
        ufv = acmi_track(acmi, "UFV", episode)[-1]
        searcher = {round(p[0], 1): p for p in acmi_track(acmi, who, episode)}[round(t - starts[episode], 1)]
        assert distance_m(ufv[1], ufv[2], searcher[1], searcher[2]) <= mission.detection.radius_km * 1000.0 * 1.01
        found += 1
    assert found >= 1
