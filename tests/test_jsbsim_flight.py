"""The searcher aircraft and its autopilot in JSBSim: trim, turn capture, altitude and speed hold, guards."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.world.jsbsim.autopilot import Autopilot
from aerosurv_fdm.world.jsbsim.errors import FlightError
from aerosurv_fdm.world.jsbsim.fdm import AircraftSpec, SearcherFdm

TAS = 300 / 3.6
ALT = 4000.0


def fly(rate_hz: float = 20.0, ap_hz: float = 10.0, aircraft: str = "ov10") -> tuple[SearcherFdm, Autopilot]:
    """A trimmed searcher heading north with its autopilot engaged."""
    fdm = SearcherFdm(AircraftSpec.load(aircraft), "test searcher", rate_hz=rate_hz, lat_deg=45.0,
                      lon_deg=10.0, alt_m=ALT, course_deg=0.0, tas_ms=TAS)
    ap = Autopilot(fdm, dt=1.0 / ap_hz, alt_m=ALT, tas_ms=TAS, bank_limit_deg=30.0, bank_slew_deg_s=15.0)
    return fdm, ap


def record(fdm: SearcherFdm, ap: Autopilot, seconds: int, rate_hz: float = 20.0, ap_hz: float = 10.0) -> dict:
    """Fly `seconds`, sampling the state every second."""
    rows = []
    for _ in range(seconds):
        for _ in range(round(ap_hz)):
            ap.update()
            fdm.run(round(rate_hz / ap_hz))
        fdm.check()
        rows.append(fdm.state())
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("aircraft", ["ov10", "t6texan2"])
def test_trim_gives_cruise_with_engines_running(aircraft: str) -> None:
    fdm, _ = fly(aircraft=aircraft)
    s = fdm.state()
    assert s["tas_ms"] == pytest.approx(TAS, abs=0.05)
    assert s["alt_m"] == pytest.approx(ALT, abs=1.0)
    assert s["engines_running"] >= 1 and abs(s["climb_ms"]) < 0.05
    assert 0.3 < fdm.trim.throttle < 0.95  # margin left for the turns


@pytest.mark.parametrize("delta_deg", [90.0, -90.0])
def test_90_degree_turn_is_captured_without_overshoot(delta_deg: float) -> None:
    """Within 1 deg after <= 40 s, overshoot <= 5 deg, altitude within 15 m, bank up to but not past the limit."""
    fdm, ap = fly()
    ap.set_course(math.radians(delta_deg) % (2 * math.pi))
    r = record(fdm, ap, 120)
    err = (r["track_true_deg"] - delta_deg + 180.0) % 360.0 - 180.0  # signed, deg
    captured = np.flatnonzero(np.abs(err) <= 1.0)
    assert captured.size and captured[0] + 1 <= 40
    beyond = err * math.copysign(1.0, delta_deg)  # > 0 means past the new track
    assert beyond.max() <= 5.0
    assert np.abs(r["alt_m"] - ALT).max() <= 15.0
    assert 25.0 <= np.abs(r["roll_deg"]).max() <= 30.0 + 1.0
    assert np.all(np.abs(err[60:]) < 0.5)  # and it stays on the track


def test_bank_limit_is_obeyed() -> None:
    """A tighter mission bank limit gives a shallower turn, never past the limit + 1 deg (limit and slew are
    mission fields)."""
    fdm = SearcherFdm(AircraftSpec.load("ov10"), "s", rate_hz=20.0, lat_deg=45.0, lon_deg=10.0,
                      alt_m=ALT, course_deg=0.0, tas_ms=TAS)
    ap = Autopilot(fdm, dt=0.1, alt_m=ALT, tas_ms=TAS, bank_limit_deg=15.0, bank_slew_deg_s=5.0)
    ap.set_course(math.radians(90.0))
    r = record(fdm, ap, 60)
    assert 12.0 <= np.abs(r["roll_deg"]).max() <= 15.0 + 1.0


def test_20hz_flies_the_same_turn_as_60hz() -> None:
    """The default JSBSim rate (20 Hz, autopilot 10 Hz) lands within 20 m of 60 Hz after a 90 deg step."""
    ends = []
    for rate, ap_hz in ((60.0, 20.0), (20.0, 10.0)):
        fdm, ap = fly(rate, ap_hz)
        ap.set_course(math.radians(90.0))
        r = record(fdm, ap, 360, rate, ap_hz)
        ends.append((r["lat_deg"][-1], r["lon_deg"][-1]))
    (lat0, lon0), (lat1, lon1) = ends
    d_m = math.hypot((lat1 - lat0) * 111_132.0, (lon1 - lon0) * 111_320.0 * math.cos(math.radians(lat0)))
    assert d_m < 20.0


@pytest.mark.slow
def test_an_hour_of_random_actions_holds_speed_and_altitude() -> None:
    """10 random heading changes of the action set, 0.1 h apart: TAS within 3 m/s, altitude within 15 m."""
    gen = np.random.default_rng(3)
    fdm, ap = fly()
    course = 0.0
    tas, alt = [], []
    for _ in range(10):
        course = (course - gen.choice([-90.0, -45.0, 0.0, 45.0, 90.0])) % 360.0
        ap.set_course(math.radians(course))
        r = record(fdm, ap, 360)
        tas.append(r["tas_ms"])
        alt.append(r["alt_m"])
    assert np.abs(np.concatenate(tas) - TAS).max() <= 3.0
    assert np.abs(np.concatenate(alt) - ALT).max() <= 15.0
    assert fdm.state()["engines_running"] == 2  # fuel is frozen: still running after the hour


def test_guard_fires_on_a_forced_crash() -> None:
    """Elevator jammed nose-down and no autopilot: a FlightError naming the searcher, never a silent dive."""
    fdm, _ = fly()
    with pytest.raises(FlightError) as info:
        for _ in range(600):
            fdm.props.elevator.set_double_value(1.0)
            fdm.props.throttles[0].set_double_value(0.0)
            fdm.run(20)
            fdm.check()
    err = info.value
    assert "test searcher" in str(err) and "alt_m=" in str(err)
    assert err.what.startswith(("crash", "stall", "NaN"))
    assert 5.0 < err.t_s < 600.0 and err.state["alt_m"] < ALT - 500.0


def test_guard_fires_on_a_forced_stall() -> None:
    fdm, _ = fly()
    with pytest.raises(FlightError, match="stall"):
        for _ in range(600):
            fdm.props.elevator.set_double_value(-1.0)
            for node in fdm.props.throttles:
                node.set_double_value(0.0)
            fdm.run(20)
            fdm.check()


def test_guard_fires_when_an_engine_stops() -> None:
    fdm, ap = fly()
    fdm.exec["propulsion/fuel_freeze"] = 0
    fdm.exec["propulsion/tank[0]/contents-lbs"] = 0.0  # both engines feed from tank 0: starve them
    with pytest.raises(FlightError, match="engine stopped"):
        record(fdm, ap, 30)


def test_trim_failure_is_a_flight_error() -> None:
    """Far below the OV10's minimum speed the trim cannot converge: say so, with the state."""
    with pytest.raises(FlightError, match="trim failed") as info:
        SearcherFdm(AircraftSpec.load("ov10"), "slow searcher", rate_hz=20.0, lat_deg=45.0, lon_deg=10.0,
                    alt_m=ALT, course_deg=0.0, tas_ms=40.0)
    assert info.value.searcher == "slow searcher"


def test_unknown_aircraft_configuration_is_rejected() -> None:
    with pytest.raises(ValueError, match="known"):
        AircraftSpec.load("c172")
