"""encircle: the destination read back from the force law, one plan for the whole team, intercept where no net
can work, any team size, and a net that catches an evading UFV that intercept cannot."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aerosurv_fdm.cli import main
from aerosurv_fdm.mission import load
from aerosurv_fdm.policies.baselines import InterceptPolicy
from aerosurv_fdm.policies.encircle import EncirclePolicy, destination_bearing, largest_gap, repulsion, team_picture
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

LAW = (30.0, -0.3, 60.0, 200.0)  # continuous far field: |F_a| = 30, repulsion 60 - 0.3 d within 200 km


def _heading_after(p: np.ndarray, dest_dir: np.ndarray, team: np.ndarray, step: float) -> np.ndarray:
    """The heading a force-law UFV now at p flies: F_a + F_r at its previous position (a fixed point)."""
    u = dest_dir.copy()
    for _ in range(100):
        f = LAW[0] * dest_dir + repulsion(p - step * u, team, LAW)
        u = f / np.linalg.norm(f, axis=-1, keepdims=True)
    return u


def test_destination_read_back_through_a_strong_repulsion():
    p = np.array([[[120.0, 40.0]]])
    team = np.array([[[[0.0, 0.0], [-30.0, -60.0], [200.0, 300.0]]]])
    truth = np.array([[[np.cos(np.radians(150)), np.sin(np.radians(150))]]])
    u = _heading_after(p, truth, team, 45.0)
    assert np.degrees(np.arccos(np.clip(np.sum(u * truth), -1, 1))) > 20  # the heading alone is far off
    assert destination_bearing(p, u, team, 45.0, LAW) == pytest.approx(truth, abs=1e-6)


def test_no_searcher_in_range_keeps_the_heading():
    p, u = np.array([[[500.0, 0.0]]]), np.array([[[0.0, 1.0]]])
    team = np.zeros((1, 1, 3, 2))
    assert destination_bearing(p, u, team, 45.0, LAW) == pytest.approx(u)


def test_largest_gap_tells_inside_from_outside():
    team = np.array([[[[100.0, 0.0], [-50.0, 87.0], [-50.0, -87.0]]]])
    assert largest_gap(np.array([[[0.0, 0.0]]]), team)[0, 0] == pytest.approx(2 * np.pi / 3, abs=0.01)
    assert largest_gap(np.array([[[400.0, 0.0]]]), team)[0, 0] > np.pi * 1.8


def _truth_after(mission, steps: int, policy):
    world = KinematicWorld(mission)
    truth = world.reset(draw_episodes(rng(7, "episodes"), 200))
    sentinel = Sentinel.for_mission(mission)
    for _ in range(steps):
        truth = world.step(policy.act(sentinel.observe(truth), None))
    return truth, sentinel


def test_every_searcher_computes_the_same_net():
    mission = load("paper-calibrated-cond2")
    policy = EncirclePolicy(mission)
    truth, sentinel = _truth_after(mission, 2, policy)
    live = truth.running
    states = sentinel.observe(truth)
    p, u, team = team_picture(states, sentinel.scale)
    _, local = policy.slots(p, u, team)  # each host's own slot, in its frame
    h = truth.searcher_heading
    world = truth.searcher_xy + np.stack([np.cos(h) * local[..., 0] - np.sin(h) * local[..., 1],
                                          np.sin(h) * local[..., 0] + np.cos(h) * local[..., 1]], axis=-1)
    spread = np.linalg.norm(world[:, :, None] - world[:, None, :], axis=-1)[live]
    off_diagonal = spread[:, ~np.eye(3, dtype=bool)]
    assert np.median(off_diagonal.min(axis=1)) > 200  # three different slots: nobody flies to another's place


def test_printed_law_and_condition_1_fly_intercept():
    for name in ("paper-cond2", "paper-calibrated-cond1"):
        mission = load(name)
        states = Sentinel.for_mission(mission).observe(_truth_after(mission, 1, InterceptPolicy(mission))[0])
        assert (EncirclePolicy(mission).act(states, None) == InterceptPolicy(mission).act(states, None)).all()


@pytest.mark.parametrize("count", [1, 2, 5])
def test_any_team_size(count):
    mission = load("paper-calibrated-cond2", (f"searchers.count={count}",))
    truth, _ = _truth_after(mission, 30, EncirclePolicy(mission))
    assert truth.outcome.shape == (200,) and truth.outcome.min() >= 0


def test_the_net_catches_what_intercept_cannot(capsys):
    rates = {}
    for policy in ("intercept", "encircle"):
        assert main(["evaluate", "paper-calibrated-cond2", "--policy", policy, "--episodes", "600", "--seed", "3",
                     "--json", "--quiet"]) == 0
        rates[policy] = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["success_rate"]
    assert rates["intercept"] < 0.05 and rates["encircle"] > 0.40


def test_resolves_by_name():
    assert isinstance(make_policy("encircle", load("quickstart")), EncirclePolicy)
