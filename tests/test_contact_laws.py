"""The contact laws beyond the paper's (``contact.normal``, ``contact.tangential``,
``contact.rolling_friction`` / ``rolling_model``): closed forms they must reproduce.

Scenes are one particle in the default drum (d = 1 cm glass sphere, k_n = 1e4 N/m, t_c = 1.14 ms)
unless a test says otherwise; every tolerance states what sets it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumsweep import engine
from drumsweep import kernels as k
from drumsweep.config import ConfigError, Scene, load_config, parse_config, scene_with
from drumsweep.scene import SceneError, describe, hertz_contact, hertz_damping_factor, hertz_impact, resolve
from drumsweep.scene.contact import (
    clamped_restitution,
    damping_ratio,
    effective_modulus,
    effective_shear_modulus,
    mindlin_ratio,
)
from drumsweep.scene.stability import constant_torque_stop


def _scene(**changes):
    return resolve(scene_with(Scene(), {"outcome.early_stop": False, **changes}))


def _orbit_deg(scene):
    """The particle's angle phi [deg] at every sample of a run from the scene's own start."""
    run = engine.run_scene(scene)
    assert run.outcome["status"] == "ok"
    return np.degrees(run.trajectory.phi_unwrapped[:, 0])


AT_REST = {"drum.omega": 0.0}


# --------------------------------------------------------------------------- tangential spring
HELD = {**AT_REST, "contact.tangential": "spring", "contact.wall_friction": 0.5, "contact.wall_friction_static": 0.6}


def test_a_particle_released_at_rest_below_the_static_friction_angle_stays_there():
    """Non-rotating, drum at rest, the spring law with its default dashpot, mu_w,static = 0.6
    (arctan 0.6 = 30.96 deg), released at rest at 30 deg: its start state carries the wall
    contact's spring at the static load, xi = -m g sin(phi) / k_t (``engine.one_particle_contacts``),
    so the run starts in balance and the particle stays within 0.05 deg for 5 s (it does not move at
    all beyond round-off).  Started with a fresh contact instead, the load comes on at once and the
    spring-dashpot overshoots it past mu_static (by almost 2x at the default zeta_t = 0.034): it
    slides several degrees."""
    scene = _scene(**HELD, **{"initial.angle": math.radians(30.0), "time.end": 5.0})
    phi = _orbit_deg(scene)
    assert np.abs(phi - 30.0).max() < 0.05
    pos, vel, spin, contacts = engine.start_with_contacts(scene)
    assert contacts.wall[0, k.H_SHEAR] == pytest.approx(
        -scene.mass * scene.gravity * math.sin(math.radians(30.0)) / scene.tangential_stiffness, rel=1e-12)
    fresh = engine.simulate(scene, pos, vel, spin)  # no contact history
    assert 30.0 - math.degrees(fresh.trajectory.phi_unwrapped[-1, 0]) > 2.0


def test_a_particle_released_above_the_static_friction_angle_slides():
    """At 31.5 deg (tan = 0.613 > mu_w,static = 0.6) no spring force holds it: its start's spring is
    at the static cap and it slides at the dynamic mu_w = 0.5 with g (sin phi - 0.5 cos phi) =
    0.96 m/s^2, several degrees in 0.5 s."""
    phi = _orbit_deg(_scene(**HELD, **{"initial.angle": math.radians(31.5), "time.end": 0.5}))
    assert 31.5 - phi[-1] > 5.0


def test_viscous_law_creeps_where_the_spring_law_holds():
    """mu_w = 0.6 at 28 deg (tan = 0.53): the paper's viscous law creeps (v_rel = F_s / gamma_s
    below the cap), several degrees in 2 s; the spring law holds within its elastic deflection."""
    base = {**AT_REST, "contact.wall_friction": 0.6, "initial.angle": math.radians(28.0), "time.end": 2.0}
    creep = _orbit_deg(_scene(**base))
    spring_scene = _scene(**base, **{"contact.tangential": "spring"})
    held = _orbit_deg(spring_scene)
    assert 28.0 - creep[-1] > 2.0
    deflection = math.degrees(spring_scene.mass * spring_scene.gravity * math.sin(math.radians(28.0))
                              / spring_scene.tangential_stiffness / spring_scene.centre_radius)
    assert abs(held[-1] - 28.0) < 2.0 * deflection


def _contact_slip(run, scene):
    """Tangential velocity of the contact point, v.t + w r, at every sample [m/s]."""
    traj = run.trajectory
    x, y = traj.position[:, 0, 0], traj.position[:, 0, 1]
    dist = np.hypot(x, y)
    return (-traj.velocity[:, 0, 0] * y / dist + traj.velocity[:, 0, 1] * x / dist
            + traj.spin[:, 0] * scene.radius)


def _zero_crossing_period(time, signal):
    """Mean period of a signal from its upward zero crossings (linear interpolation)."""
    up = np.nonzero((signal[:-1] < 0) & (signal[1:] >= 0))[0]
    crossings = time[up] - signal[up] * (time[up + 1] - time[up]) / (signal[up + 1] - signal[up])
    assert crossings.size >= 4
    return float(np.mean(np.diff(crossings)))


@pytest.mark.parametrize("rotating", [False, True])
def test_tangential_spring_period(rotating):
    """A particle stuck at the bottom (mu_w = 2, gamma_s ~ 0), nudged along the wall: the contact
    point oscillates with period 2 pi sqrt(m_eff / k_t), m_eff = m / (1 + m r^2 / I) (2m/7 for
    a rotating sphere, m without rotation).

    Tolerance 1e-3: velocity Verlet's phase error (omega dt)^2 / 24 is 1e-4 at dt = 2e-5 s,
    and the pendulum of the curved wall adds g/R / (k_t/m_t) < 1e-4.
    """
    scene = _scene(**AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                 "contact.tangential_damping": 1e-9, "particles.rotating": rotating,
                                 "initial.orbital_rate": 1e-3 / 0.045, "time.dt": 2e-5,
                                 "time.sample_interval": 2e-5, "time.end": 0.02})
    run = engine.run_scene(scene)
    m_eff = scene.mass / (1.0 + scene.mass * scene.radius**2 / scene.inertia) if rotating else scene.mass
    expected = 2.0 * math.pi * math.sqrt(m_eff / scene.tangential_stiffness)
    period = _zero_crossing_period(run.trajectory.time, _contact_slip(run, scene))
    assert period == pytest.approx(expected, rel=1e-3)


def test_spring_energy_is_conserved_without_damping():
    """e_n = 1, gamma_s ~ 0 and a contact that never slides: kinetic, gravitational, normal-spring
    and tangential-spring energy (1/2 k_t xi^2, xi read from the contact history) add up to a
    constant.  Velocity Verlet keeps it within (omega dt)^2 ~ 3e-3 of the oscillation's energy
    (no drift): the bound is 1e-2 of it, over 50 tangential periods.
    """
    scene = _scene(**AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                 "contact.restitution": 1.0, "contact.tangential_damping": 1e-12,
                                 "particles.rotating": True, "time.end": 1.0})
    pos, vel, spin = engine.one_particle_start(scene)
    tangential_speed = 5e-3
    vel[0] = (tangential_speed, 0.0)  # at the bottom, t = (1, 0)
    params, iparams = engine.kernel_parameters(scene)
    laws = engine.contact_laws(scene)
    work = engine.contact_workspace(pos, params, iparams, pairs=False)
    force, torque, wall_normal, contacts, history = (work.force, work.torque, work.wall_normal, work.contacts,
                                                     work.history)
    k.many_forces(pos, vel, spin, force, torque, wall_normal, contacts, work.pairs, 0, params, False, 0.0,
                  scene.mass * scene.gravity, 0.0, laws, history, k.MONODISPERSE)
    history.wall[:] = 0.0

    def energy():
        overlap = math.hypot(*pos[0]) + scene.radius - scene.drum_radius
        return (0.5 * scene.mass * (vel[0] ** 2).sum() + 0.5 * scene.inertia * spin[0] ** 2
                + scene.mass * scene.gravity * pos[0, 1] + 0.5 * scene.stiffness * max(overlap, 0.0) ** 2
                + 0.5 * scene.tangential_stiffness * history.wall[0, k.H_SHEAR] ** 2)

    oscillation = 0.5 * scene.tangential_mass_wall * tangential_speed**2
    start = energy()
    period_steps = 2.0 * math.pi * math.sqrt(scene.tangential_mass_wall / scene.tangential_stiffness) / scene.dt
    deviations = []
    for block in range(50):
        k.advance_one(pos, vel, spin, force, torque, wall_normal, contacts, params, True, False, block * 37, 37,
                      laws, history)
        deviations.append(energy() - start)
    assert 50 * 37 > 10 * period_steps  # many periods covered
    assert history.wall[0, k.H_SLIDING] == 0.0  # it stuck throughout
    assert max(abs(d) for d in deviations) < 1e-2 * oscillation


def test_pair_history_moves_with_its_pair_when_the_list_is_rebuilt():
    """``rebuild_keeping_history`` gives every pair of the new list the history its (i, j) had in
    the old list, and zeros to pairs new to the list (a dict keyed by (i, j) as the reference)."""
    for cells in (False, True):  # all pairs tested, or the cell list: the same rows
        rng = np.random.default_rng(5)
        n = 12
        drum_radius = 0.05
        pos = rng.uniform(-0.03, 0.03, size=(n, 2))
        rows = n * (n - 1) // 2
        history = k.ContactHistory(np.zeros((n, k.N_HISTORY)), np.zeros((rows, k.N_HISTORY)),
                                   np.zeros((rows, 2), dtype=np.int64), np.zeros((rows, k.N_HISTORY)))
        pairs = np.zeros((rows, 2), dtype=np.int64)
        reach = 0.02  # 15 pairs of 66 listed; after the move below, 9 of them stay and 2 are new
        side = k.cell_grid_size(drum_radius, reach)
        grid = np.zeros(side * side + 1 + 2 * n if cells else 1, dtype=np.int64)
        n_pairs = k.build_neighbours(pos, reach, pairs)
        history.pair[:n_pairs] = rng.normal(size=(n_pairs, k.N_HISTORY))
        before = {(int(i), int(j)): history.pair[p].copy() for p, (i, j) in enumerate(pairs[:n_pairs])}
        pos += rng.normal(scale=0.01, size=pos.shape)
        count = k.rebuild_keeping_history(pos, reach, drum_radius, pairs, n_pairs, grid, history)
        assert 0 < count and 0 < len(before)
        kept = 0
        for p in range(count):
            key = (int(pairs[p, 0]), int(pairs[p, 1]))
            expected = before.get(key, np.zeros(k.N_HISTORY))
            np.testing.assert_array_equal(history.pair[p], expected)
            kept += key in before
        assert 0 < kept < count  # some pairs stayed, some are new


def test_a_pile_comes_to_rest_under_the_spring_laws_and_creeps_under_the_paper_s():
    """Six rotating particles settled in a drum at rest (mu = mu_w = 0.5), then run on with the
    drum at rest (velocities zeroed, the contacts' settled history kept).  With the shear spring and
    epsd rolling (mu_r = 0.1) every pair and wall contact holds its share of the load in its history
    and the pile is at rest (< 1e-8 m/s after 0.5 s); the paper's viscous law needs slip to carry
    any shear, so the pile still creeps at > 1e-4 m/s.
    """
    base = {**AT_REST, "particles.count": 6, "particles.rotating": True, "contact.friction": 0.5,
            "contact.wall_friction": 0.5, "time.end": 0.5, "time.settle_time": 0.3}
    final_speed = {}
    for label, changes in (("spring", {"contact.tangential": "spring", "contact.rolling_friction": 0.1}),
                           ("viscous", {})):
        run = engine.run_scene(_scene(**base, **changes))
        assert run.outcome["status"] == "ok"
        final_speed[label] = np.hypot(run.trajectory.velocity[-1, :, 0], run.trajectory.velocity[-1, :, 1]).max()
    assert final_speed["spring"] < 1e-8
    assert final_speed["viscous"] > 1e-4


# --------------------------------------------------------------------------- rolling resistance
ROLLING = {**AT_REST, "particles.rotating": True, "contact.tangential": "spring", "contact.wall_friction": 1.0,
           "contact.rolling_friction": 0.2}  # mu_r = 0.2: arctan = 11.31 deg


@pytest.mark.parametrize("angle_deg,holds", [(10.5, True), (12.5, False)])
def test_epsd_rolling_holds_while_tan_phi_is_below_mu_r(angle_deg, holds):
    """A rotating sphere on the drum at rest (mu_w = 1: it cannot slide) is held by the rolling
    torque while r m g sin(phi) <= mu_r r m g cos(phi), i.e. tan(phi) <= mu_r.

    Held: it turns only by the rolling spring's deflection M / k_r (~5e-4 rad of spin, 0.003 deg
    of orbit) and the shear spring's; above, it rolls down with g (sin phi - mu_r cos phi) / 1.4
    = 0.15 m/s^2 (several degrees in 0.5 s).
    """
    phi = _orbit_deg(_scene(**ROLLING, **{"initial.angle": math.radians(angle_deg), "time.end": 0.5}))
    if holds:
        assert abs(phi[-1] - angle_deg) < 0.02
    else:
        assert angle_deg - phi[-1] > 2.0


CONSTANT_TORQUE = {**ROLLING, "contact.rolling_friction": 0.3, "contact.rolling_model": "constant_torque"}


def test_constant_torque_rolling_holds_a_sphere_below_arctan_mu_r_without_creep():
    """Drum at rest, mu_w = 1 with the spring law (the contact point cannot slide or creep), mu_r = 0.3
    (arctan 0.3 = 16.7 deg): a rotating sphere at rest at 14 deg, its spin kicked to 2 rad/s at t = 0.
    Below the cap the rolling torque is the one that stops w_rel within the step (one particle: the
    whole one-step stop, C_r = I / dt, and the wall shear torque cancelled), so the kick is gone in a
    step, the shear spring's swing decays (zeta_t = 0.034), and from 0.5 s on the particle does not
    move: < 0.001 deg over 10 s (the former continuous form crept at M / C_r, 1.8 deg in 0.5 s at
    10.5 deg with mu_r = 0.2; docs/contact-laws.md).  Its spin stays at zero to round-off (no chatter)."""
    scene = _scene(**CONSTANT_TORQUE, **{"initial.angle": math.radians(14.0), "time.end": 10.5})
    assert scene.rolling_damping_wall == pytest.approx(scene.inertia / scene.dt, rel=1e-12)
    pos, vel, spin, contacts = engine.start_with_contacts(scene)
    spin[0] = 2.0
    run = engine.simulate(scene, pos, vel, spin, contacts=contacts)
    traj = run.trajectory
    late = traj.time >= 0.5
    phi = np.degrees(traj.phi_unwrapped[late, 0])
    assert abs(phi[-1] - phi[0]) < 1e-3
    assert np.abs(traj.spin[late, 0]).max() * scene.radius < 1e-12


def test_constant_torque_rolling_lets_a_sphere_above_arctan_mu_r_roll_down_to_a_hold():
    """Released at 18 deg (tan = 0.325 > mu_r = 0.3) the sphere rolls down the drum's wall, braked by
    the capped torque mu_r r f_n, until it is held below arctan mu_r = 16.7 deg (its swing carries it
    lower); then it stays (< 0.001 deg over the last 5 s)."""
    scene = _scene(**CONSTANT_TORQUE, **{"initial.angle": math.radians(18.0), "time.end": 6.0})
    phi = _orbit_deg(scene)
    time = np.arange(len(phi)) * scene.sample_interval
    assert phi[-1] < math.degrees(math.atan(0.3)) - 0.1
    assert abs(phi[-1] - phi[time >= 1.0][0]) < 1e-3


def test_constant_torque_stops_a_share_of_w_rel_that_no_rolling_mode_overshoots():
    """C_r = f I_eff / dt with f = 1 over the fastest rolling mode of the most-contacted particle in
    units of I_eff / dt (``stability.rolling_modes``): the wall alone 1; a ring particle 4 x 1/2 + 1 = 3;
    a packed-bed particle 9 x 1/2 = 4.5.  Then c dt <= 1 in every mode: w_rel decays to zero at most,
    never past it."""
    assert constant_torque_stop(1) == 1.0
    assert constant_torque_stop(3) == pytest.approx(1.0 / 3.0)
    assert constant_torque_stop(20) == pytest.approx(2.0 / 9.0)
    scene = _scene(**{**CONSTANT_TORQUE, "particles.count": 20, "contact.friction": 0.5})
    assert scene.rolling_damping_pair == pytest.approx(2.0 / 9.0 * 0.5 * scene.inertia / scene.dt, rel=1e-12)
    assert "dt_stability_rolling" not in scene.limits


def test_rolling_friction_needs_rotating_particles():
    with pytest.raises(SceneError, match="scene.contact.rolling_friction"):
        _scene(**{"contact.rolling_friction": 0.1})


# --------------------------------------------------------------------------- Hertz
def test_hertz_impact_closed_forms():
    """The dimensionless Hertz impact: undamped, tau_c = 2 (5/4)^0.4 B(2/5, 1/2) / 2.5 = 3.2181 and
    x_max = (5/4)^0.4; damped with ``hertz_damping_factor``, e_n is recovered within 1e-5."""
    e_undamped, tau, x_max = hertz_impact(0.0)
    beta = math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9)
    assert tau == pytest.approx(2.0 * 1.25**0.4 * beta / 2.5, rel=1e-5)
    assert x_max == pytest.approx(1.25**0.4, rel=1e-5)
    assert e_undamped == pytest.approx(1.0, abs=1e-6)
    for restitution in (0.3, 0.9):
        assert hertz_impact(hertz_damping_factor(restitution))[0] == pytest.approx(restitution, abs=1e-5)


def _hertz_impact_run(speed):
    """One radial impact on the wall at ``speed`` (g = 0, mu_w = 0): (contact time, e_n, scene)."""
    # the drum turns only so that the stability guard's speed limit (from the wall speed) admits
    # 3 m/s; with mu_w = 0 the wall's motion does not reach the particle
    scene = _scene(**{"contact.normal": "hertz", "contact.wall_friction": 0.0, "gravity": 0.0,
                      "time.dt": 1e-5, "time.sample_interval": 1e-5, "time.end": 0.005})
    gap = 2e-4
    pos = np.array([[0.0, -(scene.centre_radius - gap)]])
    vel = np.array([[0.0, -speed]])
    run = engine.simulate(scene, pos, vel, np.zeros(1))
    assert run.outcome["status"] == "ok"
    traj = run.trajectory
    overlap = np.hypot(traj.position[:, 0, 0], traj.position[:, 0, 1]) + scene.radius - scene.drum_radius
    inside = np.nonzero(overlap > 0)[0]
    first, last = inside[0], inside[-1]
    assert np.all(overlap[first:last + 1] > 0)  # one contact
    t = traj.time
    t_in = t[first - 1] + (t[first] - t[first - 1]) * -overlap[first - 1] / (overlap[first] - overlap[first - 1])
    t_out = t[last] + (t[last + 1] - t[last]) * overlap[last] / (overlap[last] - overlap[last + 1])
    v_in = -traj.velocity[first - 1, 0, 1]
    v_out = traj.velocity[last + 1, 0, 1]
    return t_out - t_in, v_out / v_in, scene


def test_hertz_contact_time_scales_as_v_to_the_minus_one_fifth_and_e_n_holds():
    """Impacts at 0.3, 1 and 3 m/s: the contact time follows t_c = tau_c (m / k_h)^0.4 v^-0.2
    (slope -0.2 in log-log within 0.005, each within 0.5 % of the closed form) and e_n = 0.9 at
    every speed within 0.5 % (dt = 1e-5 s is 1/90 to 1/145 of these contacts: Verlet's error on
    them is ~(pi / 90)^2 / 4 = 3e-4)."""
    speeds = np.array([0.3, 1.0, 3.0])
    results = [_hertz_impact_run(v) for v in speeds]
    times = np.array([r[0] for r in results])
    scene = results[0][2]
    slope = np.polyfit(np.log(speeds), np.log(times), 1)[0]
    assert slope == pytest.approx(-0.2, abs=0.005)
    for v, (duration, restitution, _) in zip(speeds, results, strict=True):
        expected, _ = hertz_contact(scene.hertz_stiffness, scene.mass, scene.hertz_damping_factor, v)
        assert duration == pytest.approx(expected, rel=5e-3)
        assert restitution == pytest.approx(scene.restitution, rel=5e-3)


def test_hertz_default_stiffness_matches_the_linear_contact_time_at_1_m_s():
    """contact.hertz_stiffness's default: the default sphere's Hertz contact at 1 m/s lasts as
    long as the linear default's t_c (within 1 %)."""
    scene = _scene(**{"contact.normal": "hertz"})
    linear = _scene()
    duration, _ = hertz_contact(scene.hertz_stiffness, scene.mass, scene.hertz_damping_factor, 1.0)
    assert duration == pytest.approx(linear.contact_time_wall, rel=0.01)


