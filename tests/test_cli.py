"""The `aerosurv` command as a user types it: JSON last line, exit codes, clear errors, pictures."""

from __future__ import annotations

import json

import pytest

from aerosurv_fdm.cli import main


def _json_tail(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("policy", ["random", "pursuit", "intercept"])
def test_evaluate_json_contract(capsys, policy):
    assert main(["evaluate", "smoke", "--policy", policy, "--episodes", "300", "--seed", "2", "--json",
                 "--quiet"]) == 0
    r = _json_tail(capsys.readouterr().out)
    assert r["episodes"] == 300
    rates = [r[k] for k in ("success_rate", "reached_rate", "escaped_rate", "timeout_rate")]
    assert all(0 <= x <= 1 for x in rates) and sum(rates) == pytest.approx(1.0)
    assert r["mean_steps"] > 0 and r["wall_s"] >= 0


def test_evaluate_is_deterministic_per_seed(capsys):
    args = ["evaluate", "smoke", "--policy", "random", "--episodes", "400", "--json", "--quiet"]
    runs = []
    for seed in ("1", "1", "2"):
        main(args + ["--seed", seed])
        r = _json_tail(capsys.readouterr().out)
        runs.append((r["success_rate"], r["reached_rate"], r["mean_steps"]))
    assert runs[0] == runs[1] and runs[0] != runs[2]


def test_set_override_reaches_the_world(capsys):
    base = ["evaluate", "smoke", "--policy", "pursuit", "--episodes", "500", "--json", "--quiet"]
    main(base)
    a = _json_tail(capsys.readouterr().out)
    main(base + ["--set", "detection.radius_km=100"])
    b = _json_tail(capsys.readouterr().out)
    assert b["success_rate"] > a["success_rate"]


def test_bad_mission_exits_2_with_a_located_message(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("searchers:\n  count: 0\n")
    assert main(["evaluate", str(bad), "--policy", "random", "--episodes", "5"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:2" in err and "searchers.count" in err and "Traceback" not in err


def test_unknown_policy_is_a_clear_error(capsys):
    assert main(["evaluate", "smoke", "--policy", "nonsense", "--episodes", "5"]) == 2
    assert "not a baseline" in capsys.readouterr().err


def test_plot_episodes_writes_pngs(tmp_path, capsys):
    assert main(["evaluate", "smoke", "--policy", "pursuit", "--episodes", "20", "--plot-episodes", "2",
                 "--out", str(tmp_path), "--json", "--quiet"]) == 0
    plots = _json_tail(capsys.readouterr().out)["plots"]
    assert len(plots) == 2
    for p in plots:
        assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_check_prints_the_resolved_mission(capsys):
    assert main(["check", "paper-cond3"]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "radius_km: 200" in out and "b1: 210" in out
