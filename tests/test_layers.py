"""The layers of the package, read statically: no import circle, and commands that are a thin face over the API.

Why: a circle makes the import order matter and hides which module owns a rule; a command that reaches into
world/, learn/ or mavlink/ does library work that Python users cannot call. Every import counts here, also
those inside functions and under TYPE_CHECKING: each says that one module depends on another.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "aerosurv_fdm"
ALLOWED = {"aerosurv_fdm.api", "aerosurv_fdm.results", "aerosurv_fdm.errors", "aerosurv_fdm.progress"}
THIN = tuple(sorted(p.stem for p in (Path(__file__).parent.parent / "aerosurv_fdm" / "commands").glob("*.py")
                    if p.stem != "__init__"))


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def imports(name: str) -> set[str]:
    """The aerosurv_fdm modules `name` imports anywhere in its source (`from pkg import mod` names the module)."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join([*package.split(".")[:len(package.split(".")) - node.level + 1], *filter(None, [base])])
            found |= {f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names}
    return {m for m in found if m in MODULES and m != name}


def circles(graph: dict[str, set[str]]) -> set[frozenset[str]]:
    """Every strongly connected group of more than one module (Tarjan's algorithm) of an import graph."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: set[frozenset[str]] = set()

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = set()
            while True:
                w = stack.pop()
                group.add(w)
                if w == v:
                    break
            if len(group) > 1:
                out.add(frozenset(group))

    for name in graph:
        if name not in index:
            visit(name)
    return out


def test_the_reader_sees_imports_of_every_form():
    assert "aerosurv_fdm.world.base" in imports("aerosurv_fdm.results")  # from x.y import Name
    assert "aerosurv_fdm.mission" in imports("aerosurv_fdm.api.missions")  # from pkg import module
    assert "aerosurv_fdm.plots" in imports("aerosurv_fdm.api.evaluation")  # inside a function
    assert "aerosurv_fdm.pipeline" in imports("aerosurv_fdm.api.training")  # under TYPE_CHECKING


def test_the_circle_finder_finds_a_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a", "e"}, "d": {"a"}, "e": set(), "f": {"g"}, "g": {"f"}}
    assert circles(graph) == {frozenset("abc"), frozenset("fg")}


def test_no_import_circle():
    found = circles({name: imports(name) for name in MODULES})
    assert not found, sorted(map(sorted, found))


@pytest.mark.parametrize("command", THIN)
def test_command_imports_only_the_api(command):
    name = f"aerosurv_fdm.commands.{command}"
    outside = {m for m in imports(name) if m not in ALLOWED and not m.startswith("aerosurv_fdm.commands")}
    assert outside == set(), f"{name} imports {sorted(outside)}: make what it needs a function of api.py"
