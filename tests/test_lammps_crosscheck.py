"""drumsweep against LAMMPS (``drumsweep.bench.lammps``): the fast scenes, when ``lmp`` is on PATH.

The tolerances are the script's (``dt_tolerance``: twice the time-step error at dt, plus the
torque-arm term h_T/2r for an oblique pair impact); see its docstring.  Each law beyond the
paper's has its own scenes (``CHECKS``), mapped so that the two codes' definitions coincide.
"""
from __future__ import annotations

import math

import pytest

from drumsweep.bench import lammps as lc

LMP = lc.lammps_executable()
needs_lammps = pytest.mark.skipif(LMP is None, reason="lmp (LAMMPS) is not on PATH")
PAPER = lc.PAPER


def assert_agree(rows):
    compared = [row for row in rows if row.tolerance is not None]
    assert compared
    outside = [row for row in compared if not row.ok]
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


def test_hertz_maps_onto_lammps_hertz_with_tsuji_damping_at_lammps_r_eff():
    scene = lc.pair_scene(lc.HERTZ, False, "sphere", 50.0)
    r, big = scene.radius, scene.drum_radius
    for coeff, r_lammps in ((lc.pair_coeff(lc.HERTZ, scene).split()[3:], 0.5 * r),
                            (lc.wall_coeff(lc.HERTZ, scene).split(), r * 2 * big / (2 * big - r))):
        assert coeff[0] == "hertz" and coeff[3:5] == ["damping", "tsuji"]
        # LAMMPS's spring k sqrt(h R_L) h = k_h h^1.5; its dashpot eta sqrt(m_eff k sqrt(h R_L))
        # = eta sqrt(m_eff k_h) h^0.25, drumsweep's with eta = alpha
        assert float(coeff[1]) * math.sqrt(r_lammps) == pytest.approx(scene.hertz_stiffness, rel=1e-14)
        assert lc.tsuji_alpha(float(coeff[2])) == pytest.approx(scene.hertz_damping_factor, rel=1e-12)
    assert lc.lammps_wall_radius(0.005, 0.05) == pytest.approx(0.0052632, rel=1e-4)  # the probed R_eff


def test_rolling_maps_onto_sds_with_drumsweep_torque_stiffness_and_cap():
    law = lc.EPSD
    scene = lc.pair_scene(law, True, "sphere", 50.0)
    r = scene.radius
    pair = lc.pair_coeff(law, scene).split()
    k, gamma, mu = (float(v) for v in pair[pair.index("sds") + 1:])
    assert k * (0.5 * r) ** 2 == pytest.approx(scene.rolling_stiffness_pair, rel=1e-14) and gamma == 0.0
    assert mu == pytest.approx(law.rolling_friction, rel=1e-15)
    wall = lc.wall_coeff(law, scene).split()
    k, gamma, mu = (float(v) for v in wall[wall.index("sds") + 1:])
    r_lammps = lc.lammps_wall_radius(r, scene.drum_radius)
    assert k * r_lammps**2 == pytest.approx(scene.rolling_stiffness_wall, rel=1e-14)
    assert mu * r_lammps == pytest.approx(law.rolling_friction * r, rel=1e-14)  # cap mu_r r |f_n| at the wall


def test_a_static_friction_above_the_dynamic_one_has_no_lammps_counterpart():
    scene = lc.resolve(lc.drumsweep_scene(lc.SPRING, contact={"friction_static": 0.6}))
    with pytest.raises(lc.NotAvailable, match="one friction coefficient"):
        lc.pair_coeff(lc.SPRING, scene)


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
def test_hertz_impacts_agree_with_lammps_and_the_closed_form():
    rows = lc.head_on(lc.HERTZ, LMP) + lc.wall_impact(lc.HERTZ, LMP)
    assert_agree(rows)
    for row in rows:
        if row.tolerance is not None:  # t_c = tau_c (m_eff / k_h)^0.4 v^-0.2 and e_n at every speed
            assert abs(row.lammps - row.closed_form) <= row.tolerance
    # LAMMPS handed e_n itself: Tsuji's fit gives a weaker dashpot, e_n = 0.928 instead of 0.9
    (naive,) = [row for row in rows if "as it is" in row.quantity]
    assert naive.lammps - naive.closed_form > 0.02 and abs(naive.drumsweep - naive.closed_form) < 1e-3


@needs_lammps
def test_spring_law_impacts_agree_with_lammps_where_the_slip_rules_coincide():
    rows = lc.spring_oblique(lc.SPRING, LMP)
    assert_agree(rows)
    # where a contact slides and sticks again drumsweep's default slip rule (the spring alone at the
    # cap) and LAMMPS's (spring + dashpot) part by gamma_s |v_t|: the spin difference grows with
    # gamma_s (by > 100x from the spring law's own gamma_s to 100 times it here)
    spins = {row.scene: abs(row.difference) for row in rows if row.tolerance is None and row.quantity.startswith("w1")}
    for name in ("slides, then sticks", "spinning, slides, then sticks"):
        (small,) = [d for scene, d in spins.items() if scene.startswith(f"b: oblique {name}, gamma_s x 1 ")]
        (large,) = [d for scene, d in spins.items() if scene.startswith(f"b: oblique {name}, gamma_s x 100 ")]
        assert large > 1.0 and small < large / 100


