"""Beds: the cell-list neighbour search (kernels), fills and their placement (config, scene,
engine), the bed outcomes (bed, outcome) and the bed sweeps (search)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumsweep import bed, engine
from drumsweep import kernels as k
from drumsweep.config import ConfigError, Contact, Drum, Particles, Scene, Time, scene_with
from drumsweep.scene import BED_PACKING_FRACTION, CELL_LIST_MIN_COUNT, bed_count, resolve

REACH = 2.5  # the list's reach in radii: 2r + NEIGHBOUR_SKIN r
assert REACH == 2.0 + k.NEIGHBOUR_SKIN


def _both_lists(pos, radius, drum_radius):
    reach = REACH * radius
    n = pos.shape[0]
    all_pairs = np.zeros((max(1, n * (n - 1) // 2), 2), dtype=np.int64)
    found = k.build_neighbours(pos, reach, all_pairs)
    side = k.cell_grid_size(drum_radius, reach)
    cells = np.full((k.pair_capacity(n, 1.0), 2), -7, dtype=np.int64)
    grid = np.zeros(side * side + 1 + 2 * n, dtype=np.int64)
    found_cells = k.build_neighbours_cells(pos, reach, drum_radius, cells, grid)
    return all_pairs[:found], found, cells, found_cells


def _random_bed(n, radius, drum_radius, rng, spacing=2.0):
    """n centres at least ``spacing`` r apart, by random sequential addition inside the drum."""
    pos = np.empty((n, 2))
    placed = 0
    while placed < n:
        r = (drum_radius - radius) * math.sqrt(rng.random())
        theta = 2 * math.pi * rng.random()
        x, y = r * math.cos(theta), r * math.sin(theta)
        if placed and np.min(np.hypot(pos[:placed, 0] - x, pos[:placed, 1] - y)) < spacing * radius:
            continue
        pos[placed] = x, y
        placed += 1
    return pos


@pytest.mark.parametrize("seed,n,spacing", [(1, 150, 2.0), (2, 300, 1.0), (3, 2, 2.0), (4, 120, 1.3)])
def test_cell_list_gives_the_all_pairs_rows_in_their_order(seed, n, spacing):
    rng = np.random.default_rng(seed)
    radius, drum_radius = 0.005, 0.1
    pos = _random_bed(n, radius, drum_radius, rng, spacing)
    expected, found, cells, found_cells = _both_lists(pos, radius, drum_radius)
    assert found_cells == found
    np.testing.assert_array_equal(cells[:found], expected)
    # every pair closer than the reach is there, and no other (checked against numpy)
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    i, j = np.nonzero(np.triu(d < REACH * radius, 1))
    np.testing.assert_array_equal(expected, np.column_stack([i, j]))
    assert found > (n // 2 if spacing < 2.5 and n > 2 else -1)


def test_cell_list_puts_centres_outside_the_drum_or_nan_in_the_edge_cells():
    radius, drum_radius = 0.005, 0.05
    pos = np.array([[0.0, -0.04], [0.0, -0.0405], [0.3, 0.3], [0.301, 0.3], [np.nan, 0.0], [-0.2, -0.2]])
    expected, found, cells, found_cells = _both_lists(pos, radius, drum_radius)
    assert found_cells == found == 2  # (0, 1) inside, (2, 3) beyond the corner
    np.testing.assert_array_equal(cells[:found], expected)


def test_pair_capacity_holds_the_densest_live_packing():
    """Centres at least r apart (every overlap within the failure limit) never overflow the list."""
    radius, drum_radius = 0.005, 0.05
    n = 1600
    # a triangular lattice of spacing r: the densest arrangement with all overlaps <= r
    rows = []
    spacing = radius
    for row in range(40):
        for col in range(40):
            rows.append(((col + 0.5 * (row % 2)) * spacing - 0.02, row * spacing * math.sqrt(3) / 2 - 0.02))
    pos = np.array(rows[:n])
    expected, found, cells, found_cells = _both_lists(pos, radius, drum_radius)
    assert found_cells == found <= k.pair_capacity(n, 1.0) < n * (n - 1) // 2
    # 18 neighbours within 2.5 r (at r, sqrt(3) r and 2 r) inside the patch: 9 pairs per particle, less at its
    # edges; the bound, 17.5, is within a factor of two of that
    assert 8 < found / n < 9
    assert k.pair_capacity(n, 1.0) == math.ceil(17.5 * n)


def _bed_scene(**changes) -> Scene:
    base = Scene(drum=Drum(diameter=0.1, omega=3.0),
                 particles=Particles(fill=0.3, diameter=0.005, rotating=True),
                 contact=Contact(friction=0.5, wall_friction=0.5),
                 time=Time(end=0.05, sample_interval=0.01, settle_time=0.05))
    return scene_with(base, changes)


def test_a_run_is_the_same_with_either_neighbour_search():
    scene = resolve(_bed_scene())
    assert scene.cell_list == (scene.count >= CELL_LIST_MIN_COUNT)
    pos, vel, spin = engine.start_state(scene)
    params, iparams = engine.kernel_parameters(scene)
    runs = []
    for cells in (1, 0):
        iparams[k.I_CELL_LIST] = cells
        samples, summary = engine.sampled_run(pos.copy(), vel.copy(), spin.copy(), params, iparams)
        runs.append((samples, summary))
    (a, sa), (b, sb) = runs
    assert sa[k.S_STATUS] == sb[k.S_STATUS] == k.STATUS_OK
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)  # bit for bit: the same pairs in the same order
    assert np.abs(a.pos[-1] - a.pos[0]).max() > 1e-4  # the bed moved


def test_an_overflowing_pair_list_fails_the_run_as_overlapping():
    scene = resolve(_bed_scene())
    n = scene.count
    rng = np.random.default_rng(5)
    pos = rng.uniform(-0.5, 0.5, (n, 2)) * scene.radius + np.array([0.0, -0.03])  # all within a radius
    params, iparams = engine.kernel_parameters(scene)
    _, summary = engine.run_kernel(pos, np.zeros_like(pos), np.zeros(n), params, iparams)
    assert k.STATUS_NAMES[int(summary[k.S_STATUS])] == "overlap"
    assert summary[k.S_MAX_OVERLAP] > scene.radius


# --------------------------------------------------------------------------- fill: config and resolution
def test_count_and_fill_are_alternatives():
    assert Particles(fill=0.3).count is None
    with pytest.raises(ValueError, match="give count or fill, not both"):
        Particles(count=10, fill=0.3)
    with pytest.raises(ValueError, match="particles.count: give a number"):
        Particles(count=None)
    with pytest.raises(ValueError, match="less than or equal to 0.7"):
        Particles(fill=0.75)
    # a swept count or fill replaces the other
    assert scene_with(Scene(), {"particles.fill": 0.4}).particles.count is None
    assert scene_with(_bed_scene(), {"particles.count": 4}).particles == Particles(count=4, diameter=0.005,
                                                                                   rotating=True)


def test_n_follows_from_the_fill_and_the_packing_fraction():
    scene = resolve(_bed_scene(**{"particles.fill": 0.3}))
    ratio = 0.1 / 0.005
    assert scene.count == bed_count(0.3, 0.05, 0.0025) == round(0.3 * BED_PACKING_FRACTION * ratio**2) == 103
    assert scene.fill == 0.3 and scene.to_dict()["particles"]["fill"] == 0.3
    # counted scenes carry no fill key: their run ids are what they were
    assert "fill" not in resolve(Scene()).to_dict()["particles"]
    assert resolve(_bed_scene(**{"particles.fill": 0.4})).run_id != scene.run_id


def test_a_bed_whose_stored_trajectory_exceeds_the_memory_limit_is_refused_naming_the_key(tmp_path):
    """A long bed sampled every ms runs in bounded memory; what it is asked to store is refused
    when it would not fit, naming output.trajectory_interval (and nothing is written)."""
    from drumsweep.config import parse_config
    from drumsweep.sweep import execute

    scene = {"drum": {"diameter": 0.2, "omega": 5.0}, "particles": {"fill": 0.5, "diameter": 0.002},
             "time": {"end": 5.0, "sample_interval": 0.001}}
    resolve(_bed_scene(**{"particles.fill": 0.5, "particles.diameter": 0.002, "time.end": 5.0,
                          "time.sample_interval": 0.001}))  # the run itself is not refused
    config = parse_config({"scene": scene, "output": {"trajectory_interval": 0.001}})
    with pytest.raises(ConfigError, match=r"^output.trajectory_interval: the stored trajectory .* MB .* every"):
        execute(config, tmp_path / "out", jobs=1, progress=False)
    assert not (tmp_path / "out" / "sweep.yaml").exists()


def test_the_lattice_places_any_fill_up_to_0_7_without_overlap():
    for fill in (0.05, 0.3, 0.7):
        scene = resolve(_bed_scene(**{"particles.fill": fill, "drum.diameter": 0.2}))
        pos = engine.lattice_particles(scene, np.random.default_rng(1))
        assert pos.shape == (scene.count, 2)
        gaps = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1)) + 3 * np.eye(scene.count)
        assert gaps.min() > 2 * scene.radius  # apart by the lattice gap (0.01 d) less the jitter
        assert np.hypot(pos[:, 0], pos[:, 1]).max() < scene.centre_radius


@pytest.mark.parametrize("fill", [0.2, 0.5, 0.7])
def test_the_settled_bed_fills_what_was_asked(fill):
    """D/d = 40, settled 0.5 s at rest: the settled fill (bed.settled_fill) is within one lattice
    row of the requested one; a row's area is the surface's resolution."""
    scene = resolve(scene_with(_bed_scene(), {"drum.diameter": 0.4, "particles.diameter": 0.01,
                                               "particles.fill": fill, "time.settle_time": 0.5}))
    pos, _, _ = engine.start_state(scene)
    settled = bed.settled_fill(pos, scene.radius, scene.drum_radius)
    level = pos[:, 1].max()
    chord = 2 * math.sqrt(scene.drum_radius**2 - level**2)
    row = chord * math.sqrt(3) * scene.radius / (math.pi * scene.drum_radius**2)
    assert abs(settled - fill) < row, (settled, row)
    assert pos[:, 1].min() < -scene.centre_radius + 1e-3 * scene.radius  # it sits on the wall


# --------------------------------------------------------------------------- bed outcomes on made-up samples
def _rigid_samples(omega, n_samples=201, interval=0.02, rng_seed=0):
    """A bed turning rigidly with the drum at omega: every particle on a ring, touching its neighbours."""
    rng = np.random.default_rng(rng_seed)
    n = 60
    radius, drum_radius = 0.005, 0.1
    start = rng.uniform(0, 2 * math.pi, n)
    rho = drum_radius - radius - rng.uniform(0, 3 * radius, n)
    rho[0] = drum_radius - radius  # on the wall
    time = np.arange(n_samples) * interval
    angle = start[None, :] + omega * time[:, None]
    pos = np.stack([rho * np.sin(angle), -rho * np.cos(angle)], axis=-1)
    vel = omega * np.stack([-pos[..., 1], pos[..., 0]], axis=-1)
    spin = np.full((n_samples, n), omega)
    contacts = np.full((n_samples, n), 2 << 1, dtype=np.int32) | (rho == rho.max())
    import types
    scene = types.SimpleNamespace(drum_radius=drum_radius, radius=radius, particle_radii=np.full(n, radius),
                                  free_flight_gap=1e-3, omega=omega, gravity=9.81, sample_interval=interval,
                                  min_orbit_rate=0.5)
    return scene, time, pos, vel, spin, angle, contacts, omega * time


def test_a_bed_turning_with_the_wall_all_round_is_centrifuging():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(10.0)  # 20 rad in the window
    out = bed.bed_outcomes(scene, time, pos, vel, spin, phi, contacts, drum)
    assert out["centrifuged_fraction"] == 1.0
    assert out["flowing_fraction"] == 0.0 and out["flight_fraction"] == 0.0
    assert out["wall_speed_ratio"] == pytest.approx(1.0, rel=1e-12)  # (R - r) Omega + r Omega = Omega D/2
    assert out["form_of_motion"] == "centrifuging" and math.isnan(out["dynamic_angle_deg"])


def test_particles_circulating_round_the_axis_between_wall_and_surface_are_not_riding_with_it():
    """A bed covering the axis (fill > 0.5) circulates round it: the angles advance as fast as a
    rigid turn, but each particle's distance from the axis swings from the wall to the surface."""
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(10.0)
    swing = 1.0 - 0.3 * (1.0 - np.cos(3.0 * time))[:, None]  # down to 0.4 of the distance, thrice a 6 s loop
    circulating = pos * swing[..., None]
    riding = bed.centrifuged_fraction(phi, drum, bed.window_start(time), 0.5, pos, scene.particle_radii)
    circulated = bed.centrifuged_fraction(phi, drum, bed.window_start(time), 0.5, circulating, scene.particle_radii)
    assert riding == 1.0 and circulated == 0.0
    # a jostle within a diameter keeps the layer
    jostled = pos * (1.0 + 0.9 * scene.radius / scene.drum_radius * np.sin(7.0 * time))[:, None, None]
    assert bed.centrifuged_fraction(phi, drum, bed.window_start(time), 0.5, jostled, scene.particle_radii) == 1.0


