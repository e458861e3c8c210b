"""`state.observation: rich`: the paper's entries unchanged, then teammates' headings, place, time, track age."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from aerosurv_fdm import api
from aerosurv_fdm.mission import MissionError
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import AGE_CAP, CENTRE_BEARING, CENTRE_DISTANCE, ELAPSED, TRACK_AGE, Sentinel, state_size
from aerosurv_fdm.storage import mission_hash
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

RICH = ("state.observation=rich",)


def _angle01(a: float) -> float:
    return (math.remainder(a, 2 * math.pi) + math.pi) / (2 * math.pi) % 1.0


def test_state_sizes_grow_by_the_teammates_and_four():
    assert state_size(1, 3, "rich") == 3 + 4 and state_size(2, 3, "rich") == 7 + 2 + 4
    assert state_size(2, 5, "rich") == 11 + 4 + 4 and state_size(2, 1, "rich") == 3 + 4
    assert state_size(2, 3) == state_size(2, 3, "paper") == 7


def test_rich_entries_by_hand(placed_world):
    _, tr = placed_world(searcher_xy=np.array([[[0.0, 0.0], [0.0, 150.0], [-120.0, 0.0]]]),
                         searcher_heading=np.array([[0.0, math.pi / 2, math.pi]]), ufv_xy=np.array([[300.0, 300.0]]))
    tr.t[0] = 10
    s = Sentinel(2, 3, 600.0, observation="rich", t_max=50).observe(tr)[0]
    # host 1 at (0, 150) heading north: teammates 2 (heading west, +90 deg) then 0 (heading east, -90 deg)
    mates, extra = s[1, 7:9], s[1, 9:]
    np.testing.assert_allclose(mates, [0.75, 0.25], atol=1e-12)
    assert extra[CENTRE_DISTANCE] == pytest.approx(150 / tr.radius_km)
    assert extra[CENTRE_BEARING] == pytest.approx(0.0)  # the centre is straight behind: -pi maps to 0
    assert extra[ELAPSED] == pytest.approx(10 / 50) and extra[TRACK_AGE] == 0.0  # the neutral radar is the truth
    # host 2 at (-120, 0) heading west: the centre is behind it too; host 0 sits on the centre
    assert s[2, 7 + 2 + CENTRE_BEARING] == pytest.approx(0.0) and s[0, 7 + 2 + CENTRE_DISTANCE] == 0.0
    np.testing.assert_allclose(s[2, 7:9], [_angle01(0.0 - math.pi), _angle01(math.pi / 2 - math.pi)], atol=1e-12)


def test_the_paper_entries_stay_the_paper_state(placed_world):
    _, tr = placed_world(searcher_xy=np.array([[[0.0, 0.0], [0.0, 900.0], [-120.0, 0.0]]]),
                         searcher_heading=np.array([[0.0, 3.0, -2.0]]), ufv_xy=np.array([[300.0, -20.0]]))
    tr.t[0] = 80  # beyond t_max: the time entry clips at 1, as the far searcher's distance does
    for condition, paper in ((1, 3), (2, 7)):
        rich = Sentinel(condition, 3, 600.0, observation="rich", t_max=50).observe(tr)
        np.testing.assert_array_equal(rich[..., :paper], Sentinel(condition, 3, 600.0).observe(tr))
        assert rich.shape[-1] == state_size(condition, 3, "rich") and ((rich >= 0) & (rich <= 1)).all()
        assert rich[0, 1, -4 + CENTRE_DISTANCE] == 1.0 and (rich[0, :, -4 + ELAPSED] == 1.0).all()


def test_a_lost_teammate_reads_the_same_heading_and_a_lost_searcher_zeros(placed_world):
    _, tr = placed_world(searcher_heading=np.array([[0.0, 1.0, 2.0]]))
    tr.searcher_alive[0, 1] = False
    s = Sentinel(2, 3, 600.0, observation="rich").observe(tr)[0]
    np.testing.assert_array_equal(s[1], 0.0)
    assert s[0, 7] == 0.5 and s[2, 8] == 0.5  # 1 is 0's first teammate and 2's second
    assert s[0, 8] == pytest.approx(_angle01(2.0)) and s[2, 7] == pytest.approx(_angle01(-2.0))


@pytest.mark.parametrize("sensing, ages", [
    ((), [0] * 7),
    (("sensing.radar_period_steps=3",), [0, 1, 2, 0, 1, 2, 0]),
    (("sensing.radar_latency_steps=2",), [0, 1, 2, 2, 2, 2, 2]),
    (("sensing.radar_period_steps=2", "sensing.radar_latency_steps=1"), [0, 1, 1, 2, 1, 2, 1]),
])
def test_the_track_age_counts_steps_since_the_reported_truth(make_mission, sensing, ages):
    m = make_mission("searchers: {speed_kmh: 1}\nufv: {speed_kmh: 1}\nfailures: {t_max: 50}", (*RICH, *sensing))
    world, sentinel = KinematicWorld(m), Sentinel.for_mission(m)
    truth = world.reset(draw_episodes(rng(3, "episodes"), 2, 3))
    seen = []
    for _ in ages:
        seen.append(sentinel.observe(truth)[:, :, -4 + TRACK_AGE])
        truth = world.step(np.full((2, 3), 2))
    np.testing.assert_allclose(np.array(seen), np.array(ages, float)[:, None, None] / AGE_CAP * np.ones((1, 2, 3)))


def test_a_missed_scan_ages_the_track(make_mission):
    m = make_mission("searchers: {speed_kmh: 1}\nufv: {speed_kmh: 1}", (*RICH, "sensing.radar_pd=0.3"))
    world, sentinel = KinematicWorld(m), Sentinel.for_mission(m)
    truth = world.reset(draw_episodes(rng(3, "episodes"), 50, 3))
    ages = []
    for _ in range(15):
        ages.append(sentinel.observe(truth)[:, 0, -4 + TRACK_AGE] * AGE_CAP)
        truth = world.step(np.full((50, 3), 2))
    ages = np.round(np.array(ages))
    grew = ages[1:] == ages[:-1] + 1
    assert ((ages[1:] == 0) | grew | (ages[1:] == AGE_CAP)).all() and grew.any() and (ages[1:] == 0).any()
    assert ages.max() == AGE_CAP  # 0.7^10 of the rows go 10 scans without a report: it saturates


def test_the_paper_mission_hashes_as_before_and_rich_differs():
    """A paper mission's hash leaves the new field out, as missions were hashed before it existed: runs and
    cards made then still match."""
    paper, rich = api.load_mission("quickstart"), api.load_mission("quickstart", RICH)
    data = paper.to_dict()
    del data["state"]["observation"]
    before = hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()
    assert mission_hash(paper) == before and mission_hash(rich) != before


@pytest.mark.parametrize("policy", ["random", "pursuit", "intercept", "encircle"])
@pytest.mark.parametrize("mission", ["quickstart", "paper-cond1", "paper-cond2"])
def test_the_rules_play_a_rich_mission_as_the_paper_one(policy, mission):
    """They read the paper's entries only: the same episodes, outcome for outcome."""
    kw = {"episodes": 300, "seed": 11, "record": 0}
    paper = api.evaluate_policy(api.load_mission(mission), policy, **kw)
    rich = api.evaluate_policy(api.load_mission(mission, RICH), policy, **kw)
    np.testing.assert_array_equal(rich.outcomes, paper.outcomes)
    np.testing.assert_array_equal(rich.steps, paper.steps)