def test_hertz_energy_is_conserved_with_e_n_1():
    """e_n = 1, mu_w = 0: a particle bouncing about the drum under gravity keeps its energy
    (kinetic + gravitational, sampled out of contact) within 1e-3 of its impact energy
    m g R + m v0^2 / 2 over 1 s of bounces.  Within a contact Verlet's energy error is
    ~(pi / 50)^2 = 4e-3 of it, but the scheme is time-reversible: what is left after a contact
    is far smaller, and it does not add up (no drift)."""
    scene = _scene(**AT_REST, **{"contact.normal": "hertz", "contact.restitution": 1.0,
                                 "contact.wall_friction": 0.0, "time.end": 1.0})
    # from the drum's centre, thrown sideways: it bounces about the lower wall
    run = engine.simulate(scene, np.zeros((1, 2)), np.array([[0.4, 0.0]]), np.zeros(1))
    assert run.outcome["status"] == "ok"
    traj = run.trajectory
    free = ~traj.wall_contact[:, 0] & (np.hypot(traj.position[:, 0, 0], traj.position[:, 0, 1])
                                       < scene.centre_radius - 1e-4)
    energy = 0.5 * scene.mass * (traj.velocity[:, 0] ** 2).sum(axis=1) + scene.mass * scene.gravity \
        * traj.position[:, 0, 1]
    contacts = np.count_nonzero(np.diff(traj.wall_contact[:, 0].astype(int)) == 1)
    assert contacts >= 5 and free.sum() > 100
    impact_energy = scene.mass * (scene.gravity * scene.centre_radius + 0.5 * 0.4**2)
    assert np.max(np.abs(energy[free] - energy[0])) < 1e-3 * impact_energy