def test_less_than_a_revolution_of_rigid_turning_is_not_centrifuging():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(1.0)  # 2 rad in the window
    out = bed.bed_outcomes(scene, time, pos, vel, spin, phi, contacts, drum)
    assert out["centrifuged_fraction"] == 0.0
    assert out["resting_fraction"] == 1.0  # one rigid block all along
    assert out["form_of_motion"] == "slumping"


def test_a_bed_at_rest_in_a_turning_drum_is_slipping():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(1.0)
    still = np.broadcast_to(pos[:1], pos.shape)
    out = bed.bed_outcomes(scene, time, still, np.zeros_like(vel), np.zeros_like(spin),
                           np.broadcast_to(phi[:1], phi.shape), contacts, drum)
    assert out["wall_speed_ratio"] == 0.0 and out["form_of_motion"] == "slipping"


def test_long_contactless_flights_are_counted_short_ones_not():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(1.0)
    contacts = contacts.copy()
    pos = pos.copy()
    pos[:, 0] = 0.0  # particle 0 at the centre, far from the wall
    contacts[:, 0] = 0  # ... touching nothing from the start: in flight over the whole window
    contacts[::4, 1] = 0  # particle 1 loses its contacts for single samples only
    window = time.size - bed.window_start(time)
    expected = window / (window * pos.shape[1])
    samples = math.ceil(bed.FLIGHT_TIME / 0.02) + 1
    found = bed.flight_fraction(pos, contacts, bed.window_start(time), 0.1, 0.005, 1e-3, samples)
    assert found == pytest.approx(expected)


