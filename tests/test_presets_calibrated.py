"""The calibrated presets load and differ from the printed-law presets only in the calibrated fields.

Why: docs/calibration.md and docs/reproduction.md quote runs of these files; a silent change of any other
field would make those numbers stale without anyone noticing.
"""

from __future__ import annotations

import dataclasses

import pytest

from aerosurv_fdm import mission as mission_mod

CALIBRATED = {"ufv.far_field", "learner.eta"}
TUNED = {2: {"mappo.lr", "mappo.minibatches", "mappo.episodes"}}  # MAPPO's tuning where it must beat encircle


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        out.update(_flat(v, key + ".") if isinstance(v, dict) else {key: v})
    return out


@pytest.mark.parametrize("cond", [1, 2, 3])
def test_calibrated_preset_changes_only_the_calibrated_fields(cond):
    printed = mission_mod.load(f"paper-cond{cond}")
    calibrated = mission_mod.load(f"paper-calibrated-cond{cond}")
    assert calibrated.ufv.far_field == "continuous"
    assert calibrated.learner.eta > 0
    a = _flat(dataclasses.replace(printed, name="x").to_dict())
    b = _flat(dataclasses.replace(calibrated, name="x").to_dict())
    assert {k for k in a if a[k] != b[k]} == CALIBRATED | TUNED.get(cond, set())
    assert calibrated.stages == printed.stages