# --------------------------------------------------------------------------- sliding to rolling
@pytest.mark.parametrize("shape,ratio", [("sphere", 5.0 / 7.0), ("disk", 2.0 / 3.0)])
@pytest.mark.parametrize("tangential", ["viscous", "spring"])
def test_a_sliding_particle_ends_rolling_at_its_closed_form_speed(shape, ratio, tangential):
    """g = 0, drum at rest, a rotating particle launched along the wall at 0.5 m/s without spin:
    friction at the contact conserves I w - m r v_t, so it rolls (v_t + w r = 0) at
    v0 / (1 + I / (m r^2)): 5/7 v0 for a sphere, 2/3 for a disk.  Rolling
    to 2e-4 v0: the viscous law carries the residual shear that the turning tangent asks for
    only by slipping (v_rel = F_s / gamma_s)."""
    v0 = 0.5
    scene = _scene(**AT_REST, **{"particles.rotating": True, "particles.shape": shape, "gravity": 0.0,
                                 "contact.wall_friction": 0.5, "contact.tangential": tangential,
                                 "initial.orbital_rate": v0 / 0.045, "time.end": 0.3})
    run = engine.run_scene(scene)
    traj = run.trajectory
    # once it rolls, the spring law's contact swings about the rolling state with its spring's
    # period 2 pi sqrt(m_t / k_t) (31 ms for the disk), damped by zeta_t = 0.034 only: the last two
    # periods' mean is the state it swings about (the viscous law has no swing)
    period = 2.0 * math.pi * math.sqrt(scene.tangential_mass_wall / (2.0 / 7.0 * scene.stiffness))
    last = traj.time >= traj.time[-1] - 2.0 * period
    x, y = traj.position[last, 0, 0], traj.position[last, 0, 1]
    dist = np.hypot(x, y)
    v_t = (-traj.velocity[last, 0, 0] * y + traj.velocity[last, 0, 1] * x) / dist
    # the particle sinks into the wall by h = m v^2 / (R k_n) (1.1e-4 m for the disk, which is
    # 150x heavier per metre than the sphere), and the radial normal force keeps m |x| v_t: v_t
    # drops by R / (R + h) (0.24 % for the disk).  h shrinks again as the particle slows, while
    # friction acts, so this accounts for most of it, not all: 1e-3 (the sphere agrees to 2e-5)
    start_v_t = v0 * scene.centre_radius / dist
    assert np.mean(v_t + traj.spin[last, 0] * scene.radius) == pytest.approx(0.0, abs=2e-4 * v0)  # rolling
    assert np.mean(v_t / start_v_t) == pytest.approx(ratio, rel=1e-3)


