"""Outcomes and run ids of a fixed set of scenes are what tests/data/reference_runs.json pins.

The file is written by ``python -m tests.reference_runs``; see there when to rewrite it.
Floats agree to 1e-9 relative (a refactoring that keeps the order of operations gives the
same bits; the tolerance only absorbs how JSON prints them).
"""
from __future__ import annotations

import json
import math

import pytest

from tests import reference_runs as pin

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
