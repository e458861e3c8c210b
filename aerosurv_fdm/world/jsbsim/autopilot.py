"""The searcher autopilot: hold a true ground track, an altitude and a true airspeed.

Why: the policy's actions are heading changes; the aircraft needs a pilot that turns them into
surface deflections without overshoot and without losing height. Cascaded P/PI loops, run from
Python at their own rate (jsbsim.autopilot_hz, default 10 Hz) on cached property nodes:

    track:    e = wrap(course_cmd - ground track); bank target = clip(k_track * e, +-bank limit);
              the bank command moves toward it at <= bank slew rate (both mission fields) and at
              <= bank_shape x the remaining gap per second, so it arrives exponentially and the
              roll's lag cannot carry the aircraft past the bank limit
    roll:     aileron = trim + kp (phi_cmd - phi) + ki * int(phi_cmd - phi) - kd * (p - p_cmd),
              p_cmd the bank command's own rate (damping that does not fight the commanded roll)
    yaw:      rudder  = trim - k_beta * beta          (positive rudder yaws nose-left)
    altitude: hdot_cmd = clip(k_h (h_cmd - h), +-hdot_max);  theta_cmd = theta_trim + PI(hdot_cmd - hdot)
    pitch:    elevator = -(PI(theta_cmd - theta)) + kq * q   (negative elevator = nose up)
    speed:    throttle = trim + PI(tas_cmd - tas)

It holds ground track (flight-path/psi-gt-rad), not body heading: ground track is what the
kinematic plane model means, it is right in wind, and heading hold at this gain limit-cycles
on the Dutch roll. The elevator adds to the trim's pitch-trim command, which stays in place.

In turbulence (`speed_priority`, set by the world when weather.turbulence is not none) two limits keep
the aircraft flying instead of chasing every vertical gust: the pitch command stays within `theta_band`
of the trim's pitch (chasing a 10 m/s downdraft with the climb-rate loop pitched the OV10 into a deep
stall in severe turbulence), and when the airspeed falls `slow_margin` below the command the aircraft
trades height for speed. In calm air neither runs, so calm flights are exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.turns import K_TRACK
from aerosurv_fdm.world.jsbsim.fdm import FT, SearcherFdm


@dataclass(frozen=True)
class Gains:
    """Loop gains (SI units, rad); the same values fly the OV10 and the T-6 (aircraft/README.md)."""

    k_track: float = K_TRACK  # bank target per rad of track error
    bank_shape: float = 0.8  # 1/s: the bank command's exponential finish onto its target
    kp_roll: float = 3.0
    ki_roll: float = 0.05
    kd_roll: float = 1.2
    k_beta: float = 2.0
    k_alt: float = 0.1  # climb rate command per m of altitude error, 1/s
    hdot_max: float = 5.0  # m/s
    kp_hdot: float = 0.02  # rad of pitch per m/s of climb-rate error
    ki_hdot: float = 0.01
    kp_theta: float = 3.0
    ki_theta: float = 0.5
    kq: float = 1.5
    kp_tas: float = 0.05  # throttle per m/s
    ki_tas: float = 0.01
    int_limit: float = 0.3  # most any integral term may add to its output (norm or rad)
    slow_margin: float = 5.0  # m/s below the commanded airspeed at which speed takes priority over height
    k_slow: float = 1.0  # descent rate commanded per m/s of airspeed lost beyond that margin, 1/s
    theta_band: float = 0.09  # rad: in gusts the pitch command stays within this of the trim's pitch


def _clip(x: float, limit: float) -> float:
    return limit if x > limit else (-limit if x < -limit else x)


class Autopilot:
    """Track, altitude, airspeed and sideslip hold for one `SearcherFdm`; call `update` every `dt`."""

    def __init__(
        self,
        fdm: SearcherFdm,
        *,
        dt: float,
        alt_m: float,
        tas_ms: float,
        bank_limit_deg: float,
        bank_slew_deg_s: float,
        gains: Gains | None = None,
        speed_priority: bool = False,
    ) -> None:
        self.fdm, self.dt, self.g, self.speed_priority = fdm, dt, gains or Gains(), speed_priority
        self.alt_ft_cmd, self.tas_fps_cmd = alt_m / FT, tas_ms / FT
        self.bank_limit = math.radians(bank_limit_deg)
        self.bank_step = math.radians(bank_slew_deg_s) * dt
        self.course = fdm.props.track.get_double_value()
        self.bank_cmd = 0.0
        self.i_roll = self.i_hdot = self.i_theta = self.i_tas = 0.0

    def set_course(self, course_true_rad: float) -> None:
        """Command a true ground track (rad clockwise from north)."""
        self.course = course_true_rad

    def update(self) -> None:
        """One control cycle: read the state, write aileron, rudder, elevator and throttle."""
        p, g, dt, trim = self.fdm.props, self.g, self.dt, self.fdm.trim
        err = wrap_pi(self.course - p.track.get_double_value())
        target = _clip(g.k_track * err, self.bank_limit)
        gap = target - self.bank_cmd
        move = _clip(gap, min(self.bank_step, g.bank_shape * abs(gap) * dt))
        self.bank_cmd += move

        e_roll = self.bank_cmd - p.phi.get_double_value()
        self.i_roll = _clip(self.i_roll + g.ki_roll * e_roll * dt, g.int_limit)
        rate_err = p.p.get_double_value() - move / dt
        aileron = trim.aileron + g.kp_roll * e_roll + self.i_roll - g.kd_roll * rate_err
        p.aileron.set_double_value(_clip(aileron, 1.0))
        p.rudder.set_double_value(_clip(trim.rudder - g.k_beta * p.beta.get_double_value(), 1.0))

        hdot_cmd = _clip(g.k_alt * (self.alt_ft_cmd - p.h_sl_ft.get_double_value()) * FT, g.hdot_max)
        e_tas = (self.tas_fps_cmd - p.vt_fps.get_double_value()) * FT
        if self.speed_priority and e_tas > g.slow_margin:
            hdot_cmd = min(hdot_cmd, -g.k_slow * (e_tas - g.slow_margin))
        e_hdot = hdot_cmd - p.hdot_fps.get_double_value() * FT
        self.i_hdot = _clip(self.i_hdot + g.ki_hdot * e_hdot * dt, g.int_limit)
        theta_cmd = trim.theta + g.kp_hdot * e_hdot + self.i_hdot
        if self.speed_priority:
            theta_cmd = trim.theta + _clip(theta_cmd - trim.theta, g.theta_band)
        e_theta = theta_cmd - p.theta.get_double_value()
        self.i_theta = _clip(self.i_theta + g.ki_theta * e_theta * dt, g.int_limit)
        elevator = -(g.kp_theta * e_theta + self.i_theta) + g.kq * p.q.get_double_value()
        p.elevator.set_double_value(_clip(elevator, 1.0))

        self.i_tas = _clip(self.i_tas + g.ki_tas * e_tas * dt, g.int_limit)
        throttle = min(1.0, max(0.0, trim.throttle + g.kp_tas * e_tas + self.i_tas))
        for node in p.throttles:
            node.set_double_value(throttle)
