"""Mills (docs/mills.md): the shell's torque and power, the energy and torque balances, toe and
shoulder, drum.fraction_of_critical and the lifter bars of drum.lifters."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumsweep import engine, mill, store
from drumsweep import kernels as k
from drumsweep.config import ConfigError, Scene, parse_config, scene_with
from drumsweep.lifters import LifterShape
from drumsweep.scene import SceneError, resolve

#: Lifters of the unit drum (D = 0.1 m, d = 1 cm): six bars 8 mm high and 5 mm wide, radial faces.
LIFTERS = {"count": 6, "height": 0.008, "width": 0.005, "face_angle_deg": 0.0}


def _scene(**changes):
    return resolve(scene_with(Scene(), changes))


# --------------------------------------------------------------------------- config and resolution
@pytest.mark.unit
def test_fraction_of_critical_resolves_to_omega():
    scene = _scene(**{"drum.fraction_of_critical": 0.75, "drum.diameter": 0.4})
    assert scene.omega == pytest.approx(0.75 * math.sqrt(9.81 / 0.195), rel=1e-14)
    assert scene.fraction_of_critical == pytest.approx(0.75, rel=1e-14)
    # the same Omega given directly is the same run
    assert _scene(**{"drum.omega": scene.omega, "drum.diameter": 0.4}).run_id == scene.run_id
    # a grid point sets one and drops the other
    assert resolve(scene_with(Scene.model_validate({"drum": {"fraction_of_critical": 0.5}}),
                              {"drum.omega": 12.0})).omega == 12.0


@pytest.mark.unit
@pytest.mark.parametrize(("data", "key"), [
    ({"scene": {"drum": {"omega": 10.0, "fraction_of_critical": 0.7}}}, "scene.drum.fraction_of_critical"),
    ({"scene": {"drum": {"fraction_of_critical": 0.7}, "gravity": 0.0}}, "scene.drum.fraction_of_critical"),
    ({"scene": {"drum": {"lifters": {"count": 6, "height": 0.01}}}}, "scene.drum.lifters.width"),
    ({"scene": {"drum": {"lifters": {"count": 6, "height": 0.01, "width": 0.01, "face": 20}}}},
     "scene.drum.lifters.face"),
])
def test_config_errors_name_the_key(data, key):
    with pytest.raises(ConfigError) as err:
        parse_config(data)
    assert key in str(err.value), str(err.value)


@pytest.mark.unit
@pytest.mark.parametrize(("lifters", "key"), [
    ({"count": 6, "height": 0.045, "width": 0.005}, "scene.drum.lifters.height"),  # no room inside
    ({"count": 6, "height": 0.002, "width": 0.05}, "scene.drum.lifters.width"),  # the top sticks out
    ({"count": 30, "height": 0.01, "width": 0.005}, "scene.drum.lifters.count"),  # no particle between them
    ({"count": 12, "height": 0.01, "width": 0.005, "face_angle_deg": 60}, "scene.drum.lifters.count"),
])
def test_lifters_that_do_not_fit_are_refused_naming_the_key(lifters, key):
    with pytest.raises(SceneError) as err:
        _scene(**{"drum.lifters": lifters})
    assert str(err.value).startswith(key), str(err.value)


@pytest.mark.unit
def test_one_particle_starting_inside_a_lifter_is_refused():
    with pytest.raises(SceneError, match="scene.initial.angle"):
        _scene(**{"drum.lifters": LIFTERS, "initial.angle": math.pi / 6})  # lifter 0 stands at 30 deg
    assert _scene(**{"drum.lifters": LIFTERS}).lifted  # the bottom is between lifters


@pytest.mark.unit
def test_lifters_of_height_zero_are_a_smooth_shell_and_the_meter_is_on_for_beds_and_lifters():
    smooth = _scene()
    assert _scene(**{"drum.lifters": {**LIFTERS, "height": 0.0}}).run_id == smooth.run_id
    assert not smooth.metered and not smooth.lifted
    assert _scene(**{"drum.lifters": LIFTERS}).metered
    assert _scene(**{"particles.fill": 0.3, "particles.count": None}).metered
    assert not _scene(**{"particles.fill": 0.3, "particles.count": None, "outcome.power": False}).metered
    assert engine.contact_laws(smooth).shell == k.SMOOTH_SHELL


@pytest.mark.unit
def test_check_prints_the_lifters_and_a_grid_sweeps_their_height():
    from drumsweep.scene import describe
    from drumsweep.search import plan

    rows = dict(describe(_scene(**{"drum.lifters": LIFTERS})))
    assert rows["lifters"].startswith("6 bars turning with the shell, H = 0.008 m") and "critical speed" in rows
    config = parse_config({"scene": {"drum": {"lifters": LIFTERS}, "time": {"end": 0.5}},
                           "sweep": {"kind": "grid", "drum.lifters.height": [0.0, 0.004, 0.008]}})
    runs = plan(config).next_round()
    assert [run.scene.lifter_height for run in runs] == [0.0, 0.004, 0.008]
    assert [run.scene.lifted for run in runs] == [False, True, True]


@pytest.mark.unit
def test_lifter_gap_is_the_distance_between_neighbouring_faces():
    """``LifterShape.gap`` against the distance between the outlines of two neighbours, brute force."""
    for angle in (0.0, 20.0, 35.0):
        shape = LifterShape(8, 0.012, 0.006, math.radians(angle), 0.1)
        first, second = shape.outline()[:2]
        a = np.linspace(first[2], first[3], 400)  # the right face of lifter 0
        b = np.linspace(second[0], second[1], 400)  # the left face of lifter 1
        brute = np.min(np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1)))
        assert shape.gap() == pytest.approx(brute, rel=1e-4)


@pytest.mark.unit
def test_toe_and_shoulder_of_an_occupancy_profile():
    phi = np.arange(360) + 0.5
    profile = np.where((phi > 300) | (phi < 120), 1.0, 0.0)  # the charge from -60 to 120 deg
    toe, shoulder = mill.charge_edges(profile)
    assert toe == pytest.approx(-60.0, abs=1.0) and shoulder == pytest.approx(120.0, abs=1.0)
    assert math.isnan(mill.charge_edges(np.ones(360))[0])  # a centrifuged shell has neither
    assert mill.morrell_angle(122.5) == pytest.approx(32.5) and mill.morrell_angle(-54.0) == pytest.approx(216.0)


@pytest.mark.unit
def test_flat_bed_arm_is_the_segment_centroid():
    assert mill.flat_bed_arm(0.5, 1.0) == pytest.approx(4.0 / (3.0 * math.pi), rel=1e-9)  # a half disk
    assert mill.empirical_critical_fraction(0.3, 0.0, 1.0) == pytest.approx(1.339)
    assert mill.empirical_critical_fraction(0.3, 0.05, 1.0) == pytest.approx(0.882, abs=1e-3)


# --------------------------------------------------------------------------- kernels
def test_the_kernels_lifter_distance_is_the_outlines():
    """``kernels.lifter_clearances`` (the contacts' geometry) against ``LifterShape.clearance`` (segments),
    at random points and drum angles, inside the lifters too."""
    scene = _scene(**{"drum.lifters": {**LIFTERS, "face_angle_deg": 25.0}})
    params, _ = engine.kernel_parameters(scene)
    rng = np.random.default_rng(3)
    rho = rng.uniform(0.03, 0.05, 400)
    phi = rng.uniform(-math.pi, math.pi, 400)
    pos = np.stack([rho * np.sin(phi), -rho * np.cos(phi)], axis=1)
    for angle in (0.0, 0.7, -2.0):
        got = k.lifter_clearances(pos, params, angle, np.zeros(400))
        expected = [scene.lifters.clearance(x, y, angle) for x, y in pos]
        np.testing.assert_allclose(got, expected, atol=1e-12)


def _held_particle(phi: float, **changes):
    """One non-rotating particle held at rest on the shell at ``phi`` by the spring law's static friction."""
    return _scene(**{"drum.omega": 0.0, "contact.tangential": "spring", "contact.wall_friction": 0.8,
                     "initial.angle": phi, "outcome.power": True, "outcome.early_stop": False, "time.end": 0.2,
                     **changes})


@pytest.mark.parametrize("degrees", [10.0, 30.0])
def test_shell_torque_of_a_particle_held_by_static_friction(degrees):
    """T = m g (D/2) sin(phi): the friction force m g sin(phi) acting at the shell."""
    scene = _held_particle(math.radians(degrees))
    run = engine.run_scene(scene, keep_trajectory=False)
    expected = scene.mass * scene.gravity * scene.drum_radius * math.sin(math.radians(degrees))
    assert run.outcome["shell_torque_n_m"] == pytest.approx(expected, rel=1e-9)
    assert run.outcome["power_w"] == 0.0  # the drum stands
    # a non-rotating particle's spin is held: the couple r F_s goes into that constraint, so M g x_c is
    # the torque at its centre's distance from the axis, R + h (h its static overlap), not at D/2
    centre = scene.centre_radius + scene.mass * scene.gravity * math.cos(math.radians(degrees)) / scene.stiffness
    assert run.outcome["torque_balance_error"] == pytest.approx(scene.drum_radius / centre - 1, rel=1e-6)


def _free(scene, pos, vel, spin=None):
    """Run ``scene`` from the given state of one particle; its trajectory."""
    return engine.simulate(scene, np.array([pos], float), np.array([vel], float),
                           np.zeros(1) if spin is None else np.array([spin], float)).trajectory


def _lifter_frame(scene, lifter: int = 0):
    """(radial, tangent) unit vectors of lifter ``lifter``'s centre line at t = 0."""
    theta = (lifter + 0.5) * 2.0 * math.pi / scene.lifter_count
    return np.array([math.sin(theta), -math.cos(theta)]), np.array([math.cos(theta), math.sin(theta)])


@pytest.mark.parametrize("target", ["top", "face", "corner"])
def test_restitution_against_a_lifter(target):
    """A particle (no gravity, drum at rest) thrown head-on at a lifter's top, face or corner comes back at
    e_n = 0.9 times its speed along the normal."""
    scene = _scene(**{"drum.omega": 0.0, "gravity": 0.0, "drum.lifters": {**LIFTERS, "face_angle_deg": 20.0},
                      "contact.wall_friction": 0.0, "time.end": 0.05, "time.sample_interval": 1e-4,
                      "outcome.early_stop": False, "outcome.power": True})
    radial, tangent = _lifter_frame(scene)
    shape = scene.lifters
    s0, rho0 = shape.corner()
    if target == "top":
        point, normal = rho0 * radial, -radial
    elif target == "corner":
        point = rho0 * radial + s0 * tangent
        normal = -radial + tangent
    else:
        s1, rho1 = shape.base()
        point = 0.5 * ((s0 + s1) * tangent + (rho0 + rho1) * radial)
        normal = math.cos(shape.face_angle) * tangent - math.sin(shape.face_angle) * radial
    normal = normal / np.linalg.norm(normal)
    speed = 0.3
    traj = _free(scene, point + (scene.radius + 0.004) * normal, -speed * normal)
    after = traj.velocity[-1, 0] @ normal
    assert after == pytest.approx(0.9 * speed, rel=0.01)
    assert abs(traj.velocity[-1, 0] @ np.array([-normal[1], normal[0]])) < 1e-9 * speed  # frictionless: no turn


def test_a_particle_resting_on_a_lifter_face_presses_it_with_m_g_cos_alpha():
    """Two lifters at 3 and 9 o'clock; a particle at rest on the upper face of the one at 3 o'clock, a face
    inclined at alpha to the horizontal (spring law: static friction holds it): its overlap is that of a
    normal force m g cos(alpha), and the shell feels its weight's torque."""
    alpha = math.radians(20.0)
    scene = _scene(**{"drum.omega": 0.0, "drum.lifters": {"count": 2, "height": 0.03, "width": 0.01,
                                                          "face_angle_deg": 20.0},
                      "contact.tangential": "spring", "contact.wall_friction": 0.8, "time.end": 0.3,
                      "outcome.early_stop": False, "outcome.power": True, "outcome.power_from": 0.2})
    radial, tangent = _lifter_frame(scene)  # radial (1, 0), tangent (0, 1): the upper face is the +s one
    shape = scene.lifters
    s0, rho0 = shape.corner()
    s1, rho1 = shape.base()
    foot = 0.5 * ((s0 + s1) * tangent + (rho0 + rho1) * radial)
    normal = math.cos(alpha) * tangent - math.sin(alpha) * radial
    weight = scene.mass * scene.gravity
    overlap = weight * math.cos(alpha) / scene.stiffness
    run = engine.simulate(scene, np.array([foot + (scene.radius - overlap) * normal]), np.zeros((1, 2)), np.zeros(1))
    x, y = run.trajectory.position[-1, 0]
    assert np.hypot(*(run.trajectory.position[-1, 0] - run.trajectory.position[0, 0])) < 1e-5  # it stays
    pressed = scene.stiffness * (scene.radius - shape.clearance(x, y))
    assert pressed == pytest.approx(weight * math.cos(alpha), rel=2e-3)
    # the lifter carries its weight, at the contact point c = x - d m on the face (m_x = -sin alpha)
    assert run.outcome["shell_torque_n_m"] == pytest.approx(weight * (x + shape.clearance(x, y) * math.sin(alpha)),
                                                            rel=2e-3)


def test_spring_history_carries_across_a_lifter_corner():
    """A particle sliding slowly round a lifter's top corner, pressed on it, under the spring law: its
    tangential force changes by at most k_t |v_t| dt a step as its contact passes from the face to the corner
    and on to the top (one history per lifter contact, not per feature)."""
    scene = _scene(**{"drum.lifters": LIFTERS, "contact.tangential": "spring", "contact.wall_friction": 10.0})
    params, _ = engine.kernel_parameters(scene)
    c = k.wall_constants(params)
    laws = engine.contact_laws(scene)
    g = k.lifter_geometry(params, 0.0)
    radial, tangent = _lifter_frame(scene)
    s0, rho0 = scene.lifters.corner()
    corner = rho0 * radial + s0 * tangent
    shear, sliding, moment = 0.0, 0.0, 0.0
    forces = []
    # round the corner from the face's side to the top's, 1e-6 m inside the particle's radius
    for angle in np.linspace(-0.3, 0.5 * math.pi + 0.3, 400):
        direction = math.cos(angle) * tangent - math.sin(angle) * radial
        pos = corner + (scene.radius - 1e-6) * direction
        velocity = 1e-3 * np.array([-direction[1], direction[0]])
        fx, fy, _, _, overlap, _, shear, sliding, moment = k.lifter_contact(
            pos[0], pos[1], velocity[0], velocity[1], 0.0, scene.radius, c, c.damping, False, 0.0, laws, g, shear,
            sliding, moment)
        assert overlap > 0 and sliding == 0.0
        forces.append(-shear * c.tangential_stiffness)
    steps = np.abs(np.diff(forces))
    assert np.max(steps) <= 1.01 * c.tangential_stiffness * 1e-3 * c.dt * (1.0 + 1e-9) + 1e-15
    assert abs(forces[-1]) > 100 * np.max(steps)  # it grew all the way: never reset


def test_a_small_bed_keeps_both_balances():
    """D/d 20, fill 0.3, 75 % of critical, the window 1 s to 2 s: both balances within 5 %."""
    scene = _scene(**{"drum.diameter": 0.2, "drum.fraction_of_critical": 0.75, "particles.fill": 0.3,
                      "particles.count": None, "particles.rotating": True, "contact.friction": 0.5,
                      "contact.wall_friction": 0.5, "time.end": 2.0, "time.sample_interval": 0.01})
    out = engine.run_scene(scene, keep_trajectory=False).outcome
    assert out["status"] == "ok" and out["shell_torque_n_m"] > 0
    assert abs(out["energy_balance_error"]) < 0.05 and abs(out["torque_balance_error"]) < 0.05
    assert out["power_w"] == pytest.approx(scene.omega * out["shell_torque_n_m"])
    assert -120 < out["toe_angle_deg"] < 0 < out["shoulder_angle_deg"] < 180


@pytest.mark.slow
@pytest.mark.parametrize("lifters", [None, {"count": 12, "height": 0.02, "width": 0.02, "face_angle_deg": 20.0}])
def test_the_balances_of_a_bed_at_three_quarters_of_critical(lifters):
    """The issue's bed: D/d 40, fill 0.3, 75 % of critical, measured from 3 s to 6 s (3 s after
    settling): both balances within 3 %, smooth and with lifters 5 % of D."""
    changes = {"drum.diameter": 0.4, "drum.fraction_of_critical": 0.75, "particles.fill": 0.3,
               "particles.count": None, "particles.rotating": True, "contact.friction": 0.5,
               "contact.wall_friction": 0.5, "time.end": 6.0, "time.sample_interval": 0.01, "outcome.power_from": 3.0}
    if lifters is not None:
        changes["drum.lifters"] = lifters
    out = engine.run_scene(_scene(**changes), keep_trajectory=False).outcome
    assert abs(out["energy_balance_error"]) < 0.03 and abs(out["torque_balance_error"]) < 0.03


def test_lifters_lower_the_critical_speed(tmp_path):
    """A critical_omega sweep over lifter height: one rotating particle in a drum of D/d 10, mu_w 0.5,
    never centrifuges on the smooth shell up to 45 rad/s (it rolls); lifters as high as its radius make it
    at 40 rad/s (it rolls over them below that), 8 mm high ones just above sqrt(g/R) = 14.8 rad/s."""
    from drumsweep.sweep import execute

    config = parse_config({
        "scene": {"drum": {"lifters": LIFTERS}, "particles": {"rotating": True}, "time": {"end": 4.0}},
        "sweep": {"kind": "critical_omega", "wall_friction": [0.5], "lifter_height": [0.0, 0.005, 0.008],
                  "omega": {"min": 5.0, "max": 45.0, "tolerance": 0.5, "coarse_points": 8}},
    })
    execute(config, tmp_path, jobs=1, progress=False)
    summary = store.load_summary(store.OutputFolder(tmp_path)).set_index("lifter_height")
    omega_c = summary["omega_c"]
    assert math.isnan(omega_c[0.0])
    assert 14.8 < omega_c[0.008] < omega_c[0.005] < 45.0


def test_snapshots_and_animations_draw_the_lifters(tmp_path):
    from drumsweep.analysis import load_run
    from drumsweep.animate import animate_run
    from drumsweep.plot import draw_drum, new_figure, update_drum

    scene = _scene(**{"drum.lifters": LIFTERS, "drum.omega": 5.0, "time.end": 0.2, "time.sample_interval": 0.01})
    result = engine.run_scene(scene)
    path = tmp_path / "run.h5"
    path.write_bytes(store.encode_run(result))
    run = load_run(path)
    assert run.scene.lifted
    fig, ax = new_figure()
    artists = draw_drum(ax, run, 0)
    assert len(artists["lifters"]) == scene.lifter_count
    first = artists["lifters"][0].get_xy().copy()
    update_drum(artists, run, len(run.trajectory.time) - 1)
    turned = artists["lifters"][0].get_xy()
    angle = float(run.trajectory.drum_angle[-1])
    rotation = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    np.testing.assert_allclose(turned, first @ rotation.T, atol=1e-12)
    info = animate_run(run, tmp_path / "run.gif", max_frames=5)
    assert info.path.stat().st_size > 0
