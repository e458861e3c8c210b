"""The autopilot's response to a heading step: capture time, overshoot, altitude and speed hold, peak bank.

Why: the figures quoted in aircraft/README.md and the README's JSBSim section (tests only bound them). One
trimmed aircraft at the mission's altitude and speed is given a track step and flown for `--seconds`; the
bank is read at every JSBSim step, the rest once a second.

Run: .venv/bin/python tools/turn_response.py [--mission flight-cond2] [--steps 90 -90 45] [--limits 30 20]
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.world.jsbsim.autopilot import Autopilot
from aerosurv_fdm.world.jsbsim.fdm import AircraftSpec, SearcherFdm


def respond(mission: mission_mod.Mission, aircraft: str, step_deg: float, limit_deg: float, seconds: int) -> dict:
    cfg = mission.jsbsim
    tas = mission.searchers.speed_kmh / 3.6
    fdm = SearcherFdm(AircraftSpec.load(aircraft), "turn", rate_hz=cfg.rate_hz, lat_deg=cfg.ref_lat_deg,
                      lon_deg=cfg.ref_lon_deg, alt_m=cfg.altitude_m, course_deg=0.0, tas_ms=tas)
    ap = Autopilot(fdm, dt=1.0 / cfg.autopilot_hz, alt_m=cfg.altitude_m, tas_ms=tas, bank_limit_deg=limit_deg,
                   bank_slew_deg_s=cfg.bank_slew_deg_s)
    ap.set_course(math.radians(step_deg) % (2 * math.pi))
    every = round(cfg.rate_hz / cfg.autopilot_hz)
    peak, track, alt, speed = 0.0, [], [], []
    for _ in range(seconds):
        for _ in range(round(cfg.autopilot_hz)):
            ap.update()
            for _ in range(every):
                fdm.exec.run()
                peak = max(peak, abs(fdm.props.phi.get_double_value()))
        fdm.check()
        s = fdm.state()
        track.append(s["track_true_deg"]), alt.append(s["alt_m"]), speed.append(s["tas_ms"])
    err = (np.array(track) - step_deg + 180.0) % 360.0 - 180.0
    captured = np.flatnonzero(np.abs(err) <= 1.0)
    return {"aircraft": aircraft, "step_deg": step_deg, "bank_limit_deg": limit_deg,
            "capture_1deg_s": int(captured[0]) + 1 if captured.size else None,
            "overshoot_deg": round(float(max(0.0, (err * math.copysign(1.0, step_deg)).max())), 2),
            "peak_bank_deg": round(math.degrees(peak), 2),
            "altitude_error_m": round(float(np.abs(np.array(alt) - cfg.altitude_m).max()), 2),
            "tas_ms": [round(min(speed), 2), round(max(speed), 2)]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mission", default="flight-cond2")
    ap.add_argument("--aircraft", nargs="+", default=["ov10", "t6texan2"])
    ap.add_argument("--steps", nargs="+", type=float, default=[90.0, -90.0, 45.0])
    ap.add_argument("--limits", nargs="+", type=float, default=None, help="bank limits (default: the mission's)")
    ap.add_argument("--seconds", type=int, default=120)
    args = ap.parse_args()
    m = mission_mod.load(args.mission)
    for aircraft in args.aircraft:
        for limit in args.limits or [m.jsbsim.bank_limit_deg]:
            for step in args.steps:
                print(json.dumps(respond(m, aircraft, step, limit, args.seconds)), flush=True)


if __name__ == "__main__":
    main()
