"""Physics of one run against the closed forms of drumsweep.analytic, conservation laws and the
paper's reference values.

Tolerances: with k_n = 1e4 N/m the static overlap m g / k_n = 1.3e-6 m changes R = 0.045 m
by 3e-5, and with dt = t_c/50 Verlet's phase error per contact is O((omega0 dt)^2) ~ 4e-3 of
one contact, so the one-particle angles agree with the rigid theory to ~1e-3 deg; the
tolerances below leave one to two orders of magnitude of margin.
"""
import math

import numpy as np
import pytest

from drumsweep import analytic
from drumsweep.config import Contact, Drum, Initial, Outcome, Particles, Scene, Time
from drumsweep.engine import place_particles, run_scene, simulate
from drumsweep.scene import resolve

R = analytic.centre_radius(0.10, 0.01)  # 0.045 m


def one_particle(omega, wall_friction, end=2.0, **kw):
    return run_scene(resolve(Scene(drum=Drum(omega=omega), contact=Contact(wall_friction=wall_friction),
                                   time=Time(end=end), **kw)))


@pytest.mark.parametrize("wall_friction", [0.2, 0.35, 0.47, 0.55])
def test_first_turning_point_matches_full_sliding_theory(wall_friction):
    result = one_particle(60.0, wall_friction, end=1.0)
    expected = analytic.turning_angle_deg(wall_friction)
    assert result.outcome["first_turning_point_deg"] == pytest.approx(expected, abs=0.01)


def test_small_oscillation_about_the_fixpoint():
    phi0 = analytic.fixpoint_angle(0.47)
    result = one_particle(60.0, 0.47, end=5.0, initial=Initial(angle=phi0 + math.radians(2.0)))
    outcome = result.outcome
    centre = R + result.extra["max_overlap_m"]
    expected = analytic.small_oscillation_omega(0.47, centre)
    assert outcome["oscillation_omega_rad_s"] == pytest.approx(expected, rel=0.01)
    assert outcome["mean_phi_deg"] == pytest.approx(math.degrees(phi0), abs=0.05)
    assert outcome["amplitude_deg"] == pytest.approx(2.0, abs=0.05)


def test_released_at_the_fixpoint_it_stays():
    phi0 = analytic.fixpoint_angle(0.47)
    result = one_particle(60.0, 0.47, end=2.0, initial=Initial(angle=phi0))
    deviation = np.degrees(result.trajectory.phi_unwrapped[:, 0] - phi0)
    assert np.abs(deviation).max() < 0.1


def test_paper_fig1b_oscillation():
    """Omega = 1 rad/s, mu_w = 0.47: stick-slip oscillation about arctan(0.47) = 25.2 deg.

    The paper reads ~21 deg / 29 deg / 16.5 rad/s off its Fig. 1b.
    """
    outcome = one_particle(1.0, 0.47, end=10.0).outcome
    assert outcome["mean_phi_deg"] == pytest.approx(math.degrees(math.atan(0.47)), abs=0.5)
    low = outcome["mean_phi_deg"] - outcome["amplitude_deg"]
    high = outcome["mean_phi_deg"] + outcome["amplitude_deg"]
    assert low == pytest.approx(21.0, abs=1.0)
    assert high == pytest.approx(29.0, abs=1.0)
    assert outcome["oscillation_omega_rad_s"] == pytest.approx(16.5, rel=0.1)
    assert not outcome["centrifugal"]


def test_high_friction_goes_centrifugal_within_first_revolution():
    fast = one_particle(20.0, 0.9, end=10.0).outcome
    assert fast["centrifugal"] and fast["regime"] == "III"
    assert fast["revolutions_to_centrifugal"] <= 1.0
    # once stuck to a wall moving at Omega D/2, the centre orbits (D/2)/R = 1.11 times faster than Omega
    riding = one_particle(20.0, 0.9, end=3.0, outcome=Outcome(early_stop=False)).trajectory
    late = riding.time > 2.0
    rate = np.polyfit(riding.time[late], riding.phi_unwrapped[late, 0], 1)[0]
    assert rate / 20.0 == pytest.approx(0.05 / R, rel=0.005)
    slow = one_particle(12.0, 0.9, end=10.0).outcome  # below sqrt(g/R) = 14.8 rad/s
    assert not slow["centrifugal"] and slow["regime"] == "I"


def test_mirror_symmetry_of_the_drum_direction():
    forward = one_particle(30.0, 0.5, end=1.0).trajectory.phi_unwrapped[:, 0]
    backward = one_particle(-30.0, 0.5, end=1.0).trajectory.phi_unwrapped[:, 0]
    np.testing.assert_allclose(backward, -forward, atol=1e-9)