# --------------------------------------------------------------------------- config and check
def test_static_friction_below_the_dynamic_one_is_refused():
    with pytest.raises(ConfigError, match="contact.wall_friction_static: 0.4 is below wall_friction = 0.47"):
        parse_config({"scene": {"contact": {"tangential": "spring", "wall_friction_static": 0.4}}})
    with pytest.raises(ConfigError, match="contact.friction_static: only used by tangential: spring"):
        parse_config({"scene": {"contact": {"friction_static": 0.4}}})


def test_laws_enter_the_run_id_only_when_chosen():
    paper = _scene()
    assert _scene(**{"contact.hertz_stiffness": 1e6}).run_id == paper.run_id  # unused by the linear law
    assert "normal" not in paper.to_dict()["contact"]
    hertz = _scene(**{"contact.normal": "hertz"})
    assert hertz.run_id != paper.run_id
    assert hertz.to_dict()["contact"]["hertz_stiffness"] == 5.7e5


def test_check_lists_each_law_with_its_constants_and_time_scales():
    scene = _scene(**{"particles.count": 4, "particles.rotating": True, "contact.normal": "hertz",
                      "contact.tangential": "spring", "contact.rolling_friction": 0.1})
    rows = dict(describe(scene))
    assert f"k_t = {scene.tangential_stiffness:.4g} N/m" in rows["tangential spring"]
    assert f"k_h = {scene.hertz_stiffness:.4g} N/m^1.5" in rows["Hertz normal law"]
    assert f"k_r = {scene.rolling_stiffness_wall:.4g}" in rows["rolling (epsd)"]
    assert f"dt <= {scene.limits['dt_stability_rolling']:.4g} s" in rows["stability limit (rolling)"]
    assert scene.tangential_stiffness == pytest.approx(2.0 / 7.0 * scene.stiffness)
    assert scene.rolling_stiffness_pair == pytest.approx(2.25 * scene.stiffness * 0.1**2 * (scene.radius / 2) ** 2)


# --------------------------------------------------------------------------- where the wall speed is taken
@pytest.mark.parametrize("wall_speed_at", ["contact", "centre"])
def test_a_particle_riding_with_the_wall_orbits_at_the_wall_speed_s_rate(wall_speed_at):
    """Non-rotating, mu_w = 1, Omega = 30 rad/s (twice Omega_c): stuck to the wall, the particle's
    centre moves at the wall speed, so it orbits at Omega R_drum / R = Omega D/(2R) = 1.111 Omega
    (contact) or at Omega (centre: the wall speed Omega R).  Its creep under the viscous law is
    m g / gamma_s = 2.3 mm/s at most against 1.5 m/s, 0.15 %, and averages out over the
    revolutions: 0.3 % tolerance."""
    omega = 30.0
    scene = _scene(**{"drum.omega": omega, "contact.wall_friction": 1.0, "contact.wall_speed_at": wall_speed_at,
                      "time.end": 2.0})
    run = engine.run_scene(scene)
    assert run.outcome["centrifugal"]
    late = run.trajectory.time >= 1.0
    time, phi = run.trajectory.time[late], run.trajectory.phi_unwrapped[late, 0]
    rate = (phi[-1] - phi[0]) / (time[-1] - time[0])
    expected = omega * (1.0 if wall_speed_at == "centre" else scene.drum_radius / (scene.drum_radius - scene.radius))
    assert rate == pytest.approx(expected, rel=3e-3)
    assert ("wall_speed_at" in scene.to_dict()["contact"]) == (wall_speed_at == "centre")
    if wall_speed_at == "centre":
        assert "wall speed" in dict(describe(scene))
        assert type(scene).from_dict(scene.to_dict()) == scene
    else:
        assert scene.run_id == _scene(**{"drum.omega": omega, "contact.wall_friction": 1.0, "time.end": 2.0}).run_id


# --------------------------------------------------------------------------- the start's forces
@pytest.mark.parametrize("laws", [{}, {"contact.tangential": "spring"},
                                  {"contact.tangential": "spring", "contact.rolling_friction": 0.05,
                                   "contact.rolling_model": "epsd"}])
