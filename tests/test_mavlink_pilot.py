"""The pilot: decides only on a complete decision point, retries without ACK, falls back to COMMAND_LONG."""

from __future__ import annotations

from support.mavlink import Clock

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink import link, protocol
from aerosurv_fdm.mavlink.session import make_pilot
from aerosurv_fdm.policies.baselines import PursuitPolicy


def _pilot(retries: int = 2, clock: Clock | None = None):
    mission = mission_mod.loads("", "<test>", (f"mavlink.retries={retries}", "mavlink.ack_timeout_s=0.05"))
    ours, theirs = link.memory_pair()
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    pilot = make_pilot(mission, PursuitPolicy(mission), ours, 0, None, frame, clock or Clock())
    return pilot, theirs


def _ack(command, result: int) -> bytes:
    """The vehicle's COMMAND_ACK of one of the pilot's commands (pilot = sysid 246, compid 191)."""
    return link.Codec(command.target_system, 1).encode(
        "COMMAND_ACK", command=command.command, result=result, progress=0, result_param2=0,
        target_system=246, target_component=191,
    )


def _heartbeats(theirs, mode: int = 15) -> None:
    for s in (1, 2, 3):
        theirs.send(
            link.Codec(s, 1).encode(
                "HEARTBEAT",
                type=1,
                autopilot=3,
                base_mode=153,
                custom_mode=mode,
                system_status=4,
                mavlink_version=3,
            )
        )


def _burst(theirs, time_ms: int, sysids=(1, 2, 3), adsb: bool = True) -> None:
    for s in (*sysids, 10):
        c = link.Codec(s, 1)
        theirs.send(
            c.encode(
                "GLOBAL_POSITION_INT",
                time_boot_ms=time_ms,
                lat=450000000 + s * 1000000,
                lon=100000000,
                alt=4000000,
                relative_alt=4000000,
                vx=0,
                vy=0,
                vz=0,
                hdg=9000,
            )
        )
    if adsb:
        theirs.send(
            link.Codec(10, 1).encode(
                "ADSB_VEHICLE",
                ICAO_address=0x00C0DE,
                lat=446000000,
                lon=102000000,
                altitude_type=1,
                altitude=0,
                heading=18000,
                hor_velocity=12500,
                ver_velocity=0,
                callsign=b"UFV1",
                emitter_type=14,
                tslc=0,
                flags=95,
                squawk=0,
            )
        )


def _commands(theirs) -> list:
    msgs = [m for d in theirs.recv() for m in link.Parser().feed(d)]
    return [m for m in msgs if m.get_type() in ("COMMAND_INT", "COMMAND_LONG")]


def test_decides_only_when_every_searcher_and_the_ufv_reported_the_decision_time():
    pilot, theirs = _pilot()
    _heartbeats(theirs)
    _burst(theirs, 360_000, sysids=(1, 2))
    pilot.poll()
    _burst(theirs, 100_000)  # inside a leg: not a decision point
    pilot.poll()
    _burst(theirs, 720_000, adsb=False)
    pilot.poll()
    assert pilot.stats["decisions"] == 0 and _commands(theirs) == []
    _burst(theirs, 1_080_000)
    pilot.poll()
    cmds = _commands(theirs)
    assert pilot.stats["decisions"] == 1 and len(cmds) == 3
    assert all(c.get_type() == "COMMAND_INT" and c.command == link.CMD_GUIDED_CHANGE_HEADING for c in cmds)
    assert all(0 <= c.param2 < 360 and c.param1 == 0 for c in cmds)
    _burst(theirs, 1_080_000)  # a repeated burst is not a new decision
    pilot.poll()
    assert pilot.stats["decisions"] == 1


