"""The operator's word wins: a ground station takes a searcher over and gives it back, in a running episode.

A scripted operator on its own link acts at given decision steps while the in-process pilot flies the
team; everything is counted in decision steps and simulated positions, never in wall time.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
from support.mavlink import GCS_COMPID, GCS_SYSID, command_int, set_mode

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink import link, modes
from aerosurv_fdm.mavlink.fleet import Fleet
from aerosurv_fdm.mavlink.flight import make_flight
from aerosurv_fdm.mavlink.session import make_pilot
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.world.episodes import draw_episodes, rng

LONG = ("ufv.speed_kmh=100", "detection.radius_km=1", "failures.t_max=30")  # an episode that runs its 30 steps
CODEC = link.Codec(GCS_SYSID, GCS_COMPID)


class Session:
    """Fleet, in-process pilot and a scripted operator: `script` maps a decision step to frames to send then."""

    def __init__(self, backend: str, script: dict[int, list[bytes]], guidance: str = "mavlink",
                 overrides: tuple[str, ...] = LONG) -> None:
        self.mission = mission_mod.loads("", "<test>", overrides)
        self.flight = make_flight(self.mission, backend)
        self.fleet = Fleet(self.mission, self.flight)
        self.pilot = None
        if guidance == "mavlink":
            fleet_end, pilot_end = link.memory_pair()
            self.fleet.add_link("pilot", fleet_end)
            self.pilot = make_pilot(self.mission, make_policy("random", self.mission), pilot_end, 1, None,
                                    self.flight.frame)
            self.fleet.peers.append(self.pilot.poll)
        fleet_end, self.gcs = link.memory_pair()
        self.fleet.add_link("gcs", fleet_end)
        self.script, self.guidance = dict(script), guidance
        self.decisions: dict[int, list[int]] = {}  # step -> accepted guidance count per searcher
        self.seen: list[tuple[int, list]] = []  # (step, what the operator received)
        self.team: dict[int, tuple] = {}
        self.fleet.peers.append(self._operator)

    def _operator(self) -> None:
        t = int(self.flight.truth.t[0])
        self.decisions.setdefault(t, [v.decisions for v in self.fleet.searchers])  # as the step began
        if self.pilot is not None and 2 in self.pilot.fixes:  # searcher 2 as the pilot's picture has it, and truly
            self.team.setdefault(t, (self.pilot.fixes[2], self.flight.truth.searcher_xy[0, 1].copy()))
        for frame in self.script.pop(t, []):
            self.gcs.send(frame)
        self.seen += [(t, m) for d in self.gcs.recv() for m in link.Parser().feed(d)]

    def run(self) -> tuple[int, int]:
        episode = draw_episodes(rng(1, "episodes"), 1)
        deltas = np.radians(self.mission.actions.deltas_deg)
        policy = make_policy("random", self.mission)
        from aerosurv_fdm.sentinel import Sentinel
        from aerosurv_fdm.world.episodes import decision_uniforms

        sentinel = Sentinel.for_mission(self.mission)

        def act() -> np.ndarray:
            tr = self.flight.truth
            return np.asarray(policy.act(sentinel.observe(tr), decision_uniforms(1, episode.index, tr.t, 3)))

        return self.fleet.fly_episode(episode, 0, act if self.guidance == "direct" else None, deltas)


def _distance_home(session: Session, i: int) -> dict[int, float]:
    """Decision step -> km to home of searcher i, from the GLOBAL_POSITION_INT stamped at that decision point
    (time_boot_ms = k x 360 000). The streamed reports between decisions follow the wall clock, so which of
    them arrives first in a step depends on how fast the machine flies; the decision reports do not."""
    frame, home = session.flight.frame, session.flight.home_xy[i]
    step_ms = round(session.mission.dt_h * 3_600_000)
    out: dict[int, float] = {}
    for _, m in session.seen:
        if m.get_type() == "GLOBAL_POSITION_INT" and m.get_srcSystem() == i + 1 and m.time_boot_ms % step_ms == 0:
            x, y = frame.to_plane(m.lat / 1e7, m.lon / 1e7)
            out[m.time_boot_ms // step_ms] = math.hypot(float(x) - home[0], float(y) - home[1])
    return out


@pytest.mark.parametrize("backend", ["kinematic", pytest.param("jsbsim", marks=pytest.mark.slow)])
def test_rtl_takes_searcher_2_home_while_the_others_fly_on_and_auto_gives_it_back(backend):
    session = Session(backend, {3: [set_mode(CODEC, 2, modes.RTL)], 20: [set_mode(CODEC, 2, modes.AUTO)]})
    outcome, steps = session.run()
    assert steps == 30  # the episode went on to its usual end
    fleet, radius_km = session.fleet, session.mission.mavlink.loiter_radius_m / 1000.0
    # searchers 1 and 3 got the policy's guidance at every decision point, searcher 2 only outside the hold
    d = session.decisions
    per_step = {t: np.subtract(d[t + 1], d[t]) for t in range(steps) if t + 1 in d}
    assert all(per_step[t][0] == 1 and per_step[t][2] == 1 for t in per_step), per_step
    assert [t for t in per_step if per_step[t][1] == 0] == list(range(4, 21))  # from the step after RTL to AUTO's
    assert fleet.counters().get("missed_decisions", 0) == 0
    assert session.pilot.stats.get(f"ack_{link.RESULT_TEMPORARILY_REJECTED}", 0) == 0  # it saw RTL and kept off
    # home: the distance falls at every report until the orbit, which stays within 2 x WP_LOITER_RAD
    dist = [(t, km) for t, km in sorted(_distance_home(session, 1).items()) if 4 <= t <= 19]
    inside = next(k for k, (_, km) in enumerate(dist) if km <= 2 * radius_km)
    assert all(b[1] < a[1] for a, b in zip(dist[:inside], dist[1 : inside + 1]))
    assert all(km <= 2 * radius_km for _, km in dist[inside:]) and dist[-1][0] == 19
    # the held searcher stayed in the team's picture at its real position
    for t in range(4, 21):
        fix, xy = session.team[t]
        x, y = session.flight.frame.to_plane(fix.lat_deg, fix.lon_deg)
        assert fix.time_ms == t * 360_000 and math.hypot(float(x) - xy[0], float(y) - xy[1]) < 1e-3
    notices = [m.text for _, m in session.seen if m.get_type() == "STATUSTEXT" and m.get_srcSystem() == 2]
    assert any("holds searcher 2" in t for t in notices) and any("back to the policy" in t for t in notices)


def test_an_operators_course_holds_the_searcher_and_the_pilot_backs_off_without_retries():
    heading = command_int(CODEC, 3, link.CMD_GUIDED_CHANGE_HEADING, 0, 200.0, 5.66)
    session = Session("kinematic", {4: [heading], 12: [set_mode(CODEC, 3, modes.AUTO)]})
    session.run()
    v = session.fleet.searchers[2]
    assert v.control.held_by is None and v.mode == modes.GUIDED  # the pilot has it again
    pilot = session.pilot.stats
    assert pilot[f"ack_{link.RESULT_TEMPORARILY_REJECTED}"] == 1 and pilot["backed_off"] == 1  # one, not a storm
    assert pilot.get("resent", 0) == 0 and pilot.get("no_ack", 0) == 0
    rejected = Counter(k for k in session.fleet.counters() if k.endswith("temporarily_rejected"))
    assert list(rejected) == ["vehicle3.temporarily_rejected"]
    d = session.decisions
    assert [t for t in range(29) if d[t + 1][2] == d[t][2]] == list(range(5, 13))  # after the course, to AUTO


def test_direct_guidance_leaves_a_held_searcher_to_its_guidance():
    session = Session("kinematic", {2: [set_mode(CODEC, 1, modes.LOITER)]}, guidance="direct")
    session.run()
    v = session.fleet.searchers[0]
    assert v.mode == modes.LOITER and v.control.held_by == GCS_SYSID
    orbit = session.flight.orbits[0]
    xy = session.flight.truth.searcher_xy[0, 0]
    assert math.hypot(xy[0] - orbit.cx, xy[1] - orbit.cy) <= 2 * orbit.radius_km


def test_bad_input_is_refused_counted_and_the_fleet_flies_on():
    nan_set = CODEC.encode("PARAM_SET", target_system=1, target_component=1, param_id=b"ROLL_LIMIT_DEG",
                           param_value=math.nan, param_type=link.PARAM_TYPE_REAL32)
    bad_type = CODEC.encode("MISSION_REQUEST_LIST", target_system=2, target_component=1, mission_type=9)
    flood = CODEC.encode("PARAM_REQUEST_LIST", target_system=3, target_component=1)
    hostile = [set_mode(CODEC, 1, 77), nan_set, bad_type, *[flood] * 200]
    calm = Session("kinematic", {})
    attacked = Session("kinematic", {t: hostile for t in range(0, 30, 3)})
    assert attacked.run() == calm.run()  # same outcome, same length
    c = attacked.fleet.counters()
    assert c["vehicle1.refused"] == 10 and c["vehicle1.param_refused"] == 10 and c["vehicle2.mission_bad_type"] == 10
    assert c["vehicle3.param_list_flood"] >= 10 * 199
    assert c.get("handler_exception", 0) == 0 and c.get("missed_decisions", 0) == 0
    assert all(v.control.held_by is None for v in attacked.fleet.searchers)
    assert attacked.fleet.searchers[0].params["ROLL_LIMIT_DEG"] == 30.0