def test_the_start_forces_are_those_of_a_contact_that_has_not_slipped_on_both_paths(laws):
    """At t = 0 a particle rests in the wall's static overlap m g / k_n while the wall already
    moves at Omega R_drum.  No step has been taken, so a fresh spring law's force is its dashpot's
    alone, F_t = gamma_s v_rel with v_rel = Omega R_drum, as the paper's viscous law's (the same
    product; 1.6e-3 N at 1 mm/s with the viscous gamma_s, under mu |f_n| = 6.4e-3 N; the spring's
    own dashpot is 24x smaller, so a spring stretched by one step, k_t v_rel dt, would double
    it); an epsd law's rolling spring has no torque yet, only
    its dashpot C_r w_rel acts, with w_rel = -Omega (a spring turned by one step would add
    k_r Omega dt).  The one-particle start (a zero-length step of advance_one) and the
    N-particle start (wall_forces) give the same bits."""
    scene = _scene(**{"drum.omega": 0.02, "particles.rotating": True, "contact.wall_friction": 0.5, **laws})
    params, iparams = engine.kernel_parameters(scene)
    drum_radius, radius = params[k.P_DRUM_RADIUS], params[k.P_RADIUS_MAX]
    weight = params[k.P_GRAVITY] / params[k.P_INV_MASS]
    pos = np.array([[0.0, -(drum_radius - radius) - weight / params[k.P_STIFFNESS]]])
    vel, spin = np.zeros((1, 2)), np.zeros(1)
    forces = {}
    for path, start in (("one", k.start_one), ("many", k.start_many)):
        work = engine.contact_workspace(pos, params, iparams, pairs=path == "many")
        start(pos.copy(), vel.copy(), spin.copy(), params, iparams, False, engine.contact_laws(scene),
              k.MONODISPERSE, work)
        forces[path] = (work.force.copy(), work.torque.copy(), work.wall_normal.copy())
    for one, many in zip(forces["one"], forces["many"]):
        np.testing.assert_array_equal(one, many)
    force, torque, wall_normal = forces["one"]
    wall_speed = params[k.P_OMEGA] * params[k.P_WALL_SPEED_RADIUS]
    dashpot = params[k.P_TANGENTIAL_DAMPING] * wall_speed
    assert dashpot < 0.5 * wall_normal[0]  # the contact sticks: its force is the dashpot's
    assert force[0, 0] == pytest.approx(dashpot, rel=1e-12)  # along +x, the wall's motion at the bottom
    assert force[0, 1] == pytest.approx(wall_normal[0] - weight, abs=1e-12 * weight)
    rolling_dashpot = params[k.P_ROLLING_DAMPING_WALL] * params[k.P_OMEGA] if "contact.rolling_model" in laws else 0.0
    # r x F_t at the contact point below the centre, and the rolling resistance's dashpot alone
    assert torque[0] == pytest.approx(radius * dashpot + rolling_dashpot, rel=1e-12)


# --------------------------------------------------------------------------- the start carries the contacts' history
def test_a_settled_pile_starts_in_balance_under_the_spring_law():
    """Ten rotating particles settled under the spring law (mu = mu_w = 0.5, epsd mu_r = 0.1) with the
    drum at rest: settling goes on until the pile is at rest (every particle < 1e-9 m/s,
    ``engine.SETTLED_SPEED_HELD``), and the start state carries every contact's history, the pairs
    by (i, j).  The run's start forces (spring forces of the kept history, no dashpot: the velocities
    are zero) then balance gravity on every particle to < 1e-6 m g, and the torques to < 1e-6 m g r.
    A fresh start (no history) would leave each contact's shear load to be picked up again: net
    forces of order m g."""
    scene = _scene(**AT_REST, **{"particles.count": 10, "particles.rotating": True, "contact.friction": 0.5,
                                 "contact.wall_friction": 0.5, "contact.tangential": "spring",
                                 "contact.rolling_friction": 0.1, "time.end": 0.1})
    assert scene.settle_time == 2.0  # the spring law's default: the pile settles until it is at rest
    pos, vel, spin, contacts = engine.start_with_contacts(scene)
    assert contacts.pairs.shape[0] >= 5 and np.all(contacts.pairs[:, 0] < contacts.pairs[:, 1])
    assert not vel.any() and not spin.any()
    weight = scene.mass * scene.gravity

    def start_forces(history):
        params, iparams = engine.kernel_parameters(scene)
        work = engine.contact_workspace(pos, params, iparams)
        history.copy().load(work, pos, params)
        k.start_many(pos.copy(), vel.copy(), spin.copy(), params, iparams, False, engine.contact_laws(scene),
                     k.MONODISPERSE, work)
        return np.hypot(work.force[:, 0], work.force[:, 1]).max() / weight, np.abs(work.torque).max() / (
            weight * scene.radius)

    force, torque = start_forces(contacts)
    assert force < 1e-6 and torque < 1e-6
    assert start_forces(engine.ContactState.fresh(scene.count))[0] > 0.1
    run = engine.simulate(scene, pos, vel, spin, contacts=contacts)
    assert np.hypot(run.trajectory.velocity[:, :, 0], run.trajectory.velocity[:, :, 1]).max() < 1e-8


# --------------------------------------------------------------------------- the spring's own dashpot and slip rule
@pytest.mark.unit
def test_the_spring_law_s_default_dashpot_has_the_normal_law_s_damping_ratio_at_every_contact():
    """gamma_s = 2 zeta sqrt(m_t k_t) with zeta = beta / omega0 of e_n = 0.9 (0.0335), at the wall (m_t)
    and for a pair (m_t / 2), instead of the viscous law's 5 m_t / t_c (ratio 0.80 at the wall for a
    rotating sphere, 1.12 for a pair, 1.49 without rotation); tangential_damping overrides it."""
    zeta = -math.log(0.9) / math.hypot(math.pi, math.log(0.9))
    assert damping_ratio(0.9) == pytest.approx(zeta, rel=1e-15) and zeta == pytest.approx(0.03352, abs=1e-5)
    for rotating in (False, True):
        scene = _scene(**{"contact.tangential": "spring", "particles.rotating": rotating, "particles.count": 4})
        for gamma, m_t in ((scene.tangential_damping, scene.tangential_mass_wall),
                           (scene.tangential_damping_pair, scene.tangential_mass_pair)):
            assert gamma / (2.0 * math.sqrt(m_t * scene.tangential_stiffness)) == pytest.approx(zeta, rel=1e-12)
        params, _ = engine.kernel_parameters(scene)
        assert (params[k.P_TANGENTIAL_DAMPING], params[k.P_TANGENTIAL_DAMPING_PAIR]) == (
            scene.tangential_damping, scene.tangential_damping_pair)
        viscous = _scene(**{"particles.rotating": rotating})
        assert viscous.tangential_damping / scene.tangential_damping > 20
    given = _scene(**{"contact.tangential": "spring", "contact.tangential_damping": 3.0})
    assert (given.tangential_damping, given.tangential_damping_pair) == (3.0, 3.0)
    half = _scene(**{"contact.tangential": "spring", "contact.tangential_damping_ratio": 0.5})
    assert half.tangential_damping / (2.0 * math.sqrt(half.tangential_mass_wall * half.tangential_stiffness)) \
        == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(ConfigError, match="contact.tangential_damping: give tangential_damping"):
        parse_config({"scene": {"contact": {"tangential": "spring", "tangential_damping": 1.0,
                                            "tangential_damping_ratio": 0.1}}})


@pytest.mark.parametrize("rotating", [False, True])
def test_the_spring_law_s_oscillation_decays_at_its_damping_ratio(rotating):
    """A particle stuck at the bottom (mu_w = 2), nudged along the wall at 1 mm/s: the contact point's
    slip rings down with the logarithmic decrement 2 pi zeta / sqrt(1 - zeta^2) per period, zeta =
    0.0335 the default (the damped spring's closed form).  Measured from the slip's maxima over 8
    periods, within 2 % (Verlet's damping error ~ zeta omega dt / 2 and the wall's pendulum, g/R
    against k_t/m_t: < 1e-3 each)."""
    scene = _scene(**AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                 "particles.rotating": rotating, "initial.orbital_rate": 1e-3 / 0.045,
                                 "time.dt": 2e-5, "time.sample_interval": 2e-5, "time.end": 0.04})
    run = engine.run_scene(scene)
    slip = _contact_slip(run, scene)
    peaks = [i for i in range(1, slip.size - 1) if slip[i] > slip[i - 1] and slip[i] >= slip[i + 1] and slip[i] > 0]
    assert len(peaks) >= 8
    decrement = math.log(slip[peaks[0]] / slip[peaks[7]]) / 7.0
    zeta = damping_ratio(0.9)
    assert decrement == pytest.approx(2.0 * math.pi * zeta / math.sqrt(1.0 - zeta**2), rel=0.02)


