"""aerosurv_fdm: cooperative searcher UAVs against an evading target, trained kinematically, flown in JSBSim.

The names below are the library's API (see the README's "Python API" section). They load on first use,
so `import aerosurv_fdm` stays cheap: numba, matplotlib, JSBSim and torch are imported only by the calls
that need them.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_HOMES = {
    "load_mission": "aerosurv_fdm.api",
    "make_world": "aerosurv_fdm.api",
    "make_policy": "aerosurv_fdm.api",
    "train": "aerosurv_fdm.api",
    "evaluate_policy": "aerosurv_fdm.api",
    "fly": "aerosurv_fdm.api",
    "flight_record": "aerosurv_fdm.api",
    "flight_files": "aerosurv_fdm.api",
    "read_tlog": "aerosurv_fdm.api",
    "write_acmi": "aerosurv_fdm.api",
    "write_kml": "aerosurv_fdm.api",
    "write_html": "aerosurv_fdm.api",
    "write_plan": "aerosurv_fdm.api",
    "plan_bench": "aerosurv_fdm.api",
    "run_bench": "aerosurv_fdm.api",
    "run_pipeline": "aerosurv_fdm.pipeline",
    "parallel_env": "aerosurv_fdm.env",
    "Mission": "aerosurv_fdm.mission",
    "MissionError": "aerosurv_fdm.mission",
    "AerosurvError": "aerosurv_fdm.errors",
    "Episodes": "aerosurv_fdm.world.base",
    "Outcome": "aerosurv_fdm.world.base",
    "Truth": "aerosurv_fdm.world.base",
    "Evaluation": "aerosurv_fdm.results",
    "Flight": "aerosurv_fdm.results",
    "Trained": "aerosurv_fdm.pipeline",
    "RunResult": "aerosurv_fdm.pipeline",
    "TrainingSummary": "aerosurv_fdm.learn.run_folder",
}

__all__ = ["__version__", *_HOMES]


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'aerosurv_fdm' has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOMES[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
