"""drumsweep.config and drumsweep.scene: validation, resolution, run ids, and the CLI's bad-input contract."""
import math

import pydantic
import pytest
import yaml
from click.testing import CliRunner

from drumsweep.cli import main
from drumsweep.config import ConfigError, Contact, Drum, Particles, Scene, SeedPlan, Time, parse_config, scene_with
from drumsweep.scene import SceneError, contact_time, resolve, stability_limit

pytestmark = pytest.mark.unit


def write(tmp_path, data, name="c.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


def test_defaults_follow_the_spec():
    scene = resolve(Scene())
    assert scene.radius == 0.005 and scene.drum_radius == 0.05
    assert scene.mass == pytest.approx(2500 * 4 / 3 * math.pi * 0.005**3)
    assert scene.inertia == pytest.approx(0.4 * scene.mass * 0.005**2)
    assert not scene.clamp_normal_force  # the paper does not clamp
    assert scene.dt <= scene.contact_time_wall / 50
    assert scene.sample_interval == pytest.approx(scene.steps_per_sample * scene.dt)


def test_contact_numbers():
    """gamma_n gives e_n; t_c = pi / sqrt(omega0^2 - beta^2)."""
    scene = resolve(Scene(particles=Particles(count=3)))
    m, k, e = scene.mass, scene.stiffness, scene.restitution
    beta = scene.damping_wall / (2 * m)
    assert math.exp(-beta * scene.contact_time_wall) == pytest.approx(e, rel=1e-12)
    beta_pair = scene.damping_pair / (2 * m / 2)
    assert math.exp(-beta_pair * scene.contact_time_pair) == pytest.approx(e, rel=1e-12)
    assert scene.contact_time_pair == pytest.approx(contact_time(k, m / 2, e))
    assert scene.dt <= scene.contact_time_pair / 50  # the stiffest contact sets dt
    # rotating sphere: tangential mass m / (1 + m r^2 / I) = 2m/7
    rotating = resolve(Scene(particles=Particles(rotating=True)))
    assert rotating.tangential_mass_wall == pytest.approx(2 * rotating.mass / 7)


def test_stability_limit_of_an_undamped_spring_is_two_over_omega():
    assert stability_limit(4.0e6, 0.0, 1e-4) == pytest.approx(2 / 2000.0, rel=1e-6)
    # pure viscous damping: dt < 2 / c
    assert stability_limit(0.0, 1000.0, 1e-4) == pytest.approx(2 / 1000.0, rel=1e-6)


def test_run_id_is_stable_and_changes_with_the_physics():
    a = resolve(Scene(contact=Contact(wall_friction=0.5))).run_id
    assert a == resolve(Scene(contact=Contact(wall_friction=0.5))).run_id
    assert a != resolve(Scene(contact=Contact(wall_friction=0.51))).run_id
    assert len(a) == 16 and int(a, 16) >= 0


def test_dt_beyond_the_limit_is_refused_naming_the_limit():
    with pytest.raises(SceneError, match=r"scene\.time\.dt: .*stability limit"):
        resolve(Scene(time=Time(dt=1e-3)))
    with pytest.raises(SceneError, match=r"scene\.time\.steps_per_contact"):
        resolve(Scene(time=Time(steps_per_contact=1.0)))


def test_scene_with_dotted_keys():
    scene = scene_with(Scene(), {"contact.wall_friction": 0.8, "drum.omega": 3.0})
    assert scene.contact.wall_friction == 0.8 and scene.drum.omega == 3.0
    with pytest.raises(ValueError, match="no such scene key"):
        scene_with(Scene(), {"contact.wal": 1})


BAD_INPUTS = [
    ({"scene": {"contact": {"frictoin": 0.1}}}, "scene.contact.frictoin: unknown key"),
    ({"scene": {"drum": {"omega": "fast"}}}, "scene.drum.omega: Input should be a valid number"),
    ({"scene": {"particles": {"diameter": -0.01}}},
     "scene.particles.diameter: Input should be greater than or equal to 0.000000001"),
    ({"scene": {"contact": {"friction": -0.2}}}, "scene.contact.friction: Input should be greater than or equal to 0"),
    ({"scene": {"contact": {"restitution": 1.5}}},
     "scene.contact.restitution: Input should be less than or equal to 1"),
    ({"scene": {"contact": {"restitution": 0.0}}}, "scene.contact.restitution: Input should be greater than 0"),
    ({"scene": {"time": {"dt": 1.0e-3}}}, "scene.time.dt: dt = 0.001 s exceeds the stability limit"),
    ({"sweep": {"kind": "grid", "contact.wal": [0.1]}}, "sweep.contact.wal: no such scene key"),
    ("scene: [unclosed", "not valid YAML"),
    ({"scene": {"particles": {"count": 3}, "initial": {"angle": 0.3}}}, "initial: sets the start of one particle only"),
    ({"scene": {"particles": {"count": 41}}}, "scene.particles.count: 41 particles"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": {"start": 5, "max": 3}}},
     "sweep.seeds: max (3) must be at least start (5)"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": {"start": 5, "most": 9}}},
     "sweep.seeds: unknown key most: give {start, max}"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": {"start": 5}}},
     "sweep.seeds: max is missing"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": {"start": 0, "max": 4}}},
     "sweep.seeds: start: Input should be greater than or equal to 1"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": []}}, "sweep.seeds: give at least one seed"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": [1, "x"]}},
     "sweep.seeds: entry 1: Input should be a valid integer"),
    ({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": 5}},
     "sweep.seeds: give a list of seeds, e.g. [1, 2, 3], or {start, max}"),
]