def _sliding_wall_contact(scene, slip_speed):
    """The wall contact of a particle at the bottom, sliding at ``slip_speed`` (the wall at rest),
    evaluated twice by ``kernels.wall_contact``: once sliding, then at rest with the history the slip
    left.  Returns (the first F_s, its cap, the second F_s, the shear the slip left, gamma_s, k_t)."""
    params, _ = engine.kernel_parameters(scene)
    c = k.wall_constants(params)
    laws = engine.contact_laws(scene)
    y = -(scene.centre_radius + scene.mass * scene.gravity / scene.stiffness)
    sliding = k.wall_contact(0.0, y, slip_speed, 0.0, 0.0, scene.radius, scene.drum_radius, c, c.damping, False,
                             0.0, 0.0, laws, 0.0, 0.0, 0.0)
    f_s, f_n, shear, flag = sliding[0], sliding[3], sliding[5], sliding[6]  # t = (1, 0): f_x is F_s
    assert flag == 1.0  # it slid
    held = k.wall_contact(0.0, y, 0.0, 0.0, 0.0, scene.radius, scene.drum_radius, c, c.damping, False, 0.0, 0.0,
                          laws, shear, 1.0, 0.0)
    return f_s, scene.wall_friction * f_n, held[0], shear, c.tangential_damping, c.tangential_stiffness


@pytest.mark.parametrize("rule", ["spring", "spring_and_dashpot"])
def test_the_slip_rules_keep_the_spring_at_the_cap_or_spring_and_dashpot_together(rule):
    """A contact sliding at v_t = 0.5 m/s (the trial force far beyond mu |f_n|) is cut to the Coulomb cap
    F_s = -mu |f_n| sign(v_t) under either rule; what the spring keeps differs: slip_rule spring,
    -k_t xi = F_s (the spring alone carries the cap); spring_and_dashpot (LAMMPS, Luding),
    -k_t xi - gamma_s v_t = F_s, so -k_t xi = F_s + gamma_s v_t, which points along the slip once
    gamma_s |v_t| exceeds the cap (here 0.065 N against 0.0060 N).  The contact then stopping, the
    force it holds is that spring's: the cap under spring; F_s + gamma_s v_t, the wrong way, under
    spring_and_dashpot."""
    scene = _scene(**{"contact.tangential": "spring", "contact.slip_rule": rule, "drum.omega": 0.0})
    v_t = 0.5
    f_s, cap, held, shear, gamma_s, k_t = _sliding_wall_contact(scene, v_t)
    assert f_s == pytest.approx(-cap, rel=1e-14)  # t = (1, 0) at the bottom: sliding along +x
    spring = -k_t * shear
    if rule == "spring":
        assert spring == pytest.approx(f_s, rel=1e-14)
        assert held == pytest.approx(f_s, rel=1e-14)
    else:
        assert gamma_s * v_t > 10 * cap
        assert spring == pytest.approx(f_s + gamma_s * v_t, rel=1e-12)
        assert held == pytest.approx(min(cap, spring), rel=1e-12) and held > 0  # then capped the other way


# --------------------------------------------------------------------------- friction caps and the clamp
@pytest.mark.parametrize("cap_rule", ["absolute", "compressive"])
def test_the_friction_cap_takes_the_compressive_load_only_when_chosen(cap_rule):
    """A wall contact separating fast (dh/dt = -0.5 m/s at a small overlap): f_n = k_n h + gamma_n dh/dt
    < 0, the dashpot pulls.  friction_cap absolute (the paper's) caps the shear at mu |f_n|, so the
    contact still rubs while in tension; compressive at mu max(f_n, 0) = 0: no friction in tension."""
    scene = _scene(**{"contact.friction_cap": cap_rule, "drum.omega": 0.0})
    params, _ = engine.kernel_parameters(scene)
    c = k.wall_constants(params)
    y = -(scene.centre_radius + 1e-6)
    out = k.wall_contact(0.0, y, 0.1, 0.5, 0.0, scene.radius, scene.drum_radius, c, c.damping, False, 0.0, 0.0,
                         engine.contact_laws(scene), 0.0, 0.0, 0.0)
    f_n = out[3]
    assert f_n == pytest.approx(scene.stiffness * 1e-6 - scene.damping_wall * 0.5, rel=1e-12) and f_n < 0
    expected = -scene.wall_friction * abs(f_n) if cap_rule == "absolute" else 0.0
    assert out[0] == pytest.approx(expected, abs=1e-18)


def test_friction_cap_defaults_to_absolute_for_the_paper_s_laws_and_compressive_beyond():
    paper = _scene()
    assert paper.friction_cap == "absolute" and "friction_cap" not in paper.to_dict()["contact"]
    chosen = _scene(**{"contact.friction_cap": "compressive"})
    assert chosen.run_id != paper.run_id and chosen.to_dict()["contact"]["friction_cap"] == "compressive"
    assert _scene(**{"contact.friction_cap": "absolute"}).run_id == paper.run_id
    for law in ({"contact.normal": "hertz"}, {"contact.tangential": "spring"},
                {"particles.rotating": True, "contact.rolling_friction": 0.1}):
        assert _scene(**law).friction_cap == "compressive"
        assert type(engine.contact_laws(_scene(**law)).load) is k.CompressiveLoad


@pytest.mark.parametrize("normal", ["linear", "hertz"])
@pytest.mark.parametrize("restitution", [0.9, 0.5, 0.3])
def test_clamping_the_normal_force_raises_e_n_to_its_closed_form(normal, restitution):
    """clamp_normal_force ends the contact where k h + gamma h' = 0 (h'' = 0: the fastest rebound),
    before h = 0, so the dashpot's pull at the end is lost and e_n rises: 0.9 -> 0.90203, 0.5 -> 0.55028,
    0.3 -> 0.39714 (``scene.clamped_restitution``, a function of e_n alone); the Hertz law's clamped
    impact, integrated (``hertz_impact(alpha, clamp=True)``), gives the same to 1e-6.  A radial
    wall impact at 0.5 m/s, g = 0, dt = 1e-6 s (t_c/1100): within 2e-3 relative (the integrator's
    dashpot error ~ beta dt, 1e-3 at e_n = 0.3)."""
    scene = _scene(**{"contact.normal": normal, "contact.restitution": restitution,
                      "contact.clamp_normal_force": True, "contact.wall_friction": 0.0, "gravity": 0.0,
                      "time.dt": 1e-6, "time.sample_interval": 1e-6, "time.end": 0.003})
    closed = clamped_restitution(restitution)
    assert hertz_impact(hertz_damping_factor(restitution), 2.5e-4, True)[0] == pytest.approx(closed, abs=1e-6)
    assert closed > restitution
    speed = 0.5
    pos = np.array([[0.0, -(scene.centre_radius - 5.5 * speed * scene.dt)]])
    run = engine.simulate(scene, pos, np.array([[0.0, -speed]]), np.zeros(1))
    assert run.trajectory.velocity[-1, 0, 1] / speed == pytest.approx(closed, rel=2e-3)


