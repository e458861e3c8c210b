"""Mission files: presets load, and every kind of bad input names file, line, field and expectation."""

from __future__ import annotations

from pathlib import Path

import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mission import MissionError

PRESETS = sorted(p.stem for p in mission_mod.MISSIONS_DIR.glob("*.yaml"))


@pytest.mark.parametrize("name", PRESETS)
def test_every_shipped_mission_loads_and_round_trips(name):
    m = mission_mod.load(name)
    assert mission_mod.loads(mission_mod.dumps(m)) == m


def test_paper_presets_pin_the_paper_rule_and_the_rest_are_physical():
    for name in PRESETS:
        rule = mission_mod.load(name).detection.rule
        assert rule == ("paper" if name.startswith("paper") else "simultaneous"), name


def test_paper_defaults_are_pinned():
    m = mission_mod.load("paper-cond2")
    assert (m.area.radius_km, m.searchers.count, m.searchers.speed_kmh, m.ufv.speed_kmh) == (300, 3, 300, 450)
    assert (m.ufv.a1, m.ufv.b1, m.ufv.dth1_km, m.ufv.a2, m.ufv.b2, m.ufv.dth2_km) == (-6, 210, 30, -0.3, 60, 200)
    assert m.actions.deltas_deg == (-90, -45, 0, 45, 90)
    assert (m.detection.radius_km, m.failures.t_max, m.reward.r, m.learner.gamma) == (50, 50, 1, 0.9)
    assert (m.learner.sigma, m.learner.temperature, m.state.distance_scale_km) == (0.142, 90, 600)
    assert [(s.radius_km, s.episodes) for s in mission_mod.load("paper-cond3").stages] == [(200, 1000), (300, 19000)]


BAD = [
    ("unknown key", "ufv:\n  speed_kmh: 450\n  bb1: 3\n", 3, "ufv.bb1", "did you mean 'b1'"),
    ("unknown section", "serchers: {count: 3}\n", 1, "serchers", "did you mean 'searchers'"),
    ("wrong type", "searchers:\n  count: three\n", 2, "searchers.count", "expected an integer"),
    ("float for int", "searchers:\n  count: 2.5\n", 2, "searchers.count", "expected an integer"),
    ("bool for number", "area: {radius_km: true}\n", 1, "area.radius_km", "expected a number"),
    ("negative speed", "name: x\nsearchers:\n  speed_kmh: -300\n", 3, "searchers.speed_kmh", "> 0.0"),
    ("zero searchers", "searchers:\n  count: 0\n", 2, "searchers.count", ">= 1"),
    ("detection > area", "area: {radius_km: 300}\ndetection:\n  radius_km: 400\n", 3, "detection.radius_km",
     "smaller than area.radius_km"),
    ("bad choice", "ufv:\n  far_field: continous\n", 2, "ufv.far_field", "did you mean 'continuous'"),
    ("bad condition", "state: {condition: 3}\n", 1, "state.condition", "one of [1, 2]"),
    ("duplicate key", "seed: 1\nseed: 2\n", 2, "seed", "appears twice"),
    ("seed beyond training seeds", "name: x\nseed: 4294967296\n", 2, "seed", "integer in [0, 2**32)"),
    ("positions mismatch", "searchers:\n  count: 3\n  positions_km: [[0, 0], [1, 1]]\n", 3,
     "searchers.positions_km", "2 entries for 3 searchers"),
    ("position not a pair", "searchers:\n  positions_km: [[0, 0, 0], [1, 1], [2, 2]]\n", 2,
     "searchers.positions_km.0", "list of 2 numbers"),
    ("all failures off", "failures:\n  reached: false\n  escaped: false\n  timeout: false\n", 1, "failures",
     "never end"),
    ("curriculum too small", "training:\n  curriculum:\n    - {radius_km: 40, episodes: 10}\n", 3,
     "training.curriculum.0.radius_km", "must exceed"),
    ("section not a mapping", "ufv: 450\n", 1, "ufv", "expected a mapping"),
    ("schema version", "schema_version: 2\n", 1, "schema_version", "one of [1]"),
    ("NaN", "ufv: {b1: .nan}\n", 1, "ufv.b1", "NaN"),
    ("bad detection rule", "detection:\n  rule: simultanous\n", 2, "detection.rule",
     "did you mean 'simultaneous'"),
    ("old jsbsim.detection_rule", "jsbsim:\n  rate_hz: 20\n  detection_rule: along_flight\n", 3,
     "jsbsim.detection_rule", "replaced by 'detection.rule' (along_flight -> simultaneous"),
    ("swept with simultaneous", "detection: {rule: simultaneous, mode: swept}\n", 1, "detection.mode",
     "paper-rule option"),
    ("paper option with simultaneous", "detection:\n  after_searcher_move: false\n", 2,
     "detection.after_searcher_move", "paper-rule option"),
]


@pytest.mark.parametrize("label, text, line, field, expected", BAD, ids=[b[0] for b in BAD])
def test_bad_mission_names_file_line_field_and_expectation(tmp_path, label, text, line, field, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(MissionError) as err:
        mission_mod.load(path)
    msg = str(err.value)
    assert f"{path}:{line}:" in msg, msg
    assert f"'{field}'" in msg and expected in msg, msg


def test_bad_yaml_syntax_gives_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nufv:\n  speed_kmh: [450\n  b1: 3\n")
    with pytest.raises(MissionError, match=rf"{path}:\d+: not valid YAML"):
        mission_mod.load(path)


def test_top_level_must_be_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(MissionError, match="must be a mapping"):
        mission_mod.load(path)


def test_missing_file_lists_presets():
    with pytest.raises(MissionError, match="no such mission file .*paper-cond1"):
        mission_mod.load(Path("nope.yaml"))


def test_set_overrides_and_their_errors():
    m = mission_mod.load("paper-cond2", ("ufv.far_field=continuous", "searchers.count=4"))
    assert m.ufv.far_field == "continuous" and m.searchers.count == 4
    with pytest.raises(MissionError, match=r"--set ufv\.speed_kmh: field 'ufv\.speed_kmh'"):
        mission_mod.load("paper-cond2", ("ufv.speed_kmh=-1",))
    with pytest.raises(MissionError, match="expected key.sub=value"):
        mission_mod.load("paper-cond2", ("ufv.speed_kmh",))
    with pytest.raises(MissionError, match="unknown key"):
        mission_mod.load("paper-cond2", ("ufv.nope=1",))
