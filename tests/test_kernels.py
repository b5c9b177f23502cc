"""drumsweep.kernels against the NumPy reference in tests/reference.py."""
import math

import numpy as np
import pytest

from drumsweep import kernels as k
from drumsweep.config import Contact, Drum, Particles, Scene, Time
from drumsweep.engine import contact_workspace, kernel_parameters, sampled_run
from drumsweep.scene import resolve

from . import reference


def _scene(count, rotating, **contact):
    return resolve(Scene(drum=Drum(omega=7.0), particles=Particles(count=count, rotating=rotating),
                         contact=Contact(wall_friction=0.6, friction=0.4, **contact), time=Time(end=0.01)))


def _packed_state(scene, rng):
    """Particles pressed against the wall and each other, so every contact kind is active."""
    n = scene.count
    angles = np.linspace(-0.6, 0.6, n)
    distance = scene.centre_radius + 0.2 * scene.radius * rng.random(n)
    pos = np.column_stack([distance * np.sin(angles), -distance * np.cos(angles)])
    if n > 1:  # squeeze neighbours together
        pos *= 1.0
        spacing = 1.8 * scene.radius / scene.centre_radius
        angles = (np.arange(n) - (n - 1) / 2) * spacing
        pos = np.column_stack([distance * np.sin(angles), -distance * np.cos(angles)])
    vel = rng.normal(scale=0.3, size=(n, 2))
    spin = rng.normal(scale=20.0, size=n) if scene.rotating else np.zeros(n)
    return pos, vel, spin


def _reference_forces(scene, wall_speed):
    def forces_at(pos, vel, spin):
        return reference.contact_forces(
            pos, vel, spin, radius=scene.radius, drum_radius=scene.drum_radius, stiffness=scene.stiffness,
            damping_wall=scene.damping_wall, damping_pair=scene.damping_pair,
            tangential_damping=scene.tangential_damping,
            wall_friction=scene.wall_friction, friction=scene.friction, wall_speed=wall_speed,
            gravity=scene.gravity, mass=scene.mass, clamp=scene.clamp_normal_force)
    return forces_at


@pytest.mark.parametrize("count,rotating", [(1, False), (1, True), (5, True), (5, False)])
def test_many_forces_match_reference(count, rotating):
    scene = _scene(count, rotating)
    rng = np.random.default_rng(3)
    pos, vel, spin = _packed_state(scene, rng)
    params, iparams = kernel_parameters(scene)
    force = np.zeros((count, 2))
    torque = np.zeros(count)
    pairs = np.zeros((max(count * (count - 1) // 2, 1), 2), dtype=np.int64)
    n_pairs = k.build_neighbours(pos, 3 * scene.radius, pairs)
    k.many_forces(pos, vel, spin, force, torque, np.zeros(count), np.zeros(count, dtype=np.int32), pairs, n_pairs,
                  params, scene.clamp_normal_force, scene.wall_speed, scene.mass * scene.gravity, scene.omega,
                  k.PAPER_LAWS, contact_workspace(pos, params, iparams).history, k.MONODISPERSE)
    ref_force, ref_torque = _reference_forces(scene, scene.wall_speed)(pos, vel, spin)
    assert np.abs(ref_force).max() > 10 * scene.mass * scene.gravity  # contacts really act
    np.testing.assert_allclose(force, ref_force, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(torque, ref_torque, rtol=1e-12, atol=1e-18)


@pytest.mark.parametrize("count,rotating", [(1, False), (1, True), (4, True)])
def test_integrate_matches_reference_steps(count, rotating):
    """Forty steps of the kernel equal forty reference steps to rounding."""
    scene = _scene(count, rotating)
    rng = np.random.default_rng(11)
    pos, vel, spin = _packed_state(scene, rng)
    forces_at = _reference_forces(scene, scene.wall_speed)
    force, torque = forces_at(pos, vel, spin)
    ref = (pos.copy(), vel.copy(), spin.copy(), force, torque)
    for _ in range(scene.steps_per_sample):
        ref = reference.step(*ref, scene.dt, scene.mass, scene.inertia, rotating, forces_at)

    params, iparams = kernel_parameters(scene, n_steps=scene.steps_per_sample, stop_on=0)
    samples, summary = sampled_run(pos.copy(), vel.copy(), spin.copy(), params, iparams)
    s_pos, s_vel, s_spin = samples.pos, samples.vel, samples.spin
    assert summary[k.S_STEPS] == scene.steps_per_sample
    np.testing.assert_allclose(s_pos[-1], ref[0], rtol=0, atol=1e-13)
    np.testing.assert_allclose(s_vel[-1], ref[1], rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(s_spin[-1], ref[2], rtol=1e-9, atol=1e-8)


def test_tangential_force_is_capped_by_coulomb():
    assert k.tangential_force(-2.0, 1.0, 100.0, 0.3) == pytest.approx(0.3)
    assert k.tangential_force(2.0, 1.0, 100.0, 0.3) == pytest.approx(-0.3)
    assert k.tangential_force(1e-4, 1.0, 100.0, 0.3) == pytest.approx(-0.01)
    assert k.normal_force(-1e-6, -1.0, 1e4, 0.2, True) == 0.0
    assert k.normal_force(1e-6, -1.0, 1e4, 0.2, False) == pytest.approx(1e-2 - 0.2)


def test_wrap_and_drum_angle():
    assert k.wrap_angle(3.5) == pytest.approx(3.5 - 2 * math.pi)
    assert k.wrap_angle(-3.5) == pytest.approx(-3.5 + 2 * math.pi)
    # spin-up from rest to 10 rad/s over 1 s: 5 rad during the ramp, 10 after
    assert k.drum_angle(2.0, k.DrumProfile(0.0, 10.0, 10.0, 0.0, 1.0, 1.0)) == pytest.approx(15.0)
    assert k.drum_omega(0.25, k.DrumProfile(0.0, 8.0, 8.0, 0.0, 1.0, 1.0)) == pytest.approx(2.0)
    # constant drum: no ramp at all
    assert k.drum_omega(0.0, k.DrumProfile(7.0, 7.0, 7.0, 0.0, 0.0, 0.0)) == 7.0
    assert k.drum_angle(3.0, k.DrumProfile(7.0, 7.0, 7.0, 0.0, 0.0, 0.0)) == pytest.approx(21.0)


def test_drum_profile_up_and_down_integrates_to_its_angle():
    """A ramp 5 -> 25 rad/s over 20 s and back over 20 s: the angle is the integral of Omega(t)."""
    profile = k.DrumProfile(5.0, 25.0, 5.0, 0.0, 20.0, 40.0)
    assert k.drum_omega(10.0, profile) == pytest.approx(15.0)
    assert k.drum_omega(30.0, profile) == pytest.approx(15.0)
    assert k.drum_omega(50.0, profile) == 5.0
    t = np.linspace(0.0, 50.0, 200_001)
    omega = np.array([k.drum_omega(x, profile) for x in t])
    numeric = np.concatenate([[0.0], np.cumsum(0.5 * (omega[1:] + omega[:-1]) * np.diff(t))])
    np.testing.assert_allclose(k.drum_angles(t, profile), numeric, rtol=0, atol=1e-6)
    assert k.drum_angle(40.0, profile) == pytest.approx(600.0)  # two trapezoids of 300 rad