# --------------------------------------------------------------------------- Hertz: gamma_s, materials, the start
def test_the_hertz_law_s_default_gamma_s_does_not_change_with_the_drum_speed():
    """The viscous law's default gamma_s = 5 m_t / t_c takes the Hertz contact time of a 1 m/s impact
    (1.1397 ms for the default sphere, gamma_s = 5.743 N s/m), not of the largest expected impact
    Omega R_drum + sqrt(2 g D), which grows with Omega: the same gamma_s at Omega 5 and 80 rad/s for
    configs/paper/fig3a_hertz.yaml, while dt still follows the fastest impact."""
    config = load_config("configs/paper/fig3a_hertz.yaml")
    slow, fast = (resolve(scene_with(config.scene, {"drum.omega": omega})) for omega in (5.0, 80.0))
    assert slow.tangential_damping == fast.tangential_damping
    t_c = hertz_contact(slow.hertz_stiffness, slow.mass, slow.hertz_damping_factor, 1.0)[0]
    assert slow.tangential_damping == pytest.approx(5.0 * slow.mass / t_c, rel=1e-12)
    assert slow.tangential_damping == pytest.approx(5.743, abs=1e-3)
    assert fast.dt < 0.85 * slow.dt  # t_c of the fastest impact ~ v^-0.2


MATERIAL = {"contact.normal": "hertz", "contact.youngs_modulus": 1.0e7, "contact.poisson_ratio": 0.3}


@pytest.mark.unit
def test_hertz_stiffness_from_e_and_nu_per_contact():
    """k_h = 4/3 E* sqrt(R_eff), E* = E / (2 (1 - nu^2)): at the concave wall R_eff = r R / (R - r), for a
    pair r/2, so for D/d = 10 the wall is sqrt(2 R / (R - r)) = sqrt(20/9) = 1.4907 times stiffer than a
    pair of equal particles.  LAMMPS's hertz/material probe (docs/lammps-crosscheck.md: E = 1e6 Pa,
    nu = 0.3, R_eff = 2.5 mm, h = 1e-4 m gives 0.036630 N) checks E*.  dt and the limits take each
    contact's own k_h: the contact times are those of the fastest impact with k_h,wall and m, with
    k_h,pair and m/2, and the normal modes linearise each."""
    assert 4.0 / 3.0 * effective_modulus(1e6, 0.3) * math.sqrt(2.5e-3) * 1e-4**1.5 == pytest.approx(0.036630,
                                                                                                     rel=1e-4)
    assert effective_shear_modulus(1e7, 0.3) == pytest.approx(1e7 / 2.6 / 3.4, rel=1e-14)
    assert mindlin_ratio(0.3) == pytest.approx(8.0 * effective_shear_modulus(1.0, 0.3)
                                               / (4.0 / 3.0 * effective_modulus(1.0, 0.3)), rel=1e-14)
    scene = _scene(**MATERIAL, **{"particles.count": 4})
    r, big = scene.radius, scene.drum_radius
    modulus = 4.0 / 3.0 * 1e7 / (2.0 * (1.0 - 0.09))
    assert scene.hertz_stiffness == pytest.approx(modulus * math.sqrt(r * big / (big - r)), rel=1e-14)
    assert scene.hertz_stiffness_pair == pytest.approx(modulus * math.sqrt(0.5 * r), rel=1e-14)
    assert scene.hertz_stiffness / scene.hertz_stiffness_pair == pytest.approx(math.sqrt(20.0 / 9.0), rel=1e-14)
    assert math.sqrt(20.0 / 9.0) == pytest.approx(1.4907, abs=1e-4)
    alpha, speed = scene.hertz_damping_factor, scene.impact_speed_max
    wall = hertz_contact(scene.hertz_stiffness, scene.mass, alpha, speed)
    pair = hertz_contact(scene.hertz_stiffness_pair, 0.5 * scene.mass, alpha, speed)
    assert (scene.contact_time_wall, scene.contact_time_pair) == (wall[0], pair[0])
    assert scene.limits["contact_time_min"] == min(wall[0], pair[0])
    bed = 6.0 * 1.5 * scene.hertz_stiffness_pair * math.sqrt(pair[1]) / scene.mass
    assert scene.limits["normal_mode_omega0_sq"] == pytest.approx(bed, rel=1e-12)
    params, _ = engine.kernel_parameters(scene)
    assert (params[k.P_STIFFNESS], params[k.P_STIFFNESS_PAIR]) == (scene.hertz_stiffness, scene.hertz_stiffness_pair)
    assert params[k.P_DAMPING_PAIR] == pytest.approx(alpha * math.sqrt(0.5 * scene.mass * scene.hertz_stiffness_pair))
    assert type(engine.contact_laws(scene).normal) is k.HertzMaterialNormal


@pytest.mark.unit
@pytest.mark.parametrize("contact,match", [
    ({"normal": "hertz", "youngs_modulus": 1e7, "poisson_ratio": 0.3, "hertz_stiffness": 5e5},
     "contact.hertz_stiffness: give hertz_stiffness .* or youngs_modulus and poisson_ratio"),
    ({"normal": "hertz", "youngs_modulus": 1e7}, "contact.youngs_modulus: needs contact.poisson_ratio"),
    ({"normal": "hertz", "poisson_ratio": 0.3}, "contact.poisson_ratio: needs contact.youngs_modulus"),
    ({"youngs_modulus": 1e7, "poisson_ratio": 0.3}, "contact.youngs_modulus: only used by normal: hertz"),
    ({"normal": "hertz", "youngs_modulus": 1e7, "poisson_ratio": 0.3, "tangential": "spring",
      "tangential_stiffness": 100.0}, "contact.tangential_stiffness: not used with youngs_modulus"),
    ({"normal": "hertz", "youngs_modulus": 1e7, "poisson_ratio": 0.3, "tangential": "spring",
      "tangential_damping": 1.0}, "contact.tangential_damping: not used with youngs_modulus .*ratio instead"),
    ({"slip_rule": "spring_and_dashpot"}, "contact.slip_rule: only used by tangential: spring"),
])
def test_material_and_spring_options_are_refused_where_they_do_not_apply(contact, match):
    with pytest.raises(ConfigError, match=match):
        parse_config({"scene": {"contact": contact}})


@pytest.mark.unit
def test_a_rolling_friction_too_small_for_its_spring_is_refused_naming_the_key():
    """k_r = 2.25 k_n mu_r^2 r_eff^2 underflows to 0 for mu_r ~ 1e-242 (found by the generated configs)."""
    scene = scene_with(Scene(), {"particles.rotating": True, "contact.rolling_friction": 1.5e-242})
    refusal = r"^scene\.contact\.rolling_friction: 1\.5e-242 is too small .* at least 1e-06$"
    with pytest.raises(SceneError, match=refusal):
        resolve(scene)
    assert resolve(scene_with(Scene(), {"particles.rotating": True, "contact.rolling_friction": 1e-6})).rolling_friction


