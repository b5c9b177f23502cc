"""Shared fixtures: the tiny real sweeps read by tests/test_analysis.py and tests/test_plot.py.

Each config of ``SWEEP_CONFIGS`` is run once per test session (``sweep.execute`` in this
process, a few seconds in all) into a temporary folder; ``sweeps`` maps its key to the folder.
Tests may add files to a folder (``drumsweep plot`` writes figures/ into it) but must not
change or remove what the sweep wrote.
"""
from __future__ import annotations

import copy
from pathlib import Path

import pytest

from drumsweep.config import parse_config

#: Tiny configs, one per kind (seconds of simulated time kept short; early stop on).
SWEEP_CONFIGS = {
    "critical_omega": {
        "name": "tiny-critical-omega",
        "scene": {"time": {"end": 3.0}},
        "sweep": {"kind": "critical_omega", "wall_friction": [0.5, 0.9],
                  "omega": {"min": 5.0, "max": 30.0, "tolerance": 2.0, "coarse_points": 4}},
        "output": {"trajectory": True, "trajectory_interval": 0.01},
    },
    "critical_n": {
        "name": "tiny-critical-n",
        "scene": {"drum": {"omega": 50.0}, "particles": {"rotating": True},
                  "contact": {"wall_friction": 0.6, "friction": 0.5}, "time": {"end": 1.0, "settle_time": 0.2}},
        "sweep": {"kind": "critical_n", "wall_friction": [0.6], "friction": [0.5],
                  "count": {"min": 4, "max": 10}, "seeds": [1, 2]},
        "output": {"trajectory": True, "trajectory_interval": 0.01},
    },
    "grid_1d": {
        "name": "tiny-grid-1d",
        "scene": {"contact": {"wall_friction": 0.47}, "time": {"end": 1.0}, "outcome": {"early_stop": False}},
        "sweep": {"kind": "grid", "drum.omega": [1.0, 5.0, 20.0]},
        "output": {"trajectory": True, "trajectory_interval": 0.002},
    },
    "grid_2d": {
        "name": "tiny-grid-2d",
        "scene": {"time": {"end": 2.0}},
        "sweep": {"kind": "grid", "contact.wall_friction": [0.5, 0.9], "drum.omega": [10.0, 20.0]},
        "output": {"trajectory": False},
    },
    "grid_many": {
        "name": "tiny-grid-many",
        "scene": {"drum": {"omega": 50.0}, "particles": {"rotating": True, "count": 5},
                  "contact": {"wall_friction": 0.35, "friction": 0.75},
                  "time": {"end": 0.6, "settle_time": 0.2}, "outcome": {"early_stop": False}},
        "sweep": {"kind": "grid", "particles.count": [3, 6]},
        "output": {"trajectory": True, "trajectory_interval": 0.01},
    },
    "scene": {
        "name": "tiny-scene",
        "scene": {"drum": {"omega": 1.0}, "contact": {"wall_friction": 0.47}, "time": {"end": 1.5},
                  "outcome": {"early_stop": False}},
    },
}


@pytest.fixture(scope="session")
def sweep_configs() -> dict[str, dict]:
    """The configs behind ``sweeps``, by key (a copy: tests cannot change them for others)."""
    return copy.deepcopy(SWEEP_CONFIGS)


@pytest.fixture(scope="session")
def sweeps(tmp_path_factory) -> dict[str, Path]:
    """Every config of SWEEP_CONFIGS run into <tmp>/sweeps/<key>: key -> output folder."""
    from drumsweep.sweep import execute

    root = tmp_path_factory.mktemp("sweeps")
    folders = {}
    for key, data in SWEEP_CONFIGS.items():
        folders[key] = root / key
        execute(parse_config(data), folders[key], jobs=1, progress=False)
    return folders


def _loaded_kernels() -> set[tuple[str, str]]:
    """(module, name) of every numba dispatcher of drumsweep that holds compiled code in this process."""
    import sys

    loaded = set()
    for name, module in list(sys.modules.items()):
        if not name.startswith("drumsweep") or module is None:
            continue
        for attr, value in vars(module).items():
            if hasattr(value, "py_func") and getattr(value, "signatures", None):
                loaded.add((name, attr))
    return loaded


#: The kernels loaded before a unit test's setup: its fixtures, module-scoped ones included (they
#: are set up before any function-scoped one), may load none either.
_KERNELS_BEFORE_SETUP = pytest.StashKey[set]()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    if item.get_closest_marker("unit") is not None:
        item.stash[_KERNELS_BEFORE_SETUP] = _loaded_kernels()
    yield


@pytest.fixture(autouse=True)
def _unit_tests_compile_nothing(request):
    """A test marked ``unit`` may not compile or load a numba kernel, nor may its fixtures: the unit
    tier (``pytest -m unit``) runs without numba's compiler.  Run alone, the tier starts with no
    kernel loaded, so the check is complete there."""
    if request.node.get_closest_marker("unit") is None:
        yield
        return
    before = request.node.stash.get(_KERNELS_BEFORE_SETUP, _loaded_kernels())
    yield
    new = _loaded_kernels() - before
    assert not new, f"a unit test used numba kernels {sorted(f'{m}.{a}' for m, a in new)}; drop its unit mark"