@needs_lammps
def test_the_spring_and_dashpot_slip_rule_is_lammps_s_also_where_contacts_stick_again():
    """slip_rule spring_and_dashpot: every impact of the spring law agrees with LAMMPS's linear_history,
    those that slide and stick again included, at the spring law's own gamma_s and at 100 times it."""
    rows = lc.spring_oblique(lc.SPRING_AND_DASHPOT, LMP)
    assert_agree(rows)
    assert all(row.tolerance is not None for row in rows)


def test_hertz_from_e_and_nu_and_mindlin_map_onto_hertz_material_and_mindlin():
    law = lc.MINDLIN
    scene = lc.pair_scene(law, True, "sphere", 50.0)
    pair = lc.pair_coeff(law, scene).split()
    assert pair[3:5] == ["hertz/material", f"{law.youngs_modulus:.17g}"] and float(pair[6]) == law.poisson_ratio
    assert pair[pair.index("mindlin") + 1] == "NULL"  # LAMMPS's own 8 G* from E and nu
    assert float(pair[pair.index("mindlin") + 2]) == scene.mindlin_damping_scale
    wall = lc.wall_coeff(law, scene).split()
    r, big = scene.radius, scene.drum_radius
    r_lammps = lc.lammps_wall_radius(r, big)
    assert float(wall[1]) * math.sqrt(r_lammps) == pytest.approx(scene.hertz_stiffness, rel=1e-14)
    shear = 8.0 * law.youngs_modulus / (2.0 * (1.0 + law.poisson_ratio)) / (2.0 * (2.0 - law.poisson_ratio))
    k_t = float(wall[wall.index("mindlin") + 1])
    assert k_t * math.sqrt(r_lammps) == pytest.approx(shear * math.sqrt(r * big / (big - r)), rel=1e-14)


def test_a_compressive_friction_cap_has_no_lammps_counterpart_unless_clamped():
    law = lc.dataclasses.replace(lc.SPRING, friction_cap="compressive")
    with pytest.raises(lc.NotAvailable, match="compressive"):
        lc.pair_coeff(law, lc.pair_scene(law, True, "sphere", 50.0))
    clamped = lc.dataclasses.replace(law, clamp_normal_force=True)
    assert "limit_damping" in lc.pair_coeff(clamped, lc.pair_scene(clamped, True, "sphere", 50.0))


@needs_lammps
def test_hertz_mindlin_impacts_agree_with_lammps():
    law, (scene,) = lc.CHECKS["mindlin"]
    rows = scene(law, LMP)
    assert_agree(rows)
    for row in rows:  # the head-on and wall impacts: each contact's own t_c and e_n
        if row.closed_form is not None and row.tolerance is not None:
            assert abs(row.lammps - row.closed_form) <= row.tolerance


@needs_lammps
def test_epsd_rolling_agrees_with_lammps_sds_in_a_pair_and_at_the_wall():
    law, scenes = lc.CHECKS["epsd"]
    assert_agree([row for scene in scenes for row in scene(law, LMP)])


@needs_lammps
def test_constant_torque_on_its_cap_agrees_with_lammps_sds_on_its_cap():
    law, (scene,) = lc.CHECKS["constant_torque"]
    rows = scene(law, LMP)
    assert_agree(rows)
    (share,) = [row for row in rows if row.quantity.startswith("(w1 change)")]
    assert share.drumsweep > 0.99  # on the cap throughout: the torque's impulse is mu_r (r/2) J_n


@needs_lammps
@pytest.mark.slow
def test_both_codes_keep_eight_particles_at_the_bottom_when_spun_up_and_ring_them_when_started_at_once():
    # One shared settled placement (seed 1), D/d 10, mu_w 0.5, mu 0.25, Omega 50 rad/s: N = 8 is
    # below the spin-up N_c (11 in both codes) and above the impulsive one (6 in LAMMPS, 8 here).
    from drumsweep.bench import lammps_protocols as lp

    rows = lp.compare(LMP, counts=(8,))
    states = {(row.drive, code): getattr(row, code).state for row in rows for code in ("drumsweep", "lammps")}
    assert states == {("impulsive", "drumsweep"): "centrifugal", ("impulsive", "lammps"): "centrifugal",
                      ("spin_up", "drumsweep"): "not_centrifugal", ("spin_up", "lammps"): "not_centrifugal"}
    ring = [row for row in rows if row.drive == "impulsive"][0]
    assert ring.drumsweep.orbit_rate == pytest.approx(ring.lammps.orbit_rate, abs=0.1)
