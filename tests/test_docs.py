"""Every document the repository's files point at is in the repository."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")
MENTION = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w.-]+\.md)\b")
OUTPUTS = {"table.md"}  # written by tools/reproduce_paper.py into its --out folder, not a document


def _tracked(*patterns: str) -> list[Path]:
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True, check=True)
    return [ROOT / line for line in out.stdout.splitlines()]


def test_markdown_links_resolve():
    broken = []
    for doc in _tracked("*.md"):
        for target in LINK.findall(doc.read_text(encoding="utf-8")):
            if "://" not in target and not (doc.parent / target).exists():
                broken.append(f"{doc.relative_to(ROOT)} -> {target}")
    assert not broken


def test_documents_named_in_code_and_presets_exist():
    """A markdown file named in code, tools, presets or CI is a path from the repository root or a file in docs/."""
    missing = []
    for path in _tracked("*.py", "*.yaml", ".ci/*"):
        for name in MENTION.findall(path.read_text(encoding="utf-8")):
            if name not in OUTPUTS and not ((ROOT / name).exists() or (ROOT / "docs" / name).exists()):
                missing.append(f"{path.relative_to(ROOT)}: {name}")
    assert not missing
