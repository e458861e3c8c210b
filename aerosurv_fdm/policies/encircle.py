"""Encircle: a cooperative, memoryless classical team (a net across the predicted path, then a lead-point attack).

Why: where the UFV truly evades, a lone lead point only scares it away (out of the area, mostly); a team
that spreads across the UFV's path out of its reach and closes in only once the UFV has flown in between
them, so that fleeing one searcher brings it to another, is the yardstick a learned team must beat.
Every searcher rebuilds the whole picture from its own state (the UFV and, in condition 2, its teammates
relative to itself) and the mission's published constants (speeds, detection radius, force law), so all
of them compute the same plan and each flies its own part. docs/baselines.md draws the geometry.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.policies.geometry import closest_action, lead_point
from aerosurv_fdm.sentinel import OWN_SIZE, UFV_BEARING, UFV_DISTANCE, UFV_HEADING, Sentinel

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def team_picture(states: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From states (B, n, k): UFV position p (B, n, 2) and heading u (B, n, 2), and the team's positions
    (B, n, m, 2), host first (at the origin), then its teammates in the sentinel's cyclic order; all in
    the host's frame (host heading = +x). In condition 1 the team is the host alone."""
    d = states[..., UFV_DISTANCE] * scale
    theta = states[..., UFV_BEARING] * 2 * np.pi - np.pi
    phi = states[..., UFV_HEADING] * 2 * np.pi - np.pi
    p = np.stack([d * np.cos(theta), d * np.sin(theta)], axis=-1)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    others = (states.shape[-1] - OWN_SIZE) // 2
    dj = states[..., OWN_SIZE:OWN_SIZE + 2 * others:2] * scale
    tj = states[..., OWN_SIZE + 1:OWN_SIZE + 2 * others:2] * 2 * np.pi - np.pi
    team = np.concatenate([np.zeros(d.shape + (1, 2)), np.stack([dj * np.cos(tj), dj * np.sin(tj)], axis=-1)],
                          axis=-2)
    return p, u, team


def repulsion(at: np.ndarray, team: np.ndarray, law: tuple[float, float, float, float]) -> np.ndarray:
    """F_r of Eq. 7 (B, n, 2) at the points `at` (B, n, 2) from the searchers `team` (B, n, m, 2)."""
    _, a2, b2, dth2 = law
    rel = at[..., None, :] - team
    dist = np.maximum(np.linalg.norm(rel, axis=-1), 1e-9)
    mag = np.where(dist < dth2, a2 * dist + b2, 0.0)
    return np.sum((mag / dist)[..., None] * rel, axis=-2)


def destination_bearing(p: np.ndarray, u: np.ndarray, team: np.ndarray, step: float,
                        law: tuple[float, float, float, float]) -> np.ndarray:
    """Unit vector (B, n, 2) toward the UFV's destination, read back from its heading and the force law.

    Its heading u is the direction of F_a + F_r at its previous position p - step u; F_r is known from
    the team's positions and |F_a| from the law, so F_a = lambda u - F_r: a quadratic in lambda. Where
    the repulsion is stronger than the attraction it has two positive roots (or none), and the smaller
    is taken; where it is weaker (one positive root) and where there is none, the heading itself is
    kept: the UFV goes where it heads. Both choices were the better ones on the tuning episodes (seed 5):
    the larger root, or the corrected bearing where the repulsion is weak, caught fewer UFVs.
    """
    fa = law[0]
    fr = repulsion(p - step * u, team, law)
    ufr = np.sum(u * fr, axis=-1)
    disc = ufr**2 - np.sum(fr * fr, axis=-1) + fa**2
    root = np.sqrt(np.maximum(disc, 0.0))
    lam = ufr - root
    e = lam[..., None] * u - fr
    norm = np.linalg.norm(e, axis=-1, keepdims=True)
    ok = (disc >= 0)[..., None] & (norm > 1e-9) & (lam[..., None] > 0)
    return np.where(ok, e / np.where(norm > 0, norm, 1.0), u)


