"""The wheel carries every package and the shipped data; extras and bounds as documented (.ci/run installs it)."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.errors import EXTRAS, missing_extra, require
from aerosurv_fdm.resources import DATA_PACKAGES, data_dir
from aerosurv_fdm.world.jsbsim.fdm import AircraftSpec

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_folder_has_an_init_and_is_shipped():
    folders = {p.parent for p in (ROOT / "aerosurv_fdm").rglob("*.py") if "__pycache__" not in p.parts}
    assert all((f / "__init__.py").is_file() for f in folders), sorted(str(f) for f in folders)
    code = {".".join(f.relative_to(ROOT).parts) for f in folders}
    data = {f"aerosurv_fdm.{name}" for name in DATA_PACKAGES}
    assert set(_pyproject()["packages"]) == code | data


def test_data_packages_map_onto_the_top_level_folders():
    setup = _pyproject()
    for name in DATA_PACKAGES:
        assert setup["package-dir"][f"aerosurv_fdm.{name}"] == name
        assert data_dir(name).resolve() == (ROOT / name).resolve()
        shipped = {p.name for pattern in setup["package-data"][f"aerosurv_fdm.{name}"]
                   for p in (ROOT / name).glob(pattern)}
        assert shipped >= {p.name for p in (ROOT / name).glob("*.yaml")}


def test_presets_and_aircraft_load_by_name():
    assert mission_mod.load("paper-cond2").name == "paper-cond2"
    assert AircraftSpec.load("ov10").model == "OV10"


def _project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _names(requirements: list[str]) -> set[str]:
    return {re.split(r"[\[<>=!~; ]", r, maxsplit=1)[0].lower() for r in requirements}


def test_each_optional_package_is_in_the_extra_its_message_names():
    project = _project()
    extras = project["optional-dependencies"]
    for package, extra in EXTRAS.items():
        assert package in _names(extras[extra]), (package, extra)
    assert not _names(project["dependencies"]) & set(EXTRAS), "the library must not need an optional package"
    dev = next(r for r in extras["dev"] if r.startswith("aerosurv_fdm["))
    assert set(dev[dev.index("[") + 1 : dev.index("]")].split(",")) == set(extras) - {"dev"}


def test_python_versions_and_protocol_packages_are_bounded():
    project = _project()
    assert project["requires-python"] == ">=3.11,<3.14"
    assert {c.rsplit(" :: ", 1)[1] for c in project["classifiers"] if "Python :: 3." in c} == {"3.11", "3.12", "3.13"}
    every = project["dependencies"] + [r for rs in project["optional-dependencies"].values() for r in rs]
    bounded = {name: r for r in every for name in _names([r])}
    for name in ("pymavlink", "mavproxy", "pettingzoo", "gymnasium", "ray", "torch", "jsbsim"):
        assert "<" in bounded[name], bounded[name]
    assert "torch>=2.13.0,<2.14" in every


def _cli_without(tmp_path: Path, blocked: tuple[str, ...], *argv: str) -> subprocess.CompletedProcess:
    """The CLI in a fresh process in which importing any of `blocked` fails, as where it is not installed."""
    code = ("import sys\n"
            f"sys.modules.update(dict.fromkeys({list(blocked)!r}))\n"
            "from aerosurv_fdm.cli import main\n"
            f"sys.exit(main({list(argv)!r}))\n")
    return subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


@pytest.mark.parametrize("package, argv", [
    ("jsbsim", ("evaluate", "smoke", "--backend", "jsbsim", "--policy", "pursuit", "--episodes", "1")),
    ("torch", ("train", "smoke", "--learner", "mappo", "--episodes", "128")),
    ("ray", ("evaluate", "smoke", "--policy", "random", "--episodes", "10", "--workers", "2")),
])
def test_a_missing_optional_package_is_one_line_naming_its_extra(tmp_path, package, argv):
    done = _cli_without(tmp_path, (package,), *argv, "--quiet")
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert f"pip install 'aerosurv_fdm[{EXTRAS[package]}]'" in done.stderr, done.stderr


def test_the_library_alone_checks_evaluates_and_trains_psev(tmp_path):
    blocked = tuple(EXTRAS)
    assert _cli_without(tmp_path, blocked, "check", "smoke").returncode == 0
    for argv in (("evaluate", "smoke", "--policy", "pursuit", "--episodes", "100"),
                 ("train", "smoke", "--learner", "psev", "--out", str(tmp_path / "run"))):
        done = _cli_without(tmp_path, blocked, *argv, "--quiet")
        assert done.returncode == 0, done.stderr


def test_the_env_without_pettingzoo_names_its_extra_and_is_an_import_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "pettingzoo", None)  # `import pettingzoo` fails as where it is not installed
    monkeypatch.delitem(sys.modules, "aerosurv_fdm.env", raising=False)
    with pytest.raises(ImportError, match=r"aerosurv_fdm\.env needs pettingzoo, .*'aerosurv_fdm\[env\]'$"):
        importlib.import_module("aerosurv_fdm.env")


def test_a_missing_package_that_is_not_optional_stays_a_plain_import_error():
    assert missing_extra(ModuleNotFoundError("No module named 'numpy'", name="numpy")) is None
    with pytest.raises(ModuleNotFoundError) as caught:
        require("no_such_package_anywhere")
    assert missing_extra(caught.value) is None
