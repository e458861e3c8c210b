"""Flight files from the CLI and the API: bad paths and files that are not tlogs are one line and exit code 2;
a flight that stops part-way still leaves readable ACMI and KML of what was flown."""

from __future__ import annotations

import pytest
from flightfile_parsers import parse_acmi, parse_kml

import aerosurv_fdm as af
from aerosurv_fdm.cli import main

FLY = ["fly", "smoke", "--policy", "pursuit", "--backend", "kinematic", "--episodes", "2", "--quiet"]


@pytest.mark.parametrize("option", ["--acmi", "--kml", "--html"])
def test_a_folder_for_a_flight_file_is_refused_before_anything_flies(tmp_path, capsys, option):
    with pytest.raises(SystemExit) as stop:
        main([*FLY, "--out", str(tmp_path / "logs"), option, str(tmp_path)])
    assert stop.value.code == 2 and "error: argument --" in capsys.readouterr().err
    assert not (tmp_path / "logs").exists()


@pytest.mark.parametrize("command", ["fly", "replay", "export"])
@pytest.mark.parametrize("where", ["missing", "unwritable"])
def test_a_path_that_cannot_be_written_is_one_line(tmp_path, capsys, command, where):
    # /proc takes no new files, even from root (chmod would not stop root)
    path = tmp_path / "no" / "f.out" if where == "missing" else "/proc/aerosurv-test.out"
    if command == "fly":
        argv = [*FLY, "--out", str(tmp_path / "logs"), "--acmi", str(path)]
    elif command == "replay":
        log = tmp_path / "f.tlog"
        assert main([*FLY, "--out", str(tmp_path / "logs"), "--tlog", str(log)]) == 0
        capsys.readouterr()
        argv = ["replay", str(log), "--out", str(tmp_path / "r.png"), "--kml", str(path)]
    else:
        argv = ["export", "smoke", "--plan", str(path)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"aerosurv {command}: error: ") and str(path) in err[0]
    assert not (tmp_path / "logs").exists() or command == "replay"  # nothing flown before the path is refused


@pytest.mark.parametrize("content", [b"", b"this is a note, not a telemetry log\n" * 20])
def test_a_file_that_is_not_a_tlog_is_one_line(tmp_path, capsys, content):
    path = tmp_path / "note.tlog"
    path.write_bytes(content)
    assert main(["replay", str(path), "--acmi", str(tmp_path / "r.acmi")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"aerosurv replay: error: {path}: not a tlog (no MAVLink frame in it)"]


def test_a_direct_flight_that_stops_leaves_what_it_flew(tmp_path):
    mission = af.load_mission("smoke")
    files = af.flight_files(mission, "stopped", tmp_path / "f.acmi", tmp_path / "f.kml")

    def stop(episode):
        raise KeyboardInterrupt

    from aerosurv_fdm import api

    with pytest.raises(KeyboardInterrupt):
        api.fly_logged(mission, "pursuit", backend="kinematic", episodes=3, files=files, on_episode=stop)
    acmi = parse_acmi(tmp_path / "f.acmi")
    assert {o.props["Name"] for o in acmi.objects.values()} >= {"searcher 1 (episode 0)", "UFV (episode 0)"}
    assert not any("(episode 1)" in o.props["Name"] for o in acmi.objects.values())
    assert len(parse_kml(tmp_path / "f.kml")) == 1


def test_a_mavlink_flight_that_fails_inside_an_episode_leaves_that_episode(tmp_path, monkeypatch, capsys):
    from aerosurv_fdm.errors import AerosurvError
    from aerosurv_fdm.mavlink.fleet import Fleet

    legs = {"n": 0}
    fly_leg = Fleet._fly_leg

    def failing(self, epoch_s):
        legs["n"] += 1
        if legs["n"] == 7:  # inside the second episode
            raise AerosurvError("link lost")
        return fly_leg(self, epoch_s)

    monkeypatch.setattr(Fleet, "_fly_leg", failing)
    acmi, kml = tmp_path / "f.acmi", tmp_path / "f.kml"
    argv = [*FLY, "--guidance", "mavlink", "--out", str(tmp_path / "logs"), "--acmi", str(acmi), "--kml", str(kml)]
    assert main(argv) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == "aerosurv fly: error: link lost"
    parsed = parse_acmi(acmi)
    names = {o.props["Name"] for o in parsed.objects.values()}
    assert "searcher 1 (episode 0)" in names and "searcher 1 (episode 1)" in names  # the finished and the stopped
    stopped = [o for o in parsed.objects.values() if o.props["Name"] == "searcher 1 (episode 1)"][0]
    assert len(stopped.samples) > 1
    folders = parse_kml(kml)
    assert len(folders) == 2 and "searcher 3 (episode 1)" in folders[1]


def test_the_api_writes_every_format_from_a_record(tmp_path):
    mission = af.load_mission("smoke")
    record = af.flight_record(mission, "intercept", episodes=2, seed=5)
    assert [e.index for e in record.episodes] == [0, 1]
    assert {t.role for t in record.episodes[0].tracks} == {"searcher", "ufv", "sentinel"}
    again = af.evaluate_policy(mission, "intercept", episodes=2, seed=5)
    assert [e.outcome for e in record.episodes] == again.outcome_names  # the same episodes as evaluate
    for write, name in ((af.write_acmi, "f.acmi"), (af.write_kml, "f.kml"), (af.write_html, "f.html")):
        assert write(record, tmp_path / name).stat().st_size > 0
    assert len(parse_acmi(tmp_path / "f.acmi").objects) == 2 * (3 + 1 + 1 + 1)  # searchers, UFV, sentinel, dest
    assert af.write_plan(mission, tmp_path / "m.plan").is_file()


def test_the_flight_commands_import_only_the_api():
    """commands/{fly,fly_mavlink,replay,export,flight_files}.py use the library through its front door only."""
    import ast
    from pathlib import Path

    allowed = ("aerosurv_fdm.api", "aerosurv_fdm.results", "aerosurv_fdm.errors", "aerosurv_fdm.progress",
               "aerosurv_fdm.commands")
    folder = Path(af.__file__).parent / "commands"
    for name in ("fly", "fly_mavlink", "replay", "export", "flight_files"):
        tree = ast.parse((folder / f"{name}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("aerosurv_fdm"):
                names = ([node.module] if node.module != "aerosurv_fdm"
                         else [f"aerosurv_fdm.{a.name}" for a in node.names])
                assert all(n.startswith(allowed) for n in names), (name, names)
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("aerosurv_fdm") for a in node.names), name
