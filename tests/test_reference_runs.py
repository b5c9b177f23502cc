"""Outcomes and run ids of a fixed set of scenes are what tests/data/reference_runs.json pins.

The file is written by ``scripts/pin_reference_runs.py``; see there when to rewrite it.
Floats agree to 1e-9 relative (a refactoring that keeps the order of operations gives the
same bits; the tolerance only absorbs how JSON prints them).
"""
from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("pin_reference_runs", REPO / "scripts" / "pin_reference_runs.py")
pin = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pin)

PINNED = json.loads(pin.PATH.read_text())


def test_the_pinned_scenes_are_the_scripts_scenes():
    assert sorted(PINNED) == sorted(pin.SCENES)


@pytest.fixture(scope="module")
def recomputed():
    return pin.reference_outcomes()


@pytest.mark.parametrize("name", sorted(pin.SCENES))
def test_reference_run_unchanged(name, recomputed):
    expected, got = PINNED[name], recomputed[name]
    assert got["run_id"] == expected["run_id"]
    assert sorted(got["outcome"]) == sorted(expected["outcome"])
    for key, value in expected["outcome"].items():
        new = got["outcome"][key]
        if isinstance(value, float) and isinstance(new, float):
            assert new == pytest.approx(value, rel=1e-9, abs=1e-12), key
        elif value is None:
            assert new is None or (isinstance(new, float) and math.isnan(new)), key
        else:
            assert new == value, key