@pytest.mark.parametrize("data,message", BAD_INPUTS)
def test_bad_input_is_one_line_and_exit_code_2(tmp_path, data, message):
    path = write(tmp_path, data)
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.output
    assert "Traceback" not in result.output


def test_critical_n_seeds_take_a_list_or_start_and_max(tmp_path):
    def seeds(value):
        return parse_config({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": value}}).sweep.seeds

    assert seeds([4, 2, 9]) == [4, 2, 9]
    assert parse_config({"sweep": {"kind": "critical_n", "wall_friction": [0.5]}}).sweep.seeds == [1, 2, 3]
    plan = seeds({"start": 5, "max": 20})
    assert isinstance(plan, SeedPlan) and (plan.start, plan.max) == (5, 20)
    assert (seeds({"start": 4, "max": 4}).start, seeds({"start": 4, "max": 4}).max) == (4, 4)
    with pytest.raises(pydantic.ValidationError, match="frozen"):
        plan.start = 3
    # the resolved config (sweep.yaml) keeps the mapping, and reads back the same
    dumped = parse_config({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "seeds": {"start": 5, "max": 20}}})
    assert dumped.model_dump()["sweep"]["seeds"] == {"start": 5, "max": 20}
    assert parse_config(dumped.model_dump()) == dumped
    path = write(tmp_path, {"sweep": {"kind": "critical_n", "wall_friction": [0.5], "count": {"max": 8},
                                      "seeds": {"start": 5, "max": 20}}})
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 0, result.output
    assert "seeds 1..5 per N, 5 more at a time up to 1..20 where the interval straddles 0.5" in result.output


def test_missing_file_names_the_file(tmp_path):
    missing = tmp_path / "nope.yaml"
    for command in (["check", str(missing)], ["run", str(missing), "-o", str(tmp_path / "out")]):
        result = CliRunner().invoke(main, command)
        assert result.exit_code == 2
        assert str(missing) in result.output and "no such config file" in result.output
    assert not (tmp_path / "out").exists()


def test_parse_config_collects_every_problem():
    with pytest.raises(ConfigError) as err:
        parse_config({"scene": {"contact": {"wall_friction": -1, "stiffness": 0}}})
    lines = str(err.value).splitlines()
    assert len(lines) == 2 and all(line.startswith("config: scene.contact.") for line in lines)


def test_check_prints_the_resolved_scene(tmp_path):
    path = write(tmp_path, {"scene": {"particles": {"count": 20, "rotating": True}}})
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 0, result.output
    for needle in ("t_c wall / pair", "dt ", "stability limit (normal)", "stability limit (tangential)", "gamma_s"):
        assert needle in result.output


def test_every_resolved_field_is_in_one_group_and_round_trips():
    """``to_dict`` / ``from_dict`` are inverse: a field missing from the groups would be
    neither hashed into the run id nor stored."""
    import dataclasses

    from drumsweep.scene import LAW_FIELDS, SCENE_GROUPS, ResolvedScene

    grouped = ([key for keys in SCENE_GROUPS.values() for key in keys] + list(LAW_FIELDS.values())
               + ["fill", "size_distribution", "size_spread", "size_seed", "hold_time", "lifter_count",
                  "lifter_height", "lifter_width", "lifter_face_angle", "power", "power_from"])
    fields = [f.name for f in dataclasses.fields(ResolvedScene) if f.name != "limits"]
    assert sorted(grouped) == sorted(fields) and len(set(grouped)) == len(grouped)
    for contact, particles in (({}, {"count": 3}), ({"tangential": "spring", "normal": "hertz"}, {"count": 3}),
                               ({"rolling_friction": 0.05}, {"count": None, "fill": 0.3}),
                               ({}, {"count": 3, "size_distribution": {"kind": "lognormal", "spread": 0.1}})):
        scene = resolve(Scene(particles=Particles(rotating=True, **particles), drum=Drum(omega=12.5),
                              contact=Contact(**contact)))
        again = ResolvedScene.from_dict(scene.to_dict())
        assert again == scene and again.run_id == scene.run_id
    held = resolve(Scene(drum=Drum(omega=12.5, omega_start=20.0, hold_time=2.0, spin_up_time=1.0)))
    again = ResolvedScene.from_dict(held.to_dict())
    assert again == held and again.run_id == held.run_id  # a hold is stored only when set
    assert "hold_time" not in resolve(Scene()).to_dict()["drum"]
    lifted = resolve(Scene(drum=Drum(omega=12.5, lifters={"count": 6, "height": 0.01, "width": 0.01,
                                                           "face_angle_deg": 20.0}),
                           outcome={"power": True, "power_from": 1.0}))
    again = ResolvedScene.from_dict(lifted.to_dict())
    assert again == lifted and again.run_id == lifted.run_id  # lifters and the meter are stored only when set
    assert "lifters" not in resolve(Scene()).to_dict()["drum"] and "power" not in resolve(Scene()).to_dict()["outcome"]


@pytest.mark.parametrize("key", ["\r", "a\nb", "\x85"])
def test_a_grid_key_with_a_line_break_is_refused_on_one_line_naming_it(tmp_path, key):
    """Found by the generated-configs property: a sweep key '\\r' printed raw split the message."""
    path = write(tmp_path, {"scene": {"time": {"end": 0.02}}, "sweep": {"kind": "grid", key: float("nan")}})
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 2
    lines = result.output.splitlines()
    assert len(lines) == 1 and f"sweep.{key!r}" in lines[0], result.output


@pytest.mark.parametrize("sweep", [
    {"kind": "critical_n", "wall_friction": [0.5], "friction": [0.1], "count": {"min": 2, "max": 3},
     "seeds": {"\x1e": 0}},
    {"kind": "grid", "drum.omega": {"start": 1.0, "stop": 2.0, "num": 2, "\x1e": 1}},
])
def test_an_unknown_sub_key_with_a_line_break_is_refused_on_one_line_naming_it(tmp_path, sweep):
    """Found by the generated-configs property: the seeds' and a range's own messages printed an
    unknown key '\\x1e' (a line break to str.splitlines) raw."""
    path = write(tmp_path, {"scene": {"time": {"end": 0.02}}, "sweep": sweep})
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 2
    lines = result.output.splitlines()
    assert len(lines) == 1 and "'\\x1e'" in lines[0], result.output
