"""The mission's physics as the one typed record every compiled kernel reads.

Why a NamedTuple: numba passes it into `njit` kernels as a tuple of typed fields (read by name, no index
constants), while Python code reads the same fields; `physics_params` is the one place that turns a
`Mission` into it, so the kinematic world, the JSBSim world, the env and the learners share one physics.
Units: km per decision step for the steps, km for distances, decision steps for t_max.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from aerosurv_fdm.turns import turn_radius_km
from aerosurv_fdm.world import turbulence
from aerosurv_fdm.world.chance import wind_velocity_ms

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission
    from aerosurv_fdm.world.base import Truth


class PhysicsParams(NamedTuple):
    """What the step kernels need of a mission (see `physics_params`)."""

    searcher_step: float  # km a searcher flies per decision step
    ufv_step: float  # km the UFV flies per decision step
    radius: float  # area radius, km (the mission's, or a curriculum stage's)
    diameter: float  # area diameter, km: the scale of Eq. 1's failure reward
    detect: float  # detection radius, km
    a1: float  # Eq. 6 attraction slope, near field
    b1: float  # Eq. 6 attraction offset
    dth1: float  # Eq. 6 near/far threshold, km
    far_continuous: bool  # Eq. 6 far field continues the near-field line at dth1 (else b1)
    a2: float  # Eq. 7 repulsion slope
    b2: float  # Eq. 7 repulsion offset
    dth2: float  # Eq. 7 range, km
    swept: bool  # paper rule: check the swept segments (else the end points)
    check_after_searchers: bool  # paper rule: check the searchers' new positions against the UFV's old one
    simultaneous: bool  # detection rule "simultaneous" (else "paper")
    fail_reached: bool  # the UFV reaching its destination ends the episode as a failure
    fail_escaped: bool  # the UFV leaving the area ends the episode as a failure
    fail_timeout: bool  # t_max steps end the episode as a failure (else the 20 x t_max cap, `step_limit`)
    t_max: int  # decision steps of the time limit
    turn_arc: bool  # arc turn model (else the paper's instant turn)
    turn_radius: float  # arc turn radius, km
    turn_delay: float  # arc turn roll-in distance, km
    # operating conditions (conditions.py); each is off at its neutral value, and the kernels then run the
    # still-air arithmetic unchanged (they branch on these, never add a zero)
    windy: bool  # a steady wind blows (EpisodeConditions.wind): searchers and UFV hold ground tracks at airspeed
    turbulent: bool  # the searchers' leg ends are perturbed (the sigmas below)
    turb_along: float  # 1-sigma error of the distance flown along the track, km per step
    turb_cross: float  # 1-sigma error across the track at the leg's end, km
    turb_track: float  # 1-sigma error of the ground track at the leg's end, rad
    searcher_pd: float  # probability that a searcher whose range fell within `detect` detects
    command_loss: float  # probability that a searcher's command for a step is lost (it turns 0)
    attrition: float  # searcher loss rate per decision step (0: none)


def physics_params(mission: Mission, radius_km: float | None = None) -> PhysicsParams:
    """The record of `mission`; `radius_km` overrides the area radius (a curriculum stage)."""
    s, u, d, f = mission.searchers, mission.ufv, mission.detection, mission.failures
    radius = float(mission.area.radius_km if radius_km is None else radius_km)
    return PhysicsParams(
        searcher_step=float(s.speed_kmh * mission.dt_h),
        ufv_step=float(u.speed_kmh * mission.dt_h),
        radius=radius,
        diameter=2.0 * radius,
        detect=float(d.radius_km),
        a1=float(u.a1), b1=float(u.b1), dth1=float(u.dth1_km),
        far_continuous=u.far_field == "continuous",
        a2=float(u.a2), b2=float(u.b2), dth2=float(u.dth2_km),
        swept=d.mode == "swept",
        check_after_searchers=bool(d.after_searcher_move),
        simultaneous=d.rule == "simultaneous",
        fail_reached=bool(f.reached), fail_escaped=bool(f.escaped), fail_timeout=bool(f.timeout),
        t_max=int(f.t_max),
        turn_arc=s.turn == "arc",
        turn_radius=float(turn_radius_km(s.speed_kmh / 3.6, s.turn_bank_deg)),
        turn_delay=float(s.speed_kmh * s.turn_delay_s / 3600.0),
        **_conditions(mission),
    )


def _conditions(mission: Mission) -> dict:
    """The PhysicsParams fields of the mission's weather, sensing, comms and attrition sections."""
    stats = turbulence.STATS[mission.weather.turbulence]
    return {"windy": mission.weather.wind_speed_ms > 0.0,
            "turbulent": stats.along_km > 0.0 or stats.cross_km > 0.0 or stats.track_deg > 0.0,
            "turb_along": float(stats.along_km), "turb_cross": float(stats.cross_km),
            "turb_track": math.radians(stats.track_deg), "searcher_pd": float(mission.sensing.searcher_pd),
            "command_loss": float(mission.comms.command_loss),
            "attrition": float(mission.attrition.rate_per_h * mission.dt_h)}


class EpisodeConditions(NamedTuple):
    """What the step kernels need of each episode's conditions, beside the `Truth` arrays they advance.

    Why a record: the kernels key every chance on (seed, episode number, step, searcher), and the wind
    differs per episode (`weather.wind_from: random`); `alive` is the truth's own array, updated in place.
    """

    seed: np.uint64  # the run's root seed (Truth.seed)
    index: np.ndarray  # (B,) int64 episode numbers (Truth.episode_index)
    wind: np.ndarray  # (B, 2) the air's displacement per decision step, km (east, north)
    alive: np.ndarray  # (B, n) bool, Truth.searcher_alive (shared, not copied)
    course: np.ndarray  # (B, n) the ground track each searcher was commanded onto last (turbulence: the
    # legs turn from it, as the JSBSim autopilot does, so a track error does not carry into the next leg)
    ufv_command: np.ndarray  # (B,) the UFV heading a learned evader commanded (rad, math angle), held until
    # changed (`command_ufv`); NaN: the paper's force law steers that episode's UFV


def episode_conditions(mission: Mission, truth: Truth) -> EpisodeConditions:
    """The conditions of a freshly reset batch: the wind of each episode (chance.wind_velocity_ms) in km
    per decision step, the truth's seed, episode numbers and alive flags, the start headings as courses, and
    no UFV command (every UFV follows the force law until `command_ufv`)."""
    km_per_step = 3.6 * mission.dt_h  # m/s -> km per decision step
    wind = wind_velocity_ms(mission.weather, truth.seed, truth.episode_index) * km_per_step
    return EpisodeConditions(np.uint64(truth.seed & 0xFFFFFFFFFFFFFFFF),
                             np.ascontiguousarray(truth.episode_index, dtype=np.int64),
                             np.ascontiguousarray(wind, dtype=float), truth.searcher_alive,
                             truth.searcher_heading.copy(), np.full(len(truth.t), np.nan))


def command_ufv(conditions: EpisodeConditions, headings: np.ndarray) -> None:
    """Set each episode's commanded UFV heading (B,) rad in place; NaN hands a row back to the force law.

    Why one function: both worlds close their steps through `physics._close`, which reads the command, so
    both worlds' `command_ufv` is this. The command is flown from the step's next UFV leg on.
    """
    cmd = np.asarray(headings, dtype=float)
    if cmd.shape != conditions.ufv_command.shape:
        raise ValueError(f"command_ufv: {cmd.shape} headings for {conditions.ufv_command.shape[0]} episodes")
    conditions.ufv_command[:] = cmd