def test_the_forms_are_classified_in_their_order():
    assert bed.classify(0.96, 0.5, 1.0, 0.0, 0.9) == "centrifuging"
    assert bed.classify(0.5, bed.CATARACT_FLIGHT_FRACTION, 1.0, 0.0, 0.9) == "cataracting"
    assert bed.classify(0.0, 0.0, 0.2, 0.9, 0.0) == "slipping"
    assert bed.classify(0.0, 0.0, 0.9, bed.SLUMP_RESTING_FRACTION, 0.0) == "slumping"
    assert bed.classify(0.0, 0.0, 0.9, 0.0, bed.CASCADE_FLOWING_FRACTION) == "cascading"
    assert bed.classify(0.0, 0.0, 0.9, 0.0, 0.1) == "rolling"
    assert bed.FORMS == ("slipping", "slumping", "rolling", "cascading", "cataracting", "centrifuging")


# --------------------------------------------------------------------------- bed sweeps (planning only)
def test_a_grid_over_fill_and_omega_reports_n_as_count():
    from drumsweep.config import parse_config
    from drumsweep.search import plan

    config = parse_config({"scene": _bed_scene().model_dump(),
                           "sweep": {"kind": "grid", "particles.fill": [0.2, 0.4], "drum.omega": [1.0, 2.0]}})
    search = plan(config)
    runs = search.next_round()
    assert len(runs) == 4 and search.parameter_columns == ("particles.fill", "drum.omega")
    counts = {run.params["particles.fill"]: run.params["count"] for run in runs}
    assert counts == {0.2: bed_count(0.2, 0.05, 0.0025), 0.4: bed_count(0.4, 0.05, 0.0025)}