def test_psev_refuses_the_rich_observation_naming_the_field():
    from aerosurv_fdm.learn.rbf import RbfGrid

    with pytest.raises(MissionError, match=r"field 'state.observation': PSw/EV reads the paper's state only"):
        RbfGrid.from_mission(api.load_mission("paper-cond2", RICH))


class _Recording:
    """Intercept, keeping every state it was shown."""

    def __init__(self, mission) -> None:
        self.rule, self.states = make_policy("intercept", mission), []

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        self.states.append(states.copy())
        return self.rule.act(states, uniforms)


def test_a_mavlink_pilot_sees_the_rich_state_direct_mode_sees():
    """The pilot rebuilds the truth from telemetry: its rich entries (place in the area included) match."""
    from aerosurv_fdm.mavlink.session import FlyOptions, fly

    mission = api.load_mission("paper-cond2", RICH)
    seen = {}
    for guidance in ("direct", "mavlink"):
        policy = _Recording(mission)
        fly(mission, policy, FlyOptions(guidance=guidance), 2, seed=3)
        seen[guidance] = np.concatenate(policy.states)
    assert seen["direct"].shape == seen["mavlink"].shape and (seen["direct"][..., 9 + CENTRE_DISTANCE] < 1).all()
    gap = np.abs(seen["mavlink"] - seen["direct"])
    angles = [1, 2, 4, 6, 7, 8, 9 + CENTRE_BEARING]  # in [0, 1) around the circle: 0.99999 is next to 0
    gap[..., angles] = np.minimum(gap[..., angles], 1 - gap[..., angles])
    assert gap.max() < 1e-4  # the quantisation of the MAVLink fields


def test_a_rich_team_can_train_across_the_scenario_presets():
    """The observation is how the team reads the state, not physics: every sub-mission reads it."""
    from aerosurv_fdm.scenarios import sub_missions

    subs = sub_missions(api.load_mission("scenarios/all-weather-training", RICH))
    assert len(subs) > 1 and {m.state.observation for _, m in subs} == {"rich"}
    with pytest.raises(MissionError, match="other physics"):
        api.load_mission("scenarios/all-weather-training", (*RICH, "state.condition=1"))
