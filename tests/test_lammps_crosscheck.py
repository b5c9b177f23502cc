"""drumsweep against LAMMPS (scripts/lammps_crosscheck.py): the fast scenes, when ``lmp`` is on PATH.

The tolerances are the script's (``dt_tolerance``: twice the time-step error at dt, plus the
torque-arm term h_max/2r for the spins of an oblique pair impact); see its docstring.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("lammps_crosscheck", REPO / "scripts" / "lammps_crosscheck.py")
lc = importlib.util.module_from_spec(_spec)
sys.modules["lammps_crosscheck"] = lc  # dataclasses look their module up there
_spec.loader.exec_module(lc)

LMP = lc.lammps_executable()
needs_lammps = pytest.mark.skipif(LMP is None, reason="lmp (LAMMPS) is not on PATH")
PAPER = lc.Law()


def assert_agree(rows):
    assert rows
    skipped = [row for row in rows if row.ok is None]
    assert not skipped, lc.table(skipped)
    outside = [row for row in rows if not row.ok]
    assert not outside, "outside tolerance:\n" + lc.table(outside)


def test_the_paper_law_maps_onto_velocity_damping_and_the_ratio_of_the_dampings():
    scene = lc.pair_scene(PAPER, True, "sphere", 50.0)
    coeff = lc.pair_coeff(PAPER, scene).split()
    assert coeff[:4] == ["pair_coeff", "*", "*", "hooke"] and float(coeff[4]) == PAPER.stiffness
    assert float(coeff[5]) == scene.damping_pair
    assert coeff[6:8] == ["damping", "velocity"]
    assert coeff[8:10] == ["tangential", "linear_nohistory"]
    assert float(coeff[10]) * scene.damping_pair == pytest.approx(scene.tangential_damping, rel=1e-15)
    assert float(coeff[11]) == PAPER.friction
    wall = lc.wall_coeff(PAPER, scene).split()
    assert float(wall[2]) == scene.damping_wall and float(wall[-1]) == PAPER.wall_friction


def test_a_law_drumsweep_lacks_is_not_available():
    why = lc.unavailable(lc.Law(normal="hertz"))
    assert why.startswith("not available in this drumsweep") and "contact.normal" in why
    assert lc.unavailable(PAPER) == ""


@needs_lammps
def test_head_on_collisions_agree_with_lammps_and_the_closed_form():
    rows = lc.head_on(PAPER, LMP)
    assert_agree(rows)
    for row in rows:  # both within their own time-step error of the closed form t_c, e_n
        assert abs(row.lammps - row.closed_form) <= row.tolerance


@needs_lammps
def test_oblique_impacts_with_friction_and_spin_agree_with_lammps():
    assert_agree(lc.oblique(PAPER, LMP))


@needs_lammps
def test_an_oblique_impact_of_disks_agrees_with_lammps():
    assert_agree(lc.oblique(PAPER, LMP, shape="disk", cases=lc.OBLIQUE_CASES[2:]))


@needs_lammps
@pytest.mark.slow
def test_one_particle_in_the_drum_agrees_with_lammps():
    assert_agree(lc.drum(PAPER, LMP))


@needs_lammps
@pytest.mark.parametrize("law", lc.LAWS[1:], ids=lambda law: law.name)
def test_the_laws_drumsweep_adds_agree_with_lammps(law):
    if why := lc.unavailable(law):
        pytest.skip(why)
    assert_agree(lc.head_on(law, LMP) + lc.oblique(law, LMP))


@needs_lammps
@pytest.mark.slow
@pytest.mark.parametrize("law", lc.LAWS[1:], ids=lambda law: law.name)
def test_lammps_runs_the_laws_drumsweep_adds(law):
    # the LAMMPS side of a law drumsweep does not have yet: a collision that ends, e_n in (0, 1)
    (t_c, e_n) = lc.head_on(law, LMP, speeds=(0.5,))
    assert 0.3e-3 < t_c.lammps * 1e-3 < 3e-3 and 0.0 < e_n.lammps < 1.0
    sliding = dataclasses.replace(law, friction=0.5)
    outgoing = lc.oblique(sliding, LMP, cases=lc.OBLIQUE_CASES[2:])
    assert all(math.isfinite(row.lammps) for row in outgoing)