def test_critical_omega_over_fills_bisects_on_the_whole_bed_centrifuging():
    from drumsweep.config import parse_config
    from drumsweep.search import plan

    config = parse_config({"scene": _bed_scene().model_dump(),
                           "sweep": {"kind": "critical_omega", "wall_friction": [0.9], "fill": [0.2, 0.4],
                                     "omega": {"min": 4.0, "max": 12.0, "coarse_points": 3, "tolerance": 1.0}}})
    search = plan(config)
    assert search.parameter_columns == ("protocol", "ramp_rate", "wall_friction", "fill", "omega")
    assert search.overrides == {}
    threshold = {0.2: 7.3, 0.4: 9.1}  # made-up whole-bed critical speeds
    rounds = 0
    while runs := search.next_round():
        rounds += 1
        for run in runs:
            assert run.scene.rotating and run.scene.fill == run.params["fill"]  # the scene's particles
            ring = run.params["omega"] >= 8.0  # the ring criterion passing is not enough
            whole = run.params["omega"] >= threshold[run.params["fill"]]
            search.record(run, {"status": "ok", "centrifugal": ring, "t_centrifugal_s": math.nan,
                                "revolutions_to_centrifugal": math.nan,
                                "form_of_motion": "centrifuging" if whole else "cataracting",
                                "centrifuged_fraction": 0.96 if whole else 0.6})
    rows = {row["fill"]: row for row in search.summary_rows()}
    # brackets [4, 8] -> [6, 8] -> [7, 8] and [8, 12] -> [8, 10] -> [9, 10]; the ring criterion (8) is ignored
    assert rows[0.2]["omega_c"] == 8.0 and rows[0.2]["omega_low"] == 7.0
    assert rows[0.4]["omega_c"] == 10.0 and rows[0.4]["omega_low"] == 9.0
    assert rows[0.4]["count"] == bed_count(0.4, 0.05, 0.0025)
    assert rows[0.4]["froude_c"] == pytest.approx(10.0**2 * 0.05 / 9.81)
    assert rounds == 3  # the coarse scan (4, 8, 12), then two halvings of the 4 rad/s bracket to 1 rad/s