def _impact(scene, speed, pair):
    """A head-on impact at ``speed``: on the wall (one particle, radial) or of two particles (each at
    speed/2); (contact time, e_n) from the overlap's zero crossings and the normal speeds."""
    gap = 5.5 * speed * scene.dt
    if pair:
        r = scene.radius
        pos, vel = np.array([[-r - gap / 2, 0.0], [r + gap / 2, 0.0]]), np.array([[speed / 2, 0.0], [-speed / 2, 0.0]])
    else:
        pos, vel = np.array([[0.0, -(scene.centre_radius - gap)]]), np.array([[0.0, -speed]])
    run = engine.simulate(scene, pos, vel, np.zeros(pos.shape[0]))
    assert run.outcome["status"] == "ok"
    traj = run.trajectory
    if pair:
        gap_vector = traj.position[:, 1] - traj.position[:, 0]
        overlap = 2.0 * scene.radius - np.hypot(gap_vector[:, 0], gap_vector[:, 1])
        e_n = (traj.velocity[-1, 1, 0] - traj.velocity[-1, 0, 0]) / speed
    else:
        overlap = np.hypot(traj.position[:, 0, 0], traj.position[:, 0, 1]) + scene.radius - scene.drum_radius
        e_n = traj.velocity[-1, 0, 1] / speed
    inside = np.nonzero(overlap > 0)[0]
    first, last = inside[0], inside[-1]
    t = traj.time
    t_in = t[first - 1] + (t[first] - t[first - 1]) * -overlap[first - 1] / (overlap[first] - overlap[first - 1])
    t_out = t[last] + (t[last + 1] - t[last]) * overlap[last] / (overlap[last] - overlap[last + 1])
    return t_out - t_in, e_n


@pytest.mark.parametrize("pair", [False, True])
def test_hertz_mindlin_keeps_e_n_at_every_impact_speed_at_the_wall_and_in_a_pair(pair):
    """k_h from E = 1e7 Pa, nu = 0.3 (Mindlin's spring too), g = 0, mu = mu_w = 0: radial wall impacts and
    head-on pair impacts at 0.1-3 m/s.  Each contact's dashpot is alpha sqrt(m_eff k_h) h^0.25 with its
    own k_h and m_eff, so e_n = 0.9 at every speed, within 1 %, and the contact time is its own closed
    form tau_c (m_eff / k_h)^0.4 v^-0.2 (k_h,wall = 1.49 k_h,pair), within 0.5 % (dt = 5e-6 s,
    1/165 of the shortest)."""
    changes = {**MATERIAL, "contact.tangential": "spring", "contact.wall_friction": 0.0, "gravity": 0.0,
               "time.dt": 5e-6, "time.sample_interval": 5e-6, "time.end": 0.004}
    if pair:
        changes.update({"particles.count": 2, "drum.diameter": 1.0, "time.settle_time": 0.0})
    scene = _scene(**changes)
    stiffness, m_eff = (scene.hertz_stiffness_pair, 0.5 * scene.mass) if pair else (scene.hertz_stiffness, scene.mass)
    for speed in (0.1, 0.3, 1.0, 3.0):
        duration, restitution = _impact(scene, speed, pair)
        assert restitution == pytest.approx(0.9, rel=0.01)
        assert duration == pytest.approx(hertz_contact(stiffness, m_eff, scene.hertz_damping_factor, speed)[0],
                                         rel=5e-3)


def test_unequal_particles_get_each_pair_s_own_hertz_stiffness():
    """Under the Hertz law from E and nu a pair of unequal spheres (a uniform size distribution, spread
    0.3) has k_h = 4/3 E* sqrt(r_i r_j / (r_i + r_j)) and the dashpot of its own m_eff and k_h: a head-on
    impact at 0.4 m/s lasts the closed form of that pair (within 2 dt, the steps it touches counted),
    not the reference pair's (2.3 % = 16 dt longer here), and keeps e_n = 0.9 (within 1 %)."""
    scene = _scene(**MATERIAL, **{"particles.count": 2, "particles.size_distribution":
                                  {"kind": "uniform", "spread": 0.3, "seed": 4}, "drum.omega": 0.0, "gravity": 0.0,
                                  "contact.wall_friction": 0.0, "time.dt": 2e-6, "time.sample_interval": 2e-6,
                                  "time.end": 0.004, "time.settle_time": 0.0})
    r_i, r_j = scene.particle_radii
    m_i, m_j = scene.particle_masses
    assert abs(r_i / r_j - 1) > 0.1
    gap, speed = 1e-5, 0.4
    pos = np.array([[-r_i - gap / 2, 0.0], [r_j + gap / 2, 0.0]])
    run = engine.simulate(scene, pos, np.array([[speed / 2, 0.0], [-speed / 2, 0.0]]), np.zeros(2))
    traj = run.trajectory
    overlap = r_i + r_j - (traj.position[:, 1, 0] - traj.position[:, 0, 0])
    measured = np.count_nonzero(overlap > 0) * scene.dt
    k_h = scene.hertz_modulus * math.sqrt(r_i * r_j / (r_i + r_j))
    m_eff = m_i * m_j / (m_i + m_j)
    expected = hertz_contact(k_h, m_eff, scene.hertz_damping_factor, speed)[0]
    assert measured == pytest.approx(expected, abs=2.0 * scene.dt)
    reference = hertz_contact(scene.hertz_stiffness_pair, m_eff, scene.hertz_damping_factor, speed)[0]
    assert abs(reference - expected) > 10.0 * scene.dt
    separation = traj.velocity[-1, 1, 0] - traj.velocity[-1, 0, 0]
    assert separation / speed == pytest.approx(0.9, rel=0.01)


@pytest.mark.parametrize("material", [False, True])
def test_one_particle_starts_at_its_hertz_static_overlap(material):
    """Under the Hertz law the one-particle start sits at (m g cos(phi) / k_h)^(2/3) (7.97 um for the
    default sphere and k_h at the bottom, against the linear law's m g / k_n = 1.28 um), where the wall
    carries its weight: at rest there, it stays at rest (its speed over 0.2 s below 1e-9 m/s; started at
    the linear overlap it bounces at up to 7.4e-3 m/s)."""
    changes = {**(MATERIAL if material else {"contact.normal": "hertz"}), **AT_REST, "time.end": 0.2}
    scene = _scene(**changes)
    pos, vel, spin = engine.one_particle_start(scene)
    overlap = math.hypot(*pos[0]) + scene.radius - scene.drum_radius
    assert overlap == pytest.approx((scene.mass * scene.gravity / scene.hertz_stiffness) ** (2.0 / 3.0), rel=1e-9)
    if not material:
        assert overlap == pytest.approx(7.97e-6, abs=0.01e-6)
        assert scene.mass * scene.gravity / scene.stiffness == pytest.approx(1.28e-6, abs=0.01e-6)
    run = engine.run_scene(scene)
    assert np.hypot(run.trajectory.velocity[:, 0, 0], run.trajectory.velocity[:, 0, 1]).max() < 1e-9


@pytest.mark.parametrize("rotating", [False, True])
def test_mindlin_spring_period_at_the_static_overlap(rotating):
    """Mindlin's k_t = 8 G* sqrt(R_eff h): a particle stuck at the bottom (mu_w = 2, zeta_t = 0) at its
    Hertz static overlap h0, nudged along the wall, oscillates with period 2 pi sqrt(m_t / k_t(h0)),
    k_t(h0) = 3 (1 - nu) / (2 - nu) k_h sqrt(h0) (within 1e-3: Verlet's phase error and h's own swing,
    which moves k_t by < 1e-4 here)."""
    scene = _scene(**MATERIAL, **AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                             "contact.tangential_damping_ratio": 0.0, "particles.rotating": rotating,
                                             "initial.orbital_rate": 1e-4 / 0.045, "time.dt": 2e-5,
                                             "time.sample_interval": 2e-5, "time.end": 0.02})
    run = engine.run_scene(scene)
    h0 = (scene.mass * scene.gravity / scene.hertz_stiffness) ** (2.0 / 3.0)
    k_t = mindlin_ratio(0.3) * scene.hertz_stiffness * math.sqrt(h0)
    expected = 2.0 * math.pi * math.sqrt(scene.tangential_mass_wall / k_t)
    period = _zero_crossing_period(run.trajectory.time, _contact_slip(run, scene))
    assert period == pytest.approx(expected, rel=1e-3)
