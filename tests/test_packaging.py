"""The wheel carries every package and the shipped data (the install itself is checked by .ci/run)."""

from __future__ import annotations

import tomllib
from pathlib import Path

from aerosurv_fdm import mission as mission_mod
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
