"""Particles of unequal size (``particles.size_distribution``): the drawn sizes, the per-pair
effective masses, conservation, and the monodisperse scenes left as they were.

Tolerances: the collision numbers carry the O(omega0 dt) error of a contact that starts and
ends between steps (0.3 % for e_n = 0.9 at 50 steps per contact, tests/test_physics.py);
dt here is set by the smallest particle, so the larger partners get more steps per contact.
"""
import math

import numpy as np
import pytest

from drumsweep import engine
from drumsweep import kernels as k
from drumsweep.config import Scene, scene_with
from drumsweep.scene import ResolvedScene, SceneError, resolve, size_bounds, size_factors, size_mean_square

UNIFORM = {"kind": "uniform", "spread": 0.3, "seed": 4}
LOGNORMAL = {"kind": "lognormal", "spread": 0.2, "seed": 4}


def _scene(changes):
    return resolve(scene_with(Scene(), changes))


@pytest.mark.unit
@pytest.mark.parametrize("kind,spread", [("uniform", 0.3), ("lognormal", 0.2)])
def test_drawn_sizes_lie_within_bounds_and_match_the_distribution(kind, spread):
    factors = size_factors(kind, spread, 20000, seed=1)
    low, high = size_bounds(kind, spread)
    assert low <= factors.min() and factors.max() <= high
    # <f^2> of 20000 draws: its standard error is std(f^2)/sqrt(20000) < 0.003 here
    assert np.mean(factors**2) == pytest.approx(size_mean_square(kind, spread), abs=0.01)
    if kind == "uniform":
        assert np.mean(factors) == pytest.approx(1.0, abs=0.005)
    else:  # ln f is a normal cut at 2 sigma: mean 0, sd sigma sqrt(1 - 2 phi(2)*2/(Phi(2)-Phi(-2))) = 0.88 sigma
        assert np.mean(np.log(factors)) == pytest.approx(0.0, abs=0.005)
        assert np.std(np.log(factors)) == pytest.approx(0.8796 * spread, rel=0.02)
    np.testing.assert_array_equal(factors, size_factors(kind, spread, 20000, seed=1))  # the seed fixes them
    assert not np.array_equal(factors, size_factors(kind, spread, 20000, seed=2))


@pytest.mark.unit
def test_a_scene_s_sizes_masses_and_run_id():
    scene = _scene({"particles.count": 12, "particles.size_distribution": UNIFORM})
    radii, masses = scene.particle_radii, scene.particle_masses
    assert radii.shape == (12,) and scene.radius_min == pytest.approx(0.7 * scene.radius)
    np.testing.assert_allclose(masses, scene.mass * (radii / scene.radius) ** 3, rtol=1e-14)
    np.testing.assert_allclose(scene.particle_inertias, 0.4 * masses * radii**2, rtol=1e-14)
    # dt is the smallest possible particle's: its contact with the wall is 0.7^1.5 times the reference's
    reference = _scene({"particles.count": 12})
    assert scene.contact_time_pair == pytest.approx(0.7**1.5 * reference.contact_time_pair, rel=1e-12)
    assert ResolvedScene.from_dict(scene.to_dict()) == scene
    assert scene.run_id != _scene({"particles.count": 12, "particles.size_distribution": {**UNIFORM, "seed": 5}}).run_id
    # a monodisperse scene keeps the arrays and the run-id dict it had
    assert "size_distribution" not in reference.to_dict()["particles"]
    np.testing.assert_array_equal(reference.particle_radii, np.full(12, reference.radius))
    assert engine.particle_sizes(reference) is k.MONODISPERSE


@pytest.mark.unit
def test_a_bed_s_count_follows_the_mean_square_size():
    mono = _scene({"particles.fill": 0.3, "drum.diameter": 0.2})
    sized = _scene({"particles.fill": 0.3, "drum.diameter": 0.2, "particles.size_distribution": UNIFORM})
    assert sized.count == round(mono.count / (1 + 0.3**2 / 3))


@pytest.mark.unit
@pytest.mark.parametrize("changes,key", [
    ({"particles.count": 1}, "scene.particles.size_distribution"),
    ({"particles.count": 3, "particles.rotating": True, "contact.rolling_friction": 0.1},
     "scene.particles.size_distribution"),
    ({"particles.fill": 0.7, "drum.diameter": 0.2}, "scene.particles.fill"),
])
def test_what_sizes_cannot_do_is_refused_naming_the_key(changes, key):
    with pytest.raises(SceneError, match=key.replace(".", r"\.")):
        _scene({**changes, "particles.size_distribution": UNIFORM})


@pytest.mark.unit
def test_a_lognormal_wider_than_the_cut_allows_is_refused():
    from drumsweep.config import ConfigError, parse_config

    with pytest.raises(ConfigError, match="spread"):
        parse_config({"scene": {"particles": {"count": 3, "size_distribution": {"kind": "lognormal", "spread": 0.3}}}})


def _collision(restitution, steps_per_contact=50):
    scene = _scene({"particles.count": 2, "particles.size_distribution": UNIFORM, "drum.omega": 0.0,
                    "contact.restitution": restitution, "contact.wall_friction": 0.0, "contact.friction": 0.0,
                    "time.end": 0.05, "time.sample_interval": 1e-5, "time.steps_per_contact": steps_per_contact,
                    "gravity": 0.0, "outcome.early_stop": False})
    r_i, r_j = scene.particle_radii
    gap = 1e-4
    pos = np.array([[-r_i - 0.5 * gap, 0.0], [r_j + 0.5 * gap, 0.0]])
    vel = np.array([[0.2, 0.0], [-0.2, 0.0]])
    return scene, engine.simulate(scene, pos, vel, np.zeros(2))


