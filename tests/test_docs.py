"""The documents: every link and anchor resolves, the README stays short and its commands are CI's."""

from __future__ import annotations

import re
import subprocess
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"\]\(([^)#\s]+)(?:#([^)]*))?\)")
MENTION = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w.-]+\.md)\b")
OUTPUTS = {"table.md", "report.md"}  # written into --out folders (tools/reproduce_paper.py, aerosurv bench)


def _tracked(*patterns: str) -> list[Path]:
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True, check=True)
    return [ROOT / line for line in out.stdout.splitlines()]


def _anchors(doc: Path) -> set[str]:
    """The anchors a markdown viewer makes of a document's headings: lower case, punctuation dropped, - for space."""
    text = re.sub(r"```.*?```", "", doc.read_text(encoding="utf-8"), flags=re.S)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in re.findall(r"^#+ (.+)$", text, re.M)}


def test_markdown_links_and_their_anchors_resolve():
    broken = []
    for doc in _tracked("*.md"):
        for target, anchor in LINK.findall(doc.read_text(encoding="utf-8")):
            path = doc.parent / target
            if "://" in target:
                continue
            if not path.exists() or (anchor and path.suffix == ".md" and anchor not in _anchors(path)):
                broken.append(f"{doc.relative_to(ROOT)} -> {target}#{anchor}" if anchor else
                              f"{doc.relative_to(ROOT)} -> {target}")
    assert not broken


def test_readme_is_short_and_points_at_every_document():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 250
    linked = {target for target, _ in LINK.findall(readme)}
    assert {f"docs/{p.name}" for p in _tracked("docs/*.md") if p.parent == ROOT / "docs"} <= linked  # not outputs


def test_quick_start_is_two_commands_and_its_test_command_is_what_ci_runs():
    block = re.search(r"## Quick start\n.*?```sh\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), re.S)
    install_and_run, install_and_test = block.group(1).splitlines()
    assert install_and_run.endswith("&& .venv/bin/aerosurv run")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    test_command = install_and_test.split(" && ")[-1]
    assert ci.rstrip().splitlines()[-1] == test_command == ".venv/bin/python -m pytest"
    assert '-e ".[dev]"' in install_and_test and '-e ".[dev]"' in ci
    extras = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"])
    for used in re.findall(r"\.\[([\w,]+)\]", block.group(1) + ci):
        assert set(used.split(",")) <= extras, used


def test_every_results_table_says_the_command_that_measured_it():
    sections = re.split(r"^## ", (ROOT / "docs" / "results.md").read_text(encoding="utf-8"), flags=re.M)[1:]
    tables = [s for s in sections if "\n|---" in s]
    assert len(tables) >= 5
    for section in tables:
        assert "Command: `" in section or "| command |" in section, section.splitlines()[0]


def test_documents_named_in_code_and_presets_exist():
    """A markdown file named in code, tools, presets or CI is a path from the repository root or a file in docs/."""
    missing = []
    for path in _tracked("*.py", "*.yaml", ".ci/*"):
        for name in MENTION.findall(path.read_text(encoding="utf-8")):
            if name not in OUTPUTS and not ((ROOT / name).exists() or (ROOT / "docs" / name).exists()):
                missing.append(f"{path.relative_to(ROOT)}: {name}")
    assert not missing
