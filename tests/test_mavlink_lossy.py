"""A lossy link (`--link-loss`): the injector, the pilot's resends, flights that still fly the same, WIND."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support.mavlink import Clock, make_fleet
from support.mavproxy import Console, quit_mavproxy, start_fly, start_mavproxy, stop
from support.ports import free_udp_port

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main
from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink import link, lockstep, protocol
from aerosurv_fdm.mavlink.session import FlyOptions, fly, make_pilot
from aerosurv_fdm.mavlink.transport import LinkError, LossyTransport
from aerosurv_fdm.policies.baselines import PursuitPolicy
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.world.chance import wind_from_rad
from aerosurv_fdm.world.episodes import draw_episodes, rng

N = 4000


def _through(loss: float, seed: int) -> tuple[int, int, list[bool]]:
    """(datagrams the lossy end let out, datagrams it let in, which of its sends got through)."""
    lossy_end, plain_end = link.memory_pair()
    lossy = LossyTransport(lossy_end, loss, seed)
    for k in range(N):
        lossy.send(k.to_bytes(2, "little"))
        plain_end.send(b"x")
    out = [int.from_bytes(d, "little") for d in plain_end.recv()]
    got = len(lossy.recv())
    return len(out), got, [k in set(out) for k in range(N)]


def test_the_injector_drops_about_p_of_the_datagrams_each_way_and_repeats_at_a_seed():
    sent, received, kept = _through(0.3, seed=5)
    sigma = math.sqrt(N * 0.3 * 0.7)
    assert abs(sent - 0.7 * N) < 4 * sigma and abs(received - 0.7 * N) < 4 * sigma
    assert _through(0.3, seed=5)[2] == kept  # the same seed drops the same datagrams
    assert _through(0.3, seed=6)[2] != kept
    assert _through(0.0, seed=5)[:2] == (N, N)
    with pytest.raises(LinkError):
        LossyTransport(link.memory_pair()[0], 1.0, 0)


def _pilot(clock: Clock, retries: int = 2, seed: int = 0):
    mission = mission_mod.loads("", "<test>", (f"mavlink.retries={retries}", "mavlink.ack_timeout_s=0.05"))
    ours, theirs = link.memory_pair()
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    return make_pilot(mission, PursuitPolicy(mission), ours, seed, None, frame, clock), theirs


def _burst(theirs, time_ms: int) -> None:
    """One decision point: the three searchers' positions, then the UFV."""
    for s in (1, 2, 3):
        theirs.send(link.Codec(s, 1).encode(
            "GLOBAL_POSITION_INT", time_boot_ms=time_ms, lat=450000000 + s * 1000000, lon=100000000, alt=4000000,
            relative_alt=4000000, vx=0, vy=0, vz=0, hdg=9000))
    theirs.send(link.Codec(10, 1).encode(
        "ADSB_VEHICLE", ICAO_address=0x00C0DE, lat=446000000, lon=102000000, altitude_type=1, altitude=0,
        heading=18000, hor_velocity=12500, ver_velocity=0, callsign=b"UFV1", emitter_type=14, tslc=0, flags=95,
        squawk=0))


def _commands(theirs) -> list:
    return [m for d in theirs.recv() for m in link.Parser().feed(d) if m.get_type() in ("COMMAND_INT", "COMMAND_LONG")]


def _ack(command) -> bytes:
    return link.Codec(command.target_system, 1).encode(
        "COMMAND_ACK", command=command.command, result=link.RESULT_ACCEPTED, progress=0, result_param2=0,
        target_system=246, target_component=191)