def largest_gap(p: np.ndarray, team: np.ndarray) -> np.ndarray:
    """The widest angle (rad) between neighbouring searchers' bearings as seen from the UFV (2 pi for one
    searcher): the smaller it is, the more sides the UFV has searchers on."""
    rel = team - p[..., None, :]
    ang = np.sort(np.arctan2(rel[..., 1], rel[..., 0]), axis=-1)
    return np.diff(ang, axis=-1, append=ang[..., :1] + 2 * np.pi).max(axis=-1)


class EncirclePolicy:
    """Hold a net across the UFV's predicted path, out of its reach; attack from all sides once it is inside.

    Net: slots at `ring_km` about a centre C on the predicted path (the destination bearing read back from
    the force law), spread over +-`spread_deg` about the path direction and turned by `lean_deg` toward
    the team's side of the path, one per searcher, matched by the searchers' order of angle about C. C is
    where the team's centroid projects onto the path, less the slots' own mean offset (so C does not creep
    ahead as the team moves onto its slots), and at least `ahead_km` ahead of the UFV. The slots lie far
    out, so the team flies across the path but keeps away from the UFV: a lone searcher that comes near an
    evading UFV pushes it out of the area.
    Attack (intercept's lead point): every searcher once the UFV has searchers on all sides (largest gap of
    their bearings from the UFV below `gap_deg`), and a searcher within `attack_km` of it. Everyone flies
    intercept where the force law cannot turn the UFV (attraction above the whole team's strongest
    repulsion: a straight lead point is then what geometry allows) and in condition 1 (no teammates in the
    state to build a net from). Any team size.
    """

    def __init__(self, mission: Mission, spread_deg: float = 90.0, lean_deg: float = 45.0, ring_km: float = 300.0,
                 ahead_km: float = 60.0, attack_km: float = 80.0, gap_deg: float = 240.0) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        u = mission.ufv
        self.v_s, self.v_u, self.r = mission.searchers.speed_kmh, u.speed_kmh, mission.detection.radius_km
        self.step = u.speed_kmh * mission.dt_h
        fa = u.a1 * u.dth1_km + u.b1 if u.far_field == "continuous" else u.b1
        self.law = (fa, u.a2, u.b2, u.dth2_km)
        # the net needs a UFV the team can turn, and teammates in the state (condition 2) to build it from
        self.net = fa < u.b2 * mission.searchers.count and self.sentinel.paper > OWN_SIZE
        self.spread, self.lean = math.radians(spread_deg), math.radians(lean_deg)
        self.ring, self.ahead, self.attack, self.gap = ring_km, ahead_km, attack_km, math.radians(gap_deg)

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        p, u, team = team_picture(states[..., :self.sentinel.paper], self.sentinel.scale)  # the paper's entries
        v = self.v_u * u
        attack_aim = lead_point(p[..., 0], p[..., 1], v[..., 0], v[..., 1], self.v_u, self.v_s, self.r)
        if not self.net:
            return closest_action(attack_aim, self.deltas)
        _, target = self.slots(p, u, team)
        net_aim = np.arctan2(target[..., 1], target[..., 0])
        attack = (np.linalg.norm(p, axis=-1) < self.attack) | (largest_gap(p, team) < self.gap)
        return closest_action(np.where(attack, attack_aim, net_aim), self.deltas)

    def slots(self, p: np.ndarray, u: np.ndarray, team: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The net's centre C and the host's slot (both (B, n, 2), host frame)."""
        e = destination_bearing(p, u, team, self.step, self.law)
        m = team.shape[-2]
        slot = np.linspace(-self.spread, self.spread, m) if m > 1 else np.zeros(1)
        g = team.mean(axis=-2) - p
        along = np.sum(g * e, axis=-1) - self.ring * np.cos(slot).mean()
        centre = p + np.maximum(along, self.ahead)[..., None] * e
        psi = np.arctan2(e[..., 1], e[..., 0])
        side = np.sign(e[..., 0] * g[..., 1] - e[..., 1] * g[..., 0])  # +1: the team is left of the path
        rel = team - centre[..., None, :]
        about = np.angle(np.exp(1j * (np.arctan2(rel[..., 1], rel[..., 0]) - psi[..., None])))
        rank = np.argsort(np.argsort(about, axis=-1), axis=-1)[..., 0]  # the host's place in that order
        mine = psi + slot[rank] + side * self.lean
        return centre, centre + self.ring * np.stack([np.cos(mine), np.sin(mine)], axis=-1)
