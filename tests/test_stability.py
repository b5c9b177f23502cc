"""The stability guard (SPEC section 2): refused, or flagged failed, or stable -- never a silent result.

Three lines of defence are tested: ``scene.resolve`` refuses a dt beyond a stability limit
with a ``SceneError`` naming the key; a run forced beyond the limit (the config check bypassed
with ``dataclasses.replace`` via ``bench.force_dt``) that blows up is marked failed with its
reason and claims no result; a stiff but stable run stays finite and inside the drum.
docs/benchmarks.md has the full stress grid and the measured limits.
"""
import math

import numpy as np
import pytest

from drumsweep import bench
from drumsweep.config import Scene, scene_with
from drumsweep.engine import run_scene, simulate, start_state
from drumsweep.scene import SceneError, resolve

FAILURE_REASON = r"^(nan|escape|overlap|speed): "


def scene(changes=None):
    return resolve(scene_with(Scene(), changes or {}))


def shear(factor, **kw):
    return factor * bench.default_shear(1.0e4, **kw)


def assert_flagged(result):
    outcome = result.outcome
    assert outcome["status"] == "failed"
    assert outcome["failure_reason"]
    assert outcome["stop_reason"] == "failed" and not outcome["stopped_early"]
    assert outcome["centrifugal"] is False and outcome["regime"] == ""


def assert_finite_and_inside(scene_, result):
    trajectory = result.trajectory
    assert result.outcome["status"] == "ok", result.outcome["failure_reason"]
    for array in (trajectory.position, trajectory.velocity, trajectory.spin, trajectory.phi_unwrapped):
        assert np.isfinite(array).all()
    distance = np.hypot(trajectory.position[..., 0], trajectory.position[..., 1])
    assert distance.max() <= scene_.drum_radius - scene_.radius + result.extra["max_overlap_m"] + 1e-12
    assert result.extra["max_overlap_m"] < 0.1 * scene_.radius
    for key in ("steps", "simulated_time_s", "wall_time_s", "phi_max_deg", "phi_min_deg"):
        assert math.isfinite(result.outcome[key])


# --------------------------------------------------------------------------- refused by the config check
def test_dt_beyond_the_normal_limit_is_refused_naming_the_key():
    limits = scene().limits
    with pytest.raises(SceneError, match=r"^scene\.time\.dt: .*stability limit .* normal spring-dashpot"):
        scene({"time.dt": 1.1 * limits["dt_stability_normal"], "contact.tangential_damping": shear(0.01)})


def test_dt_beyond_the_tangential_limit_is_refused_naming_gamma_s():
    limits = scene().limits
    assert limits["dt_stability_tangential"] < limits["dt_stability_normal"]  # default gamma_s: tangential governs
    between = 0.5 * (limits["dt_stability_tangential"] + limits["dt_stability_normal"])
    with pytest.raises(SceneError, match=r"^scene\.time\.dt: .*tangential damping gamma_s"):
        scene({"time.dt": between})
    with pytest.raises(SceneError, match=r"^scene\.time\.steps_per_contact: .*steps_per_contact >= 2\.5"):
        scene({"time.steps_per_contact": 2.0})
    with pytest.raises(SceneError, match=r"tangential damping gamma_s"):  # a large gamma_s at the default dt
        scene({"contact.tangential_damping": shear(50.0)})


def test_dt_just_below_both_limits_is_accepted():
    limits = scene().limits
    dt = 0.99 * min(limits["dt_stability_normal"], limits["dt_stability_tangential"])
    assert scene({"time.dt": dt}).dt <= dt


def test_pairs_make_the_limit_stricter():
    one = scene().limits
    many = scene({"particles.count": 2, "contact.friction": 0.25}).limits
    assert many["dt_stability_normal"] < one["dt_stability_normal"]
    assert many["dt_stability_tangential"] < one["dt_stability_tangential"]
    # mu = 0: a pair's Coulomb cap is 0, so pairs carry no shear and only the wall contact counts
    frictionless = scene({"particles.count": 2}).limits
    assert frictionless["dt_stability_tangential"] == pytest.approx(one["dt_stability_tangential"], rel=1e-12)


# --------------------------------------------------------------------------- flagged by the run guard
@pytest.mark.parametrize("changes", [
    {"drum.omega": 60.0, "contact.wall_friction": 0.47},  # sliding
    {"drum.omega": 0.0},  # resting at the bottom: only round-off to amplify
])
def test_a_run_three_times_beyond_the_normal_limit_is_flagged(changes):
    resolved = scene({**changes, "time.end": 0.3, "contact.tangential_damping": shear(0.01)})
    forced = bench.force_dt(resolved, 3.0 * resolved.limits["dt_stability_normal"])
    assert forced.dt > resolved.limits["dt_stability_normal"]
    result = run_scene(forced, check_limits=False)  # past the dt check: the run's own guard must catch it
    assert_flagged(result)
    assert result.outcome["failure_reason"].split(":")[0] in ("nan", "escape", "overlap", "speed")


