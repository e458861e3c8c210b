"""The mission's physics as the one typed record every compiled kernel reads.

Why a NamedTuple: numba passes it into `njit` kernels as a tuple of typed fields (read by name, no index
constants), while Python code reads the same fields; `physics_params` is the one place that turns a
`Mission` into it, so the kinematic world, the JSBSim world, the env and the learners share one physics.
Units: km per decision step for the steps, km for distances, decision steps for t_max.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

from aerosurv_fdm.turns import turn_radius_km

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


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
    )
