"""Where the shipped data lives: the mission presets and the aircraft configurations.

Why: in the repository they stay visible at the top level (`missions/`, `aircraft/`); pyproject.toml maps those
folders onto the data packages `aerosurv_fdm.missions` and `aerosurv_fdm.aircraft`, so a wheel carries them
inside the package and an editable install finds them where they are. A source tree used without installing it
(or an editable install made before the mapping existed) has no such package; then the folder beside the
package is the same folder.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

DATA_PACKAGES = ("missions", "aircraft")


def data_dir(name: str) -> Path:
    """The folder of the shipped data package `name` ('missions' or 'aircraft')."""
    if name not in DATA_PACKAGES:
        raise ValueError(f"unknown data package {name!r}; expected one of {DATA_PACKAGES}")
    try:
        return Path(str(importlib.resources.files(f"aerosurv_fdm.{name}")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parent.parent / name