def test_a_command_is_resent_after_the_timeout_with_its_confirmation_counted_and_stops_at_the_ack():
    clock = Clock()
    pilot, theirs = _pilot(clock, retries=3)
    _burst(theirs, 360_000)  # no HEARTBEAT seen: the searchers are switched to GUIDED first (COMMAND_LONG)
    pilot.poll()
    first = _commands(theirs)
    assert [(c.get_type(), c.command, c.confirmation) for c in first] == [
        ("COMMAND_LONG", link.CMD_DO_SET_MODE, 0)] * 3
    clock.now += 0.04  # within ack_timeout_s
    pilot.poll()
    assert _commands(theirs) == []
    for confirmation in (1, 2):
        clock.now += 0.06
        pilot.poll()
        assert [c.confirmation for c in _commands(theirs)] == [confirmation] * 3
    theirs.send(_ack(first[0]))  # searcher 1 answers; the others stay silent
    clock.now += 0.06
    pilot.poll()
    again = _commands(theirs)
    assert [c.target_system for c in again if c.command == link.CMD_DO_SET_MODE] == [2, 3]
    assert [c.confirmation for c in again if c.command == link.CMD_DO_SET_MODE] == [3, 3]
    heading = [c for c in again if c.command == link.CMD_GUIDED_CHANGE_HEADING]  # its course, once in GUIDED
    assert [c.target_system for c in heading] == [1]
    assert heading[0].param4 == lockstep.decision_tag(360_000, pilot.dt_ms)
    clock.now += 0.06  # retries used up: the two silent searchers hold their course
    pilot.poll()
    assert [c.target_system for c in _commands(theirs)] == [1]  # only the heading, still unanswered, goes again
    assert pilot.stats["no_ack"] == 4  # two mode switches, and the course that waited for each


def test_a_heartbeat_in_guided_stands_for_a_lost_ack_of_the_mode_switch():
    clock = Clock()
    pilot, theirs = _pilot(clock)
    _burst(theirs, 360_000)
    pilot.poll()
    assert len(_commands(theirs)) == 3  # the three switches to GUIDED; their ACKs are lost
    theirs.send(link.Codec(2, 1).encode("HEARTBEAT", type=1, autopilot=3, base_mode=217, custom_mode=15,
                                        system_status=4, mavlink_version=3))
    pilot.poll()
    sent = _commands(theirs)
    assert [(c.target_system, c.command) for c in sent] == [(2, link.CMD_GUIDED_CHANGE_HEADING)]
    assert pilot.stats["mode_seen_in_heartbeat"] == 1 and pilot.stats["ack_0"] == 0


def test_a_resend_from_a_past_decision_point_is_acked_but_not_flown():
    mission, fleet, gcs = make_fleet()
    fleet.sim_s = 720.0
    fleet._open_tag = lockstep.decision_tag(720_000, 360_000)  # the fleet holds the decision point t = 720 s
    pilot = link.Codec(mission.mavlink.pilot_sysid, mission.mavlink.pilot_compid)

    def heading(tag: float) -> bytes:
        return pilot.encode("COMMAND_INT", target_system=1, target_component=1, frame=link.FRAME_GLOBAL,
                            command=link.CMD_GUIDED_CHANGE_HEADING, current=0, autocontinue=0, param1=0.0,
                            param2=123.0, param3=5.0, param4=tag, x=0, y=0, z=0.0)

    gcs.send(pilot.encode("COMMAND_LONG", target_system=1, target_component=1, command=link.CMD_DO_SET_MODE,
                          confirmation=0, param1=1.0, param2=15.0, param3=0, param4=0, param5=0, param6=0, param7=0))
    fleet.service()
    gcs.recv()
    before = fleet.searchers[0].decisions
    gcs.send(heading(lockstep.decision_tag(360_000, 360_000)))  # decision point t = 360 s: over
    fleet.service()
    acked = [m for d in gcs.recv() for m in link.Parser().feed(d) if m.get_type() == "COMMAND_ACK"]
    assert [(m.command, m.result) for m in acked] == [(link.CMD_GUIDED_CHANGE_HEADING, link.RESULT_ACCEPTED)]
    assert fleet.searchers[0].decisions == before and fleet.stats["stale_commands"] == 1
    gcs.send(heading(fleet._open_tag))  # this point's: flown
    fleet.service()
    assert fleet.searchers[0].decisions == before + 1 and fleet.searchers[0].guidance.course_deg == 123.0


