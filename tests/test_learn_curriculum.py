"""Transfer learning as stages: chunking at stage and block ends, E restarting, W carried over."""

from __future__ import annotations

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.learn import curriculum
from aerosurv_fdm.learn.psev import Tables
from aerosurv_fdm.learn.trainer import Trainer
from aerosurv_fdm.mission import StageConfig

PLAN = (StageConfig(200.0, 150), StageConfig(300.0, 250), StageConfig(400.0, 100))


def test_chunks_split_at_blocks_and_stages():
    chunks = curriculum.chunks(PLAN, 100)
    got = [(c.start, c.stop, c.stage, c.block, c.new_stage, c.ends_block) for c in chunks]
    assert got == [(0, 100, 0, 0, False, True), (100, 150, 0, 1, False, False), (150, 200, 1, 1, True, True),
                   (200, 300, 1, 2, False, True), (300, 400, 1, 3, False, True), (400, 500, 2, 4, True, True)]
    resumed = curriculum.chunks(PLAN, 100, first=200)
    assert [c.start for c in resumed] == [200, 300, 400] and resumed[-1].new_stage


def test_episode_count_cuts_or_extends_the_last_stage(make_mission):
    cond3 = mission_mod.load("paper-cond3")
    assert [(s.radius_km, s.episodes) for s in cond3.stages] == [(200.0, 1000), (300.0, 19000)]
    assert [s.episodes for s in curriculum.stages(cond3, 500)] == [500]
    assert [s.episodes for s in curriculum.stages(cond3, 3000)] == [1000, 2000]
    assert [s.episodes for s in curriculum.stages(cond3, 30000)] == [1000, 29000]
    plain = make_mission("training: {episodes: 7}")
    assert [(s.radius_km, s.episodes) for s in curriculum.stages(plain)] == [(300.0, 7)]


def test_training_switches_stage_restarts_E_and_keeps_W(tmp_path, monkeypatch):
    mission = mission_mod.load("smoke")  # 100 episodes at 200 km, then 200 at 300 km, blocks of 100
    resets = []
    original = Tables.reset_expected

    def spy(self):
        resets.append((len(self.log.parts), int(self.e_cnt.sum()), self.w.copy()))
        original(self)

    monkeypatch.setattr(Tables, "reset_expected", spy)
    trainer = Trainer(mission, tmp_path / "run")
    summary = trainer.run()
    assert summary.episodes == 300 and len(summary.block_success) == 3
    assert len(resets) == 1
    chunks_done, e_before, w_before = resets[0]
    assert chunks_done == 1 and e_before > 0  # after stage 1's only chunk, E had been used
    assert np.abs(w_before).sum() > 0  # ... and W, which carries on into stage 2
    rows = (tmp_path / "run" / "metrics.csv").read_text().splitlines()
    assert [r.split(",")[3] for r in rows[1:]] == ["200.0", "300.0", "300.0"]