def test_critical_omega_over_fills_counts_a_bed_centrifugal_from_min_centrifuged_fraction():
    from drumsweep.config import ConfigError, parse_config
    from drumsweep.search import plan

    def sweep(**extra):
        return {"kind": "critical_omega", "wall_friction": [0.9], "fill": [0.4],
                "omega": {"min": 4.0, "max": 12.0, "coarse_points": 3, "tolerance": 1.0}, **extra}

    def omega_c(config) -> float:
        search = plan(config)
        while runs := search.next_round():
            for run in runs:  # 95 % of the bed rides with the wall from 6 rad/s, all of it from 9 rad/s
                omega = run.params["omega"]
                fraction = 1.0 if omega >= 9.0 else 0.96 if omega >= 6.0 else 0.5
                search.record(run, {"status": "ok", "centrifugal": True, "form_of_motion": "",
                                    "centrifuged_fraction": fraction, "t_centrifugal_s": math.nan,
                                    "revolutions_to_centrifugal": math.nan})
        return next(iter(search.summary_rows()))["omega_c"]

    scene = _bed_scene().model_dump()
    assert omega_c(parse_config({"scene": scene, "sweep": sweep()})) == 6.0  # [4, 8] -> [4, 6] -> [5, 6]
    every = parse_config({"scene": scene, "sweep": sweep(min_centrifuged_fraction=1.0)})
    assert omega_c(every) == 9.0  # [8, 12] -> [8, 10] -> [8, 9]
    assert "centrifuged_fraction >= 1" in " ".join(plan(every).describe())
    with pytest.raises(ConfigError, match="min_centrifuged_fraction applies to beds"):
        parse_config({"scene": scene, "sweep": {**sweep(min_centrifuged_fraction=1.0), "fill": None}})


