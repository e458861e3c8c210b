"""Encircle: a cooperative, memoryless classical team (ring on the predicted path, then a lead-point attack).

Why: where the UFV truly evades, a lone lead point only scares it away; a team that closes a ring
around a point of its path, so that fleeing one searcher brings it to another, is the yardstick a
learned team must beat. Every searcher rebuilds the whole picture from its own state (the UFV and,
in condition 2, its teammates relative to itself) and the mission's published constants (speeds,
detection radius, force law), so all of them compute the same plan and each flies its own part.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.policies.geometry import closest_action, lead_point
from aerosurv_fdm.sentinel import Sentinel

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def team_picture(states: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From states (B, n, k): UFV position p (B, n, 2) and heading u (B, n, 2), and the team's positions
    (B, n, m, 2), host first, then its teammates in the sentinel's cyclic order; all in the host's frame."""
    d, theta = states[..., 0] * scale, states[..., 1] * 2 * np.pi - np.pi
    phi = states[..., 2] * 2 * np.pi - np.pi
    p = np.stack([d * np.cos(theta), d * np.sin(theta)], axis=-1)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    others = (states.shape[-1] - 3) // 2
    dj = states[..., 3:3 + 2 * others:2] * scale
    tj = states[..., 4:4 + 2 * others:2] * 2 * np.pi - np.pi
    team = np.concatenate([np.zeros(d.shape + (1, 2)),
                           np.stack([dj * np.cos(tj), dj * np.sin(tj)], axis=-1)], axis=-2)
    return p, u, team


def repulsion(at: np.ndarray, team: np.ndarray, law: tuple) -> np.ndarray:
    """F_r (B, n, 2) of Eq. 7 at the points `at` (B, n, 2) from the searchers `team` (B, n, m, 2)."""
    _, a2, b2, dth2 = law
    rel = at[..., None, :] - team
    dist = np.maximum(np.linalg.norm(rel, axis=-1), 1e-9)
    mag = np.where(dist < dth2, a2 * dist + b2, 0.0)
    return np.sum((mag / dist)[..., None] * rel, axis=-2)


def destination_bearing(p: np.ndarray, u: np.ndarray, team: np.ndarray, step: float, law: tuple,
                        sign: int = 1) -> np.ndarray:
    """Unit vector (B, n, 2) toward the UFV's destination, read back from its heading and the force law.

    Its heading is the direction of F_a + F_r at its previous position; F_r is known from the team's
    positions, |F_a| from the law, so F_a = lambda u - F_r with the root lambda > 0 that puts F_a most
    ahead. Where no root exists (repulsion beyond the law's reach), the heading itself.
    """
    fa = law[0]
    fr = repulsion(p - step * u, team, law)
    ufr = np.sum(u * fr, axis=-1)
    disc = ufr**2 - np.sum(fr * fr, axis=-1) + fa**2
    lam = ufr + sign * np.sqrt(np.maximum(disc, 0.0))
    e = lam[..., None] * u - fr
    norm = np.linalg.norm(e, axis=-1, keepdims=True)
    ok = (disc >= 0)[..., None] & (norm > 1e-9) & (lam[..., None] > 0)
    return np.where(ok, e / np.where(norm > 0, norm, 1.0), u)


def largest_gap(p: np.ndarray, team: np.ndarray) -> np.ndarray:
    """The widest angle (rad) between neighbouring searchers' bearings as seen from the UFV: below pi
    the UFV is inside the team's convex hull, every way out passes near someone."""
    rel = team - p[..., None, :]
    ang = np.sort(np.arctan2(rel[..., 1], rel[..., 0]), axis=-1)
    gaps = np.diff(ang, axis=-1, append=ang[..., :1] + 2 * np.pi)
    return gaps.max(axis=-1)


class EncirclePolicy:
    """Stand off on a ring about a point of the UFV's predicted path; close in from all sides once it is inside.

    Ring: slots at radius `ring_km` about a centre C on the path, spread over +-`spread_deg` about the path
    direction, matched to the searchers by their order of angle about C. C is where the team's centroid
    projects onto the path (less the slots' own mean offset, so it does not creep), at least `ahead_km`
    ahead of the UFV. Attack (intercept's lead point) when the UFV is inside the team (largest gap of
    bearings below `gap_deg`), when the host is within `attack_km`, or always where the force law cannot
    turn the UFV (attraction above the sum of every searcher's strongest repulsion).
    """

    def __init__(self, mission: Mission, spread_deg: float = 120.0, ring_km: float = 150.0, ahead_km: float = 60.0,
                 attack_km: float = 80.0, gap_deg: float = 180.0, near_km: float = 1e9, standoff_km: float = 0.0,
                 ambiguous: int = 1, predict: bool = False) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        u = mission.ufv
        self.v_s, self.v_u, self.r = mission.searchers.speed_kmh, u.speed_kmh, mission.detection.radius_km
        self.step = u.speed_kmh * mission.dt_h
        fa = u.a1 * u.dth1_km + u.b1 if u.far_field == "continuous" else u.b1
        self.law = (fa, u.a2, u.b2, u.dth2_km)
        self.evades = fa < u.b2 * mission.searchers.count
        self.spread, self.ring, self.ahead = math.radians(spread_deg), ring_km, ahead_km
        self.attack, self.gap = attack_km, math.radians(gap_deg)
        self.near, self.standoff, self.ambiguous, self.predict = near_km, standoff_km, ambiguous, predict

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        p, u, team = team_picture(states, self.sentinel.scale)
        if not self.evades:
            v = self.v_u * u
            return closest_action(lead_point(p[..., 0], p[..., 1], v[..., 0], v[..., 1], self.v_u, self.v_s, self.r),
                                  self.deltas)
        e = destination_bearing(p, u, team, self.step, self.law, self.ambiguous)
        if self.predict:
            f = self.law[0] * e + repulsion(p, team, self.law)
            u = f / np.maximum(np.linalg.norm(f, axis=-1, keepdims=True), 1e-9)
        v = self.v_u * u
        attack_aim = lead_point(p[..., 0], p[..., 1], v[..., 0], v[..., 1], self.v_u, self.v_s, self.r)
        m = team.shape[-2]
        slot = np.linspace(-self.spread, self.spread, m) if m > 1 else np.zeros(1)
        along = np.sum((team.mean(axis=-2) - p) * e, axis=-1) - self.ring * np.cos(slot).mean()
        centre = p + np.maximum(along, self.ahead)[..., None] * e
        psi = np.arctan2(e[..., 1], e[..., 0])
        rel = team - centre[..., None, :]
        rel_angle = np.angle(np.exp(1j * (np.arctan2(rel[..., 1], rel[..., 0]) - psi[..., None])))
        rank = np.argsort(np.argsort(rel_angle, axis=-1), axis=-1)[..., 0]  # the host's place in the order
        mine = psi + slot[rank]
        target = centre + self.ring * np.stack([np.cos(mine), np.sin(mine)], axis=-1)
        ring_aim = np.arctan2(target[..., 1], target[..., 0])
        dist = np.linalg.norm(p, axis=-1)
        nearest = np.linalg.norm(team - p[..., None, :], axis=-1).min(axis=-1)
        attack = (dist < self.attack) | ((largest_gap(p, team) < self.gap) & (nearest < self.near))
        retreat = ~attack & (dist < self.standoff)
        ring_aim = np.where(retreat, np.arctan2(-p[..., 1], -p[..., 0]), ring_aim)
        return closest_action(np.where(attack, attack_aim, ring_aim), self.deltas)
