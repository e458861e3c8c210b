"""The README's results table is the one the committed bench run (docs/results/bench.json) produces."""

from __future__ import annotations

import json
from pathlib import Path

from support.tools import load_tool

from aerosurv_fdm import api
from aerosurv_fdm.bench import report

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"


def test_the_readme_table_is_what_the_committed_bench_json_produces():
    bench = json.loads((RESULTS / "bench.json").read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert load_tool("leaderboard").between(readme) == api.leaderboard(bench)
    assert (RESULTS / "report.md").read_text(encoding="utf-8") == report.markdown(bench)


def test_the_committed_bench_is_the_headline_suite_with_baselines_and_shipped_teams_on_three_seeds():
    bench = json.loads((RESULTS / "bench.json").read_text(encoding="utf-8"))
    assert bench["suite"] == "headline" and len(bench["seeds"]) >= 3
    assert {"random", "pursuit", "intercept", "encircle"} <= set(bench["policies"])
    assert {team["policy"] for team in api.pretrained_teams()} <= set(bench["policies"])
    assert len(bench["rows"]) == len(bench["policies"]) * len(bench["seeds"]) * len(bench["scenarios"])
    assert all(r["commit"] and not r["commit"].endswith("-dirty") for r in bench["rows"] if r["applicable"])


def test_rewrite_replaces_only_the_text_between_the_markers():
    tool = load_tool("leaderboard")
    text = f"a\n{tool.START}\nold\n{tool.END}\nb\n"
    assert tool.rewrite(text, "new") == f"a\n{tool.START}\nnew\n{tool.END}\nb\n"
    assert tool.between(tool.rewrite(text, "x\ny")) == "x\ny"