# --------------------------------------------------------------------------- beds that run (slow)
def _paper_bed(froude: float) -> Scene:
    """D = 0.2 m, d = 5 mm, fill 0.3, rotating, mu = mu_w = 0.5, 5 s (scripts/bed_forms.py)."""
    omega = math.sqrt(froude * 9.81 / 0.1)
    return Scene(drum=Drum(diameter=0.2, omega=omega), particles=Particles(fill=0.3, diameter=0.005, rotating=True),
                 contact=Contact(friction=0.5, wall_friction=0.5), time=Time(end=5.0, sample_interval=0.01))


@pytest.mark.slow
def test_a_bed_at_froude_0_03_rolls_at_its_angle_of_repose():
    scene = resolve(_paper_bed(0.03))
    assert scene.omega == pytest.approx(1.7155, abs=1e-4) and scene.cell_list
    out = engine.run_scene(scene, keep_trajectory=False).outcome
    assert out["status"] == "ok" and out["count"] == scene.count >= 300
    assert out["form_of_motion"] in ("rolling", "cascading"), out
    assert 15.0 < out["dynamic_angle_deg"] < 45.0
    assert out["froude"] == pytest.approx(0.03, rel=1e-9)
    assert out["centrifuged_fraction"] == 0.0


@pytest.mark.slow
def test_the_form_of_motion_follows_the_documented_order_as_omega_rises():
    forms = [engine.run_scene(resolve(_paper_bed(fr)), keep_trajectory=False).outcome["form_of_motion"]
             for fr in (0.001, 0.03, 0.1, 0.3)]
    order = [bed.FORMS.index(form) for form in forms]
    assert order == sorted(order), forms
    assert forms[0] == "slumping" and forms[-1] == "cataracting", forms  # Mellmann: Fr 1e-5..1e-3, 0.1..1


@pytest.mark.slow
def test_a_spun_down_thick_bed_lets_its_innermost_particles_fall_at_a_speed_that_holds_a_thin_one():
    """configs/beds/critical_omega_fill_spun_down.yaml (D/d = 20, mu_w = 0.9, mu = 0.5, started
    centrifuged at 30 rad/s) slowed to 19.5 rad/s: every particle of the fill-0.2 bed rides with the wall, while the
    fill-0.6 bed, whose innermost particles are 2.6 cm nearer the axis (R sqrt(1 - fill)), has lost
    some of them, though fewer than the 5 % the form of motion tolerates (docs/beds.md measures the
    every-particle Omega_c over 15 seeds: 17.6 and 20.6 rad/s)."""
    from pathlib import Path

    from drumsweep.config import load_config

    config = Path(__file__).resolve().parents[1] / "configs" / "beds" / "critical_omega_fill_spun_down.yaml"
    base = load_config(config).scene
    assert (base.drum.omega_start, base.drum.spin_up_time, base.time.end) == (30.0, 3.0, 6.0)
    thin, thick = (engine.run_scene(resolve(scene_with(base, {"drum.omega": 19.5, "particles.fill": fill})),
                                    keep_trajectory=False).outcome for fill in (0.2, 0.6))
    assert thin["status"] == thick["status"] == "ok" and (thin["count"], thick["count"]) == (69, 206)
    assert thin["centrifuged_fraction"] == 1.0
    assert bed.CENTRIFUGED_FRACTION <= thick["centrifuged_fraction"] < 1.0
    assert thin["form_of_motion"] == thick["form_of_motion"] == "centrifuging"