def test_the_pilot_takes_an_episode_end_once_whichever_copy_arrives():
    clock = Clock()
    pilot, theirs = _pilot(clock)
    end = protocol.encode(protocol.EpisodeEnd(0, "ESCAPED", 4))
    for _ in range(2):
        theirs.send(link.Codec(10, 1).encode("STATUSTEXT", severity=6, text=end.encode(), id=0, chunk_seq=0))
        pilot.poll()
    pilot.step = 2  # it decided twice in episode 1; a late copy of episode 0's end changes nothing
    theirs.send(link.Codec(10, 1).encode("STATUSTEXT", severity=6, text=end.encode(), id=0, chunk_seq=0))
    pilot.poll()
    assert pilot.outcomes == [end] and (pilot.episode, pilot.step) == (1, 2)


def test_the_pilots_picture_carries_the_seed_episode_and_step_its_sensing_draws_from():
    pilot, theirs = _pilot(Clock(), seed=9)
    end = protocol.encode(protocol.EpisodeEnd(0, "ESCAPED", 4))
    theirs.send(link.Codec(10, 1).encode("STATUSTEXT", severity=6, text=end.encode(), id=0, chunk_seq=0))
    pictures = []
    pilot.sentinel.observe = lambda truth: pictures.append(
        (truth.seed, int(truth.episode_index[0]), int(truth.t[0]))) or np.zeros((1, 3, 7))
    for k in (1, 2):
        _burst(theirs, k * 360_000)
        pilot.poll()
    assert pictures == [(9, 1, 0), (9, 1, 1)]


EPISODES = 4
FAST = ("mavlink.ack_timeout_s=0.05",)


def _flown(overrides: tuple[str, ...], loss: float, seed: int = 2) -> dict:
    mission = mission_mod.load("quickstart", overrides=overrides)
    return fly(mission, make_policy("intercept", mission), FlyOptions(guidance="mavlink", link_loss=loss), EPISODES,
               seed=seed)


def test_a_lossy_flight_flies_the_same_episodes_as_a_clean_one_when_no_command_is_finally_lost():
    clean = _flown(FAST, 0.0)
    lossy = _flown((*FAST, "mavlink.retries=10"), 0.3)  # 0.3 ** 11: no decision is finally lost
    assert lossy["link"]["lost_commands"] == 0 and clean["counters"].get("missed_decisions", 0) == 0
    assert lossy["link"]["dropped"]["sent"] > 0 and lossy["link"]["dropped"]["received"] > 0
    assert lossy["link"]["resent"] > 0
    assert lossy["outcomes"] == clean["outcomes"] and lossy["steps"] == clean["steps"]
    assert lossy["final_searcher_xy_km"] == clean["final_searcher_xy_km"]


def test_whatever_the_pilot_gets_at_a_decision_time_before_an_episodes_first_leg_starts_with_the_last_end():
    """A pilot that lost an episode's end must not decide the next one's first point with the old counters."""
    clock = Clock()
    _, fleet, _ = make_fleet(clock=clock)
    fleet_end, pilot_end = link.memory_pair()
    fleet.add_link("pilot", fleet_end)
    draws = draw_episodes(rng(7, "episodes"), 2, 7)
    dt_ms = round(fleet.flight.dt_s * 1000)
    seen: list[list] = []

    def at_decision(flight) -> None:
        if fleet._last_end and flight.truth.t[0] <= 1:  # the reset's telemetry, then the first burst and leg
            seen.extend([m for m in link.Parser().feed(d)] for d in pilot_end.recv())

    def act() -> np.ndarray:
        return np.zeros((1, 3), dtype=int)

    fleet.on_decision = at_decision
    fleet.fly_episode(draws.take(slice(0, 1)), 0, act, np.zeros(5))
    pilot_end.recv()
    clock.now += 5.0  # every stream is due as the next episode starts
    fleet.fly_episode(draws.take(slice(1, 2)), 1, act, np.zeros(5))
    at_points = [msgs for msgs in seen
                 if any(m.get_type() == "GLOBAL_POSITION_INT" and m.time_boot_ms % dt_ms == 0 for m in msgs)]
    assert len(at_points) >= 2  # the reset's streamed positions and the first decision burst
    for msgs in at_points:
        end = protocol.decode(msgs[0].text) if msgs[0].get_type() == "STATUSTEXT" else None
        assert isinstance(end, protocol.EpisodeEnd) and end.episode == 0


