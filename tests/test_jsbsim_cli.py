"""`aerosurv evaluate --backend jsbsim` and `aerosurv fly`: JSON keys, flight logs and pictures."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from support.cli import json_tail

from aerosurv_fdm.cli import main

SHORT = ["--set", "failures.t_max=1"]  # one decision step per episode keeps these tests quick


def run_json(capsys: pytest.CaptureFixture, argv: list[str]) -> dict:
    assert main(argv) == 0
    return json_tail(capsys.readouterr().out)


def test_evaluate_jsbsim_has_the_kinematic_keys_plus_realtime_factor(capsys: pytest.CaptureFixture) -> None:
    common = ["evaluate", "smoke", "--policy", "pursuit", "--episodes", "2", "--seed", "3", "--json",
              "--quiet", *SHORT]
    kin = run_json(capsys, common)
    jsb = run_json(capsys, [*common, "--backend", "jsbsim"])
    assert set(jsb) == set(kin) | {"realtime_factor"}
    assert jsb["backend"] == "jsbsim" and jsb["episodes"] == 2
    flown_s = 2 * 360.0  # 2 episodes of one 0.1 h step: the simulated time, a count, not a clock reading
    assert jsb["realtime_factor"] == pytest.approx(flown_s / jsb["wall_s"], rel=1e-3, abs=0.1)


def test_fly_writes_a_log_per_searcher_and_a_picture(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    out = run_json(capsys, ["fly", "smoke", "--policy", "pursuit", "--episodes", "1", "--seed", "3",
                            "--out", str(tmp_path), "--json", *SHORT])
    files = [Path(f) for f in out["episodes"][0]["files"]]
    assert [f.suffix for f in files] == [".csv"] * 3 + [".png"]
    assert all(f.is_file() and f.stat().st_size > 0 for f in files)
    with files[0].open() as f:
        rows = list(csv.DictReader(f))
    assert {"t_s", "lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg"} <= set(rows[0])
    t = np.array([float(r["t_s"]) for r in rows])
    alt = np.array([float(r["alt_m"]) for r in rows])
    assert t[0] == 0.0 and np.all(np.diff(t) == 1.0) and t[-1] == 360.0  # 1 Hz over one 0.1 h step
    assert np.abs(alt - 4000.0).max() < 15.0