@pytest.mark.parametrize("restitution", [0.9, 0.5])
def test_unequal_spheres_collide_with_the_set_restitution_and_conserve_momentum(restitution):
    scene, result = _collision(restitution, steps_per_contact=50 if restitution == 0.9 else 200)
    traj = result.trajectory
    m_i, m_j = scene.particle_masses
    assert abs(m_i / m_j - 1) > 0.3  # the partners really differ
    momentum = m_i * traj.velocity[:, 0, 0] + m_j * traj.velocity[:, 1, 0]
    assert np.abs(momentum - momentum[0]).max() < 1e-12 * m_i * 0.2
    after = traj.velocity[traj.time > 0.04]
    separation_speed = after[:, 1, 0] - after[:, 0, 0]
    assert separation_speed.std() < 1e-12  # contact over, free flight
    assert separation_speed[0] / 0.4 == pytest.approx(restitution, rel=0.01)


def test_the_contact_of_unequal_spheres_lasts_as_their_effective_mass_says():
    """t_c = pi / sqrt(k/m_eff - (gamma/2 m_eff)^2), m_eff = m_i m_j / (m_i + m_j)."""
    scene, result = _collision(0.9)
    m_i, m_j = scene.particle_masses
    m_eff = m_i * m_j / (m_i + m_j)
    zeta = -math.log(0.9) / math.hypot(math.pi, math.log(0.9))
    expected = math.pi / (math.sqrt(scene.stiffness / m_eff) * math.sqrt(1 - zeta**2))
    touching = (result.trajectory.position[:, 1, 0] - result.trajectory.position[:, 0, 0]) < sum(scene.particle_radii)
    measured = np.count_nonzero(touching) * scene.sample_interval
    assert measured == pytest.approx(expected, abs=2 * scene.sample_interval)  # 1e-5 s in ~1 ms
    # the reference pair (two particles of m_ref) would differ by far more than that
    assert abs(scene.contact_time_pair * (0.5 * scene.mass / m_eff) ** -0.5 - measured) > 10 * scene.sample_interval


def test_energy_of_an_elastic_gas_of_unequal_spheres_is_conserved():
    """e_n = 1, mu = mu_w = 0: the per-particle masses, inertias and radii of the kick, the
    forces and the energy agree (a wrong mass anywhere would feed or drain energy)."""
    scene = _scene({"particles.count": 10, "particles.rotating": True, "particles.size_distribution": UNIFORM,
                    "drum.omega": 0.0, "contact.restitution": 1.0, "contact.wall_friction": 0.0,
                    "contact.friction": 0.0, "time.end": 1.0, "time.sample_interval": 2e-4,
                    "outcome.early_stop": False})
    rng = np.random.default_rng(5)
    pos = engine.place_particles(scene, rng)
    result = engine.simulate(scene, pos, rng.normal(scale=0.5, size=pos.shape), np.zeros(10))
    traj = result.trajectory
    radii, masses = scene.particle_radii, scene.particle_masses
    kinetic = 0.5 * (masses * (traj.velocity**2).sum(axis=2)).sum(axis=1)
    potential = scene.gravity * (masses * traj.position[:, :, 1]).sum(axis=1)
    wall = np.clip(np.linalg.norm(traj.position, axis=2) + radii - scene.drum_radius, 0, None)
    upper = np.triu_indices(10, 1)
    gaps = np.linalg.norm(traj.position[:, :, None] - traj.position[:, None], axis=3)[:, upper[0], upper[1]]
    pair = np.clip((radii[:, None] + radii[None])[upper] - gaps, 0, None)
    energy = kinetic + potential + 0.5 * scene.stiffness * ((wall**2).sum(axis=1) + (pair**2).sum(axis=1))
    scale = energy[0] + scene.gravity * masses.sum() * scene.drum_radius  # energy above the floor
    assert result.outcome["status"] == "ok"
    assert np.count_nonzero(pair.max(axis=0) > 0) > 5  # pairs collided
    omega0_dt = math.sqrt(2 * scene.stiffness / masses.min()) * scene.dt
    assert np.abs(energy - energy[0]).max() / scale < omega0_dt**2 / 4  # the monodisperse gas' bound


def test_a_bed_of_unequal_spheres_settles_and_rolls():
    scene = _scene({"drum.diameter": 0.2, "drum.omega": 1.71, "particles.fill": 0.3, "particles.rotating": True,
                    "particles.size_distribution": {"kind": "uniform", "spread": 0.2, "seed": 3},
                    "contact.friction": 0.5, "contact.wall_friction": 0.5, "time.end": 2.0,
                    "time.sample_interval": 0.01, "time.settle_time": 0.5})
    result = engine.run_scene(scene)
    outcome = result.outcome
    assert outcome["status"] == "ok" and outcome["count"] == scene.count == 102
    assert outcome["form_of_motion"] in ("slumping", "rolling")
    assert 15.0 < outcome["dynamic_angle_deg"] < 45.0
    # the largest overlap stays a small part of the smallest radius
    assert result.extra["max_overlap_m"] < 0.1 * scene.radius_min