def test_a_packed_pile_beyond_the_limit_is_flagged():
    resolved = scene({"particles.count": 28, "particles.rotating": True, "contact.friction": 0.25,
                      "contact.wall_friction": 0.5, "drum.omega": 20.0, "time.end": 0.1})
    # 2.5x the normal limit: beyond the tangential limit alone the Coulomb cap bounds the shear
    # force (the pile chatters but stays finite), so it is the normal mode that must blow up
    normal = resolved.limits["dt_stability_normal"]
    result = simulate(bench.force_dt(resolved, 2.5 * normal), *start_state(resolved), check_limits=False)
    assert_flagged(result)


def test_a_pile_near_the_normal_limit_is_refused_or_flagged_never_silently_ok():
    """The isolated-pair limit is not conservative for a packed pile (it fails at ~0.9x of it).

    Today the config check accepts 0.95x and the guard flags the run; if the limit is made
    stricter for N > 1 (recommended), the config check refuses it.  Either is fine.
    """
    changes = {"particles.count": 28, "particles.rotating": True, "contact.friction": 0.25,
               "contact.wall_friction": 0.5, "drum.omega": 20.0, "time.end": 0.2}
    small_shear = {"contact.tangential_damping": shear(0.01, rotating=True)}
    reference = scene({**changes, **small_shear})
    try:
        resolved = scene({**changes, **small_shear, "time.dt": 0.95 * reference.limits["dt_stability_normal"]})
    except SceneError as err:
        assert "scene.time.dt" in str(err)
        return
    result = simulate(resolved, *start_state(reference))
    if result.outcome["status"] == "ok":
        assert_finite_and_inside(resolved, result)
    else:
        assert_flagged(result)


def test_a_forced_run_beyond_the_limit_that_survives_is_not_reported_ok():
    resolved = scene({"drum.omega": 60.0, "contact.wall_friction": 0.47, "time.end": 0.3})
    forced = bench.force_dt(resolved, 1.5 * resolved.limits["dt_stability_normal"])
    # unchecked, this run bounces instead of sliding and never turns, yet does not blow up
    unchecked = run_scene(forced, check_limits=False).outcome
    assert unchecked["status"] == "ok" and math.isnan(unchecked["first_turning_point_deg"])
    result = run_scene(forced).outcome
    assert result["status"] == "failed" and "exceeds the stability limit" in result["failure_reason"]
    assert not result["centrifugal"] and result["regime"] == ""


# --------------------------------------------------------------------------- stable stiff runs
def test_a_stiff_fast_run_stays_finite_and_inside():
    """k_n = 1e7 N/m, Omega = 200 rad/s, sticking: a 2.9 N centripetal load on a 13 g wall contact."""
    resolved = scene({"contact.stiffness": 1.0e7, "drum.omega": 200.0, "contact.wall_friction": 0.9,
                      "time.end": 0.5, "outcome.early_stop": False})
    result = run_scene(resolved)
    assert_finite_and_inside(resolved, result)
    assert result.outcome["phi_max_deg"] > 720.0  # caught up with the wall and rides with it


def test_a_stiff_packed_pile_stays_finite_and_inside():
    resolved = scene({"particles.count": 28, "particles.rotating": True, "contact.friction": 0.25,
                      "contact.wall_friction": 0.5, "contact.stiffness": 1.0e6, "drum.omega": 50.0,
                      "time.end": 0.05, "time.settle_time": 0.2})
    assert_finite_and_inside(resolved, run_scene(resolved))


def test_the_coarsest_accepted_dt_is_stable_for_one_particle():
    limits = scene().limits
    steps = limits["contact_time_min"] / min(limits["dt_stability_normal"], limits["dt_stability_tangential"])
    resolved = scene({"drum.omega": 60.0, "contact.wall_friction": 0.47, "time.end": 0.3,
                      "time.steps_per_contact": 1.05 * steps})
    assert_finite_and_inside(resolved, run_scene(resolved))


# --------------------------------------------------------------------------- helpers of the benchmark
def test_force_dt_keeps_the_end_time_and_whole_samples():
    resolved = scene({"time.end": 0.3})
    forced = bench.force_dt(resolved, 2.5e-4)
    assert forced.dt == 2.5e-4 and forced.steps_per_sample == 4
    assert forced.sample_interval == pytest.approx(4 * forced.dt)
    assert forced.end_time == pytest.approx(0.3) and forced.limits == resolved.limits


def test_rigid_stick_slip_threshold_lies_between_the_analytic_bounds():
    assert not bench.rigid_centrifugal(14.0, 0.9)  # above contact over the top, below Omega_c
    assert bench.rigid_centrifugal(16.0, 0.9)  # below sticking all round, above Omega_c
    assert bench.rigid_critical_omega(0.9, tolerance=0.02) == pytest.approx(15.585, abs=0.02)