def test_commands_finally_lost_are_counted_and_the_run_goes_on():
    lossy = _flown((*FAST, "mavlink.retries=0", "mavlink.lockstep_timeout_s=0.1"), 0.6)
    assert len(lossy["outcomes"]) == EPISODES and "RUNNING" not in lossy["outcomes"]
    assert lossy["link"]["lost_commands"] > 0 and lossy["link"]["given_up"] > 0
    assert lossy["counters"]["missed_decisions"] == lossy["link"]["lost_commands"]


@pytest.mark.parametrize("wind_from", ["fixed", "random"])
def test_every_searcher_streams_the_wind_of_its_episode(wind_from):
    clock = Clock()
    mission, fleet, gcs = make_fleet(
        overrides=("weather.wind_speed_ms=12", "weather.wind_from_deg=250", f"weather.wind_from={wind_from}"),
        clock=clock)
    winds = {}
    for e in (3, 4):  # the clock stands still in an episode: its streams are sent once, at its start
        clock.now += 2.0
        episode = draw_episodes(rng(7, "episodes"), 5, 7).take(slice(e, e + 1))
        fleet.fly_episode(episode, e, lambda: np.zeros((1, 3), dtype=int), np.zeros(5))
        frames = [m for d in gcs.recv() for m in link.Parser().feed(d) if m.get_type() == "WIND"]
        assert sorted({m.get_srcSystem() for m in frames}) == [s.sysid for s in fleet.searchers]
        truth = fleet.flight.truth
        want = math.degrees(wind_from_rad(mission.weather, truth.seed, truth.episode_index)[0]) % 360
        assert all(m.direction == pytest.approx(want, abs=1e-3) and m.speed == pytest.approx(12.0) for m in frames)
        winds[e] = frames[0].direction
    assert (winds[3] == winds[4]) == (wind_from == "fixed")
    assert wind_from == "random" or winds[3] == pytest.approx(250.0)


@pytest.mark.parametrize("value", ["1.5", "-0.1", "one", "1"])
def test_a_bad_link_loss_is_one_line_and_exit_code_2(value, capsys):
    assert main(["fly", "smoke", "--policy", "intercept", "--link-loss", value, "--backend", "kinematic"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("aerosurv fly: error: --link-loss")


def test_link_loss_needs_the_pilot(capsys):
    argv = ["fly", "smoke", "--policy", "intercept", "--link-loss", "0.1", "--guidance", "direct"]
    assert main(argv) == 2
    assert "needs --guidance mavlink" in capsys.readouterr().err


@pytest.mark.e2e
def test_mavproxy_shows_the_wind_each_searcher_reports(tmp_path):
    gcs_port = free_udp_port()
    fly = start_fly(tmp_path / "out", "--backend", "kinematic", "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--speed",
                    "120", "--episodes", "50", "--set", "weather.wind_speed_ms=12", "--set",
                    "weather.wind_from_deg=250")
    mavproxy = start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{gcs_port}")
    try:
        console = Console(mavproxy)
        console.expect(r"Detected vehicle 2:1 on link", timeout=30)
        console.send("vehicle 2")
        console.expect(r"Set vehicle 2")
        for _ in range(10):  # WIND comes at 1 Hz
            console.send("status WIND")
            try:
                found = console.expect(r"WIND \{direction : ([\d.]+), speed : ([\d.]+)", timeout=1.5)
                break
            except AssertionError:
                continue
        else:
            raise AssertionError("MAVProxy never showed WIND")
        assert float(found.group(1)) == pytest.approx(250.0, abs=0.01) and float(found.group(2)) == pytest.approx(12.0)
    finally:
        quit_mavproxy(mavproxy)
        stop(fly)
