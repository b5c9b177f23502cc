"""The stability guard: refused, or flagged failed, or stable -- never a silent result.

Three lines of defence are tested: ``scene.resolve`` refuses a dt beyond a stability limit
with a ``SceneError`` naming the key; a run forced beyond the limit (the config check bypassed
with ``dataclasses.replace`` via ``bench.common.force_dt``) that blows up is marked failed with its
reason and claims no result; a stiff but stable run stays finite and inside the drum.
docs/benchmarks.md has the full stress grid and the measured limits.

The limits count contacts (``scene.contact_modes``): the mode rates of the derivation are
checked against numpy eigenvalues of contact networks, a packed pile at the tangential limit
is checked not to chatter (``bench.chatter.sign_flip_fraction``), and every shipped config resolves.
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from click.testing import CliRunner

from drumsweep.bench import chatter
from drumsweep.bench.common import default_tangential_damping, force_dt, force_tangential_damping
from drumsweep.cli import main
from drumsweep.config import Scene, load_config, scene_with
from drumsweep.engine import run_scene, simulate, start_state
from drumsweep.scene import SceneError, contact_modes, placement_capacity, resolve, ring_sine, ring_spin_rate

CONFIGS = Path(__file__).resolve().parents[1] / "configs"

FAILURE_REASON = r"^(nan|escape|overlap|speed): "


def scene(changes=None):
    return resolve(scene_with(Scene(), changes or {}))


def gamma_s(factor, **kw):
    return factor * default_tangential_damping(1.0e4, **kw)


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
@pytest.mark.unit
def test_dt_beyond_the_normal_limit_is_refused_naming_the_key():
    limits = scene().limits
    with pytest.raises(SceneError, match=r"^scene\.time\.dt: .*stability limit .* normal spring-dashpot"):
        scene({"time.dt": 1.1 * limits["dt_stability_normal"], "contact.tangential_damping": gamma_s(0.01)})


@pytest.mark.unit
def test_dt_beyond_the_tangential_limit_is_refused_naming_gamma_s():
    limits = scene().limits
    assert limits["dt_stability_tangential"] < limits["dt_stability_normal"]  # default gamma_s: tangential governs
    between = 0.5 * (limits["dt_stability_tangential"] + limits["dt_stability_normal"])
    with pytest.raises(SceneError, match=r"^scene\.time\.dt: .*tangential damping gamma_s"):
        scene({"time.dt": between})
    with pytest.raises(SceneError, match=r"^scene\.time\.steps_per_contact: .*steps_per_contact >= 2\.5"):
        scene({"time.steps_per_contact": 2.0})
    with pytest.raises(SceneError, match=r"tangential damping gamma_s"):  # a large gamma_s at the default dt
        scene({"contact.tangential_damping": gamma_s(50.0)})


@pytest.mark.unit
def test_dt_just_below_both_limits_is_accepted():
    limits = scene().limits
    dt = 0.99 * min(limits["dt_stability_normal"], limits["dt_stability_tangential"])
    assert scene({"time.dt": dt}).dt <= dt


@pytest.mark.unit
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
    resolved = scene({**changes, "time.end": 0.3, "contact.tangential_damping": gamma_s(0.01)})
    forced = force_dt(resolved, 3.0 * resolved.limits["dt_stability_normal"])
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
    result = simulate(force_dt(resolved, 2.5 * normal), *start_state(resolved), check_limits=False)
    assert_flagged(result)


def test_a_pile_just_inside_the_packed_bed_normal_limit_is_accepted_and_stable():
    """28 rotating particles at 0.95x the normal limit: the config check accepts it and the run is stable.

    The limit counts the 6 neighbours of a packed-bed particle (6 k_n/m), which a settled pile
    does not exceed, so just inside it the pile neither blows up nor is flagged.  dt rounds down
    to whole samples (0.25 ms, 0.897x the limit).  Deterministic: max overlap 1.184e-4 m, 2.4 %
    of r, against 1.006e-4 m at the default dt (t_c/50).
    """
    changes = {"particles.count": 28, "particles.rotating": True, "contact.friction": 0.25,
               "contact.wall_friction": 0.5, "drum.omega": 20.0, "time.end": 0.2}
    small_damping = {"contact.tangential_damping": gamma_s(0.01, rotating=True)}
    reference = scene({**changes, **small_damping})
    normal = reference.limits["dt_stability_normal"]
    resolved = scene({**changes, **small_damping, "time.dt": 0.95 * normal})  # accepted: no SceneError
    assert resolved.dt == pytest.approx(2.5e-4) and resolved.dt / normal == pytest.approx(0.897, abs=1e-3)
    result = simulate(resolved, *start_state(reference))
    assert_finite_and_inside(resolved, result)
    assert result.outcome["stop_reason"] == "end" and result.outcome["steps"] == 800
    assert result.extra["max_overlap_m"] == pytest.approx(1.184e-4, rel=1e-3)
    fine = simulate(reference, *start_state(reference))
    assert_finite_and_inside(reference, fine)
    assert result.extra["max_overlap_m"] < 1.25 * fine.extra["max_overlap_m"]


def test_a_forced_run_beyond_the_limit_that_survives_is_not_reported_ok():
    resolved = scene({"drum.omega": 60.0, "contact.wall_friction": 0.47, "time.end": 0.3})
    forced = force_dt(resolved, 1.5 * resolved.limits["dt_stability_normal"])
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
@pytest.mark.unit
def test_force_dt_keeps_the_end_time_and_whole_samples():
    resolved = scene({"time.end": 0.3})
    forced = force_dt(resolved, 2.5e-4)
    assert forced.dt == 2.5e-4 and forced.steps_per_sample == 4
    assert forced.sample_interval == pytest.approx(4 * forced.dt)
    assert forced.end_time == pytest.approx(0.3) and forced.limits == resolved.limits


# --------------------------------------------------------------------------- limits that count contacts
def ring_scene(count, rotating, shape="sphere"):
    """A resolved scene whose drum holds exactly ``count`` touching particles in a ring on the wall."""
    base = scene({"particles.rotating": rotating, "particles.shape": shape, "contact.friction": 0.5})
    centre_radius = base.radius / math.sin(math.pi / count)
    drum = dataclasses.replace(base, count=count, drum_radius=centre_radius + base.radius,
                               centre_radius=centre_radius)
    angle = 2.0 * math.pi * np.arange(count) / count
    return drum, centre_radius * np.c_[np.cos(angle), np.sin(angle)]


@pytest.mark.unit
@pytest.mark.parametrize("count", [6, 28, 60])
@pytest.mark.parametrize("rotating,shape", [(True, "sphere"), (True, "disk"), (False, "sphere")])
def test_the_ring_mode_rates_equal_the_eigenvalues_of_a_ring_on_the_wall(count, rotating, shape):
    """Wall + 2 neighbours, every particle alike: the closed forms of the derivation are exact.

    Rotating spheres: 12.73 (N = 6), 12.57 (N = 28, about D/d = 10), 12.63 (N = 60) gamma_s/m;
    flat wall 12.71; disks 10.24 / 10.07 / 10.14.  Normal, and shear without spin: 4 cos^2 alpha.
    """
    drum, pos = ring_scene(count, rotating, shape)
    numeric = chatter.contact_network_rates(drum, pos, tolerance=1e-9 * drum.radius)
    assert numeric["most_contacts"] == 3
    sine = ring_sine(drum.drum_radius, drum.radius)
    assert sine == pytest.approx(math.sin(math.pi / count), rel=1e-12)
    rotational_mass = drum.inertia / drum.radius**2
    shear_rate = ring_spin_rate(drum.mass, rotational_mass, sine) if rotating else 4.0 * (1.0 - sine**2) / drum.mass
    assert numeric["shear_gamma_over_m"] == pytest.approx(shear_rate * drum.mass, rel=1e-9)
    assert numeric["normal_k_over_m"] == pytest.approx(4.0 * (1.0 - sine**2), rel=1e-9)
    modes = contact_modes(3, rotating, drum.mass, drum.inertia, drum.radius, drum.drum_radius, drum.stiffness,
                          drum.restitution, drum.tangential_damping, drum.friction)
    assert dict(modes.tangential)["ring"] == pytest.approx(drum.tangential_damping * shear_rate, rel=1e-12)
    if rotating and shape == "sphere":
        assert numeric["shear_gamma_over_m"] == pytest.approx({6: 12.733, 28: 12.566, 60: 12.635}[count], abs=1e-3)


@pytest.mark.unit
def test_the_flat_ring_rate_of_rotating_spheres_is_12_7_against_7_for_a_pair():
    mass = 1.0
    assert ring_spin_rate(mass, 0.4 * mass, 0.0) * mass == pytest.approx((13.5 + math.sqrt(142.25)) / 2, rel=1e-12)
    assert ring_spin_rate(mass, 0.4 * mass, 0.0) * mass == pytest.approx(12.713, abs=1e-3)


def test_the_bed_mode_bounds_a_hexagonal_patch_and_settled_piles():
    """6 neighbours: 30 gamma_s/m (rotating spheres) and 6 k_n/m for the triangular lattice; a finite
    patch approaches them from below, a settled drum pile stays below (21 and 5 measured)."""
    base = scene({"particles.rotating": True, "contact.friction": 0.5, "contact.wall_friction": 0.5})
    rings = 5
    pos = np.array([[2 * base.radius * (i + 0.5 * j), 2 * base.radius * j * math.sqrt(3) / 2]
                    for i in range(-rings, rings + 1) for j in range(-rings, rings + 1) if abs(i + j) <= rings])
    patch = dataclasses.replace(base, drum_radius=1e3)  # no wall contact
    numeric = chatter.contact_network_rates(patch, pos, tolerance=1e-9 * base.radius)
    assert numeric["most_contacts"] == 6
    assert 0.97 * 30.0 < numeric["shear_gamma_over_m"] <= 30.0 + 1e-9
    assert 0.97 * 6.0 < numeric["normal_k_over_m"] <= 6.0 + 1e-9
    pile = scene({**chatter.CHATTER_PILE, "time.end": 0.01})
    assert pile.limits["tangential_mode_rate"] * pile.mass / pile.tangential_damping == pytest.approx(30.0)
    assert pile.limits["normal_mode_omega0_sq"] * pile.mass / pile.stiffness == pytest.approx(6.0)
    settled = chatter.contact_network_rates(pile, start_state(pile)[0])
    assert settled["shear_gamma_over_m"] < 30.0 and settled["normal_k_over_m"] < 6.0
    assert settled["shear_gamma_over_m"] > 12.8  # above the ring count: a ring count would not do


@pytest.mark.unit
def test_the_limits_count_contacts_and_never_rise_with_n():
    def limits(count, friction=0.5):
        return scene({"particles.count": count, "particles.rotating": True, "contact.friction": friction}).limits
    rates = [limits(n)["tangential_mode_rate"] for n in (1, 2, 3, 4, 40)]
    assert rates == sorted(rates)
    one, ring, bed = limits(1), limits(3), limits(4)
    gamma_over_m = scene({"particles.rotating": True}).tangential_damping / scene().mass
    assert one["tangential_mode_rate"] / gamma_over_m == pytest.approx(3.5)
    assert ring["tangential_mode_rate"] / gamma_over_m == pytest.approx(12.566, abs=2e-3)  # sin alpha = 1/9
    assert bed["tangential_mode_rate"] / gamma_over_m == pytest.approx(30.0)
    assert limits(40, 0.0)["tangential_mode_rate"] == pytest.approx(one["tangential_mode_rate"])  # mu = 0
    normal = [limits(n)["dt_stability_normal"] for n in (1, 2, 4)]
    assert normal == sorted(normal, reverse=True)


# --------------------------------------------------------------------------- chatter
@pytest.mark.unit
def test_sign_flip_fraction_counts_sign_changes_of_the_increment():
    smooth = np.sin(np.linspace(0.0, 2.0 * np.pi, 1001))[:, None]
    assert chatter.sign_flip_fraction(smooth) < 0.005  # two extrema in 1000 steps
    chattering = np.cumsum((-1.0) ** np.arange(100))[:, None]
    assert chatter.sign_flip_fraction(chattering) == 1.0
    assert math.isnan(chatter.sign_flip_fraction(np.zeros((10, 2))))  # no contact: no increment


def test_a_packed_pile_at_the_new_tangential_limit_does_not_chatter():
    """36 rotating particles at rest, mu = mu_w = 0.5, every contact sticking, 0.05 s at every step.

    Measured: 0.8 % of the spin increments flip sign at the default gamma_s, 1.1 % at the new
    limit (3.3x the default), 40 % at the limit a ring count would give and 50 % at 0.88x the
    one-contact limit.  The bound, 3 %, is the default's ~1 % plus two points for seeds and
    platforms, and far below what chatter gives.
    """
    pile = scene({**chatter.CHATTER_PILE, "drum.omega": 0.0, "time.end": chatter.CHATTER_RUN})
    start = start_state(pile)
    checked_dt = pile.limits["contact_time_min"] / 50.0
    at_limit = pile.tangential_damping * pile.limits["dt_stability_tangential"] / checked_dt * (1 - 1e-9)
    scene({**chatter.CHATTER_PILE, "contact.tangential_damping": at_limit})  # accepted by the config check
    default = chatter.chatter(pile, start)
    limit = chatter.chatter(force_tangential_damping(pile, at_limit), start)
    old = chatter.chatter(force_tangential_damping(pile, 0.88 * 2.0 * pile.tangential_mass_pair / pile.dt), start)
    assert default["status"] == limit["status"] == old["status"] == "ok"
    assert default["spin_flips"] < 0.03
    assert limit["spin_flips"] < 0.03 and limit["spin_flips"] < default["spin_flips"] + 0.01
    assert old["spin_flips"] > 0.2  # the detector sees the chatter the one-contact limit let through


# --------------------------------------------------------------------------- refused beyond the new limits
PILE_CONFIG = {"particles": {"count": 36, "rotating": True}, "contact": {"friction": 0.5, "wall_friction": 0.5}}


def check_exit(tmp_path, scene_data):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"scene": scene_data}))
    return CliRunner().invoke(main, ["check", str(path)])


@pytest.mark.unit
def test_1_2x_beyond_the_new_limits_is_refused_naming_the_key(tmp_path):
    pile = scene({"particles.count": 36, "particles.rotating": True, "contact.friction": 0.5,
                  "contact.wall_friction": 0.5})
    limits = pile.limits
    checked_dt = limits["contact_time_min"] / 50.0
    gamma = 1.2 * pile.tangential_damping * limits["dt_stability_tangential"] / checked_dt
    cases = [
        ({"contact": {**PILE_CONFIG["contact"], "tangential_damping": gamma}},
         r"^scene\.contact\.tangential_damping: .*tangential damping gamma_s .*packed-bed particle"),
        ({"time": {"dt": 1.2 * limits["dt_stability_tangential"]}},
         r"^scene\.time\.dt: .*stability limit .*tangential damping gamma_s"),
        ({"contact": {**PILE_CONFIG["contact"], "tangential_damping": 1e-3 * pile.tangential_damping},
          "time": {"dt": 1.2 * limits["dt_stability_normal"]}},
         r"^scene\.time\.dt: .*stability limit .*normal spring-dashpot of a packed-bed particle"),
    ]
    for changes, message in cases:
        data = {**PILE_CONFIG, **changes}
        dotted = {f"{group}.{key}": value for group, values in data.items() for key, value in values.items()}
        with pytest.raises(SceneError, match=message):
            scene(dotted)
        result = check_exit(tmp_path, data)
        assert result.exit_code == 2, result.output
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and "exceeds the stability limit" in lines[0], result.output
        key = message.split(":")[0].lstrip("^").replace("\\", "")
        assert f"{key}: dt = " in lines[0], result.output
    # just inside: accepted
    accepted = {f"contact.{k}": v for k, v in PILE_CONFIG["contact"].items()}
    scene({"particles.count": 36, "particles.rotating": True, **accepted,
           "contact.tangential_damping": gamma / 1.2 * (1 - 1e-9)})


# --------------------------------------------------------------------------- the defaults still resolve
@pytest.mark.unit
@pytest.mark.parametrize("path", sorted(CONFIGS.glob("**/*.yaml")), ids=lambda p: p.name)
def test_every_shipped_config_resolves_with_its_extreme_sweep_points(path):
    config = load_config(path)
    resolved = resolve(config.scene)
    assert resolved.dt <= min(resolved.limits["dt_stability_normal"], resolved.limits["dt_stability_tangential"])
    # the sweeps vary count, friction and wall friction at the default gamma_s and dt: the most
    # contacted particle (N = ring capacity, mu = 0.5) must be accepted as well
    capacity = placement_capacity(resolved.drum_radius, resolved.radius)
    for count in (2, 3, 4, capacity):
        resolve(scene_with(config.scene, {"particles.count": count, "contact.friction": 0.5,
                                          "initial.angle": 0.0, "initial.orbital_rate": 0.0}))


@pytest.mark.unit
@pytest.mark.parametrize("rotating", [False, True])
@pytest.mark.parametrize("shape", ["sphere", "disk"])
@pytest.mark.parametrize("stiffness", [1e3, 1e4, 1e7])
def test_the_defaults_resolve_for_every_count_and_friction(rotating, shape, stiffness):
    for count in range(1, 41):
        for friction in (0.0, 0.5, 1.0):
            resolved = scene({"particles.count": count, "particles.rotating": rotating, "particles.shape": shape,
                              "contact.stiffness": stiffness, "contact.friction": friction})
            # the default gamma_s stays >= 3x inside the tangential limit (30 gamma_s/m of a rotating sphere)
            assert resolved.limits["dt_stability_tangential"] > 3.0 * resolved.dt