def test_resends_without_ack_then_gives_up():
    clock = Clock()
    pilot, theirs = _pilot(retries=2, clock=clock)
    _heartbeats(theirs)
    _burst(theirs, 360_000)
    pilot.poll()
    assert len(_commands(theirs)) == 3
    clock.now += 0.04  # within ack_timeout_s: nothing resent yet
    pilot.poll()
    assert _commands(theirs) == [] and pilot.stats["resent"] == 0
    for _ in range(2):  # the two retries, one per timeout
        clock.now += 0.06
        pilot.poll()
        assert len(_commands(theirs)) == 3
    clock.now += 0.06
    pilot.poll()
    assert _commands(theirs) == []
    assert pilot.stats["resent"] == 6 and pilot.stats["no_ack"] == 3 and not pilot.pending


def test_unsupported_command_int_falls_back_to_command_long():
    pilot, theirs = _pilot()
    _heartbeats(theirs)
    _burst(theirs, 360_000)
    pilot.poll()
    first = _commands(theirs)[0]
    theirs.send(_ack(first, link.RESULT_UNSUPPORTED))
    pilot.poll()
    again = [c for c in _commands(theirs) if c.target_system == first.target_system]
    assert again and again[0].get_type() == "COMMAND_LONG" and again[0].param2 == first.param2
    assert pilot.stats["fallback_long"] == 1


def test_switches_to_guided_before_sending_the_course():
    pilot, theirs = _pilot()
    _heartbeats(theirs, mode=10)
    pilot.poll()
    _burst(theirs, 360_000)
    pilot.poll()
    first = _commands(theirs)
    assert [c.command for c in first] == [link.CMD_DO_SET_MODE] * 3  # no heading before GUIDED is ACKed
    for c in first:
        theirs.send(_ack(c, link.RESULT_ACCEPTED))
    pilot.poll()
    assert [c.command for c in _commands(theirs)] == [link.CMD_GUIDED_CHANGE_HEADING] * 3


def test_decision_points_continue_across_the_wrap_of_time_boot_ms():
    pilot, theirs = _pilot()
    wrap = 360_000 * (2**32 // 360_000)  # the fleet's time_boot_ms wraps at a multiple of the decision step
    _heartbeats(theirs)
    _burst(theirs, wrap - 360_000)
    pilot.poll()
    _burst(theirs, 0)  # the next decision point, after the wrap
    pilot.poll()
    assert pilot.stats["decisions"] == 2
    _burst(theirs, wrap - 360_000)  # a late copy of the one before: not a new decision
    pilot.poll()
    assert pilot.stats["decisions"] == 2


def test_the_fleet_stamps_decision_points_as_multiples_of_the_step_after_the_wrap():
    from aerosurv_fdm.mavlink.fleet import Fleet
    from aerosurv_fdm.mavlink.flight import make_flight
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    mission = mission_mod.loads("", "<test>")
    flight = make_flight(mission, "kinematic")
    fleet = Fleet(mission, flight)
    ours, theirs = link.memory_pair()
    fleet.add_link("pilot", ours)
    flight.reset(draw_episodes(rng(1, "episodes"), 1))
    steps = 2**32 // 360_000
    fleet.sim_s = (steps + 3) * 360.0  # 49.7 days of flight and three decision steps
    fleet.decision_burst()
    msgs = [m for d in theirs.recv() for m in link.Parser().feed(d)]
    stamps = {m.time_boot_ms for m in msgs if m.get_type() == "GLOBAL_POSITION_INT"}
    assert stamps == {3 * 360_000}


def test_the_sentinels_announcements_move_the_pilot_to_the_next_episode_and_end_it():
    pilot, theirs = _pilot()
    def say(sysid: int, text: str) -> None:
        theirs.send(link.Codec(sysid, 1).encode("STATUSTEXT", severity=6, text=text.encode(), id=0, chunk_seq=0))
        pilot.poll()

    text = protocol.encode(protocol.EpisodeEnd(4, "SUCCESS", 9))
    say(1, text)  # a searcher's copy: the pilot follows the sentinel's only
    assert (pilot.episode, pilot.outcomes) == (0, [])
    say(10, text)
    assert (pilot.episode, pilot.step, pilot.outcomes, pilot.done) == (5, 0, [text], False)
    say(10, protocol.encode(protocol.RunComplete()))
    assert pilot.done