def _energy(scene, trajectory):
    pos, vel = trajectory.position, trajectory.velocity
    kinetic = 0.5 * scene.mass * (vel**2).sum(axis=(1, 2)) + 0.5 * scene.inertia * (trajectory.spin**2).sum(axis=1)
    potential = scene.mass * scene.gravity * pos[:, :, 1].sum(axis=1)
    wall = np.clip(np.linalg.norm(pos, axis=2) + scene.radius - scene.drum_radius, 0, None)
    upper = np.triu_indices(pos.shape[1], 1)
    gaps = np.linalg.norm(pos[:, :, None, :] - pos[:, None, :, :], axis=3)[:, upper[0], upper[1]]
    pair = np.clip(2 * scene.radius - gaps, 0, None)
    elastic = 0.5 * scene.stiffness * ((wall**2).sum(axis=1) + (pair**2).sum(axis=1))
    return kinetic + potential + elastic


def _elastic_gas(steps_per_contact):
    scene = resolve(Scene(drum=Drum(omega=0.0), particles=Particles(count=10, rotating=True),
                          contact=Contact(restitution=1.0, wall_friction=0.0, friction=0.0),
                          time=Time(end=1.0, steps_per_contact=steps_per_contact, sample_interval=2e-4),
                          outcome=Outcome(early_stop=False)))
    rng = np.random.default_rng(5)
    pos = place_particles(scene, rng)
    result = simulate(scene, pos, rng.normal(scale=0.5, size=pos.shape), np.zeros(10))
    energy = _energy(scene, result.trajectory)
    scale = energy[0] - 10 * scene.mass * scene.gravity * (-scene.drum_radius)  # energy above the floor
    return scene, np.abs(energy - energy[0]).max() / scale, result


def test_energy_is_conserved_without_dissipation():
    """e_n = 1, mu = mu_w = 0: Verlet keeps energy to O((omega0 dt)^2) and does not drift."""
    scene, error, result = _elastic_gas(50)
    assert result.outcome["status"] == "ok"
    omega0_dt = math.sqrt(2 * scene.stiffness / scene.mass) * scene.dt
    assert error < omega0_dt**2 / 4  # = 1.0e-3; measured 2.5e-4
    _, finer, _ = _elastic_gas(100)
    assert error / finer > 2.5  # second order: halving dt cuts the error ~4x


def _collision_scene(count, restitution, steps_per_contact):
    return resolve(Scene(drum=Drum(omega=0.0), particles=Particles(count=count),
                         contact=Contact(restitution=restitution, wall_friction=0.0, friction=0.0),
                         time=Time(end=0.1, sample_interval=1e-4, steps_per_contact=steps_per_contact),
                         gravity=0.0, outcome=Outcome(early_stop=False)))


# The contact starts and ends between steps, which perturbs the impulse by O(omega0 dt):
# measured 0.3 % (pair) and 0.06 % (wall) for e_n = 0.9 at the default 50 steps per contact,
# 2.1 % and 0.7 % for e_n = 0.5, which needs ~200 steps per contact to be within 0.2 %.
COLLISIONS = [(0.9, 50), (0.5, 200)]


@pytest.mark.parametrize("restitution,steps_per_contact", COLLISIONS)
def test_pair_collision_restitution(restitution, steps_per_contact):
    scene = _collision_scene(2, restitution, steps_per_contact)
    pos = np.array([[-0.01, 0.0], [0.01, 0.0]])
    vel = np.array([[0.2, 0.0], [-0.2, 0.0]])
    trajectory = simulate(scene, pos, vel, np.zeros(2)).trajectory
    after = trajectory.velocity[trajectory.time > 0.08]
    separation_speed = after[:, 1, 0] - after[:, 0, 0]
    assert separation_speed.std() < 1e-12  # contact over, free flight
    assert separation_speed[0] / 0.4 == pytest.approx(restitution, rel=0.01)


@pytest.mark.parametrize("restitution,steps_per_contact", COLLISIONS)
def test_wall_collision_restitution(restitution, steps_per_contact):
    scene = _collision_scene(1, restitution, steps_per_contact)
    trajectory = simulate(scene, np.array([[0.0, 0.0]]), np.array([[0.0, -0.5]]), np.zeros(1)).trajectory
    rebound = trajectory.velocity[trajectory.time > 0.095, 0, 1]
    assert rebound.std() < 1e-12 and rebound[0] > 0
    assert rebound[0] / 0.5 == pytest.approx(restitution, rel=0.01)


def test_non_rotating_particle_never_spins_and_rotating_one_rolls():
    still = one_particle(10.0, 0.5, end=0.5)
    assert np.all(still.trajectory.spin == 0.0)
    rolling = one_particle(10.0, 0.5, end=3.0, particles=Particles(rotating=True))
    # a smooth sphere rolls and rocks about the bottom: its mean angle stays near zero (paper section 3)
    assert abs(rolling.outcome["mean_phi_deg"]) < 2.0
    assert rolling.outcome["phi_max_deg"] < 20.0
    assert np.abs(rolling.trajectory.spin).max() > 10.0
