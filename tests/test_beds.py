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
    for cells in (1, 0):  # on the many-particle path (the bed path always takes the cell list: tests/test_bed_path.py)
        iparams[k.I_CELL_LIST] = cells
        samples, summary = engine.sampled_run(pos.copy(), vel.copy(), spin.copy(), params, iparams, path="many")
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
def _made_up_scene(omega, radius=0.005, drum_radius=0.1, n=60, **changes):
    """The numbers of a resolved scene that the bed's recorders read (a fixed drum unless changed)."""
    import types

    values = dict(drum_radius=drum_radius, drum_diameter=2 * drum_radius, radius=radius,
                  particle_radii=np.full(n, radius), free_flight_gap=1e-3, omega=omega, omega_start=0.0, gravity=9.81,
                  min_orbit_rate=0.5, window_revolutions=2.0, spin_up_time=0.0, spin_down_time=0.0, fill=0.3)
    values.update(changes)
    return types.SimpleNamespace(**values)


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
    scene = _made_up_scene(omega, radius, drum_radius, n)
    return scene, time, pos, vel, spin, angle, contacts, omega * time


@pytest.mark.unit
def test_a_bed_turning_with_the_wall_all_round_is_centrifuging():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(10.0)  # 20 rad in the window
    out = bed.bed_outcomes(scene, time, pos, vel, spin, phi, contacts, drum)
    assert out["centrifuged_fraction"] == 1.0
    assert out["flowing_fraction"] == 0.0 and out["flight_fraction"] == 0.0 and out["thrown_fraction"] == 0.0
    assert out["flowing_layer_d"] == 0.0
    assert out["bulk_rotation_ratio"] == pytest.approx(1.0, rel=1e-12)  # the rigid fit turns with the drum
    assert out["wall_speed_ratio"] == pytest.approx(1.0, rel=1e-12)  # (R - r) Omega + r Omega = Omega D/2
    assert out["form_of_motion"] == "centrifuging" and math.isnan(out["dynamic_angle_deg"])
    assert math.isnan(out["omega_riding_up_rad_s"]) and math.isnan(out["omega_riding_down_rad_s"])  # no ramp


@pytest.mark.unit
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


@pytest.mark.unit
def test_less_than_a_revolution_of_rigid_turning_is_not_centrifuging():
    """A bed turning with the drum as one block through the whole window: the rising phase of a
    slump longer than the window, slumping (it turns, so it is not slipping)."""
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(1.0)  # 2 rad in the window
    out = bed.bed_outcomes(scene, time, pos, vel, spin, phi, contacts, drum)
    assert out["centrifuged_fraction"] == 0.0
    assert out["resting_fraction"] == 1.0  # one rigid block all along
    assert out["bulk_rotation_ratio"] == pytest.approx(1.0, rel=1e-12)
    assert out["form_of_motion"] == "slumping"


@pytest.mark.unit
def test_a_bed_at_rest_in_a_turning_drum_is_slipping():
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(1.0)
    still = np.broadcast_to(pos[:1], pos.shape)
    out = bed.bed_outcomes(scene, time, still, np.zeros_like(vel), np.zeros_like(spin),
                           np.broadcast_to(phi[:1], phi.shape), contacts, drum)
    assert out["wall_speed_ratio"] == 0.0 and out["form_of_motion"] == "slipping"


@pytest.mark.unit
def test_a_resting_bed_whose_wall_layer_rolls_in_place_is_slipping_not_slumping():
    """A frictionless bed at rest at the bottom of a turning drum (mu = 0, docs/beds.md): every
    centre still, the particles on the wall spinning so that their surfaces keep up with the wall
    (wall speed ratio 1), the bed's own rotation 0: slipping, though it rests all the time."""
    omega = 3.0
    scene, time, pos, vel, spin, phi, contacts, drum = _rigid_samples(omega)
    still = np.broadcast_to(pos[:1], pos.shape)
    on_wall = (contacts[0] & 1).astype(bool)
    rolling = np.where(on_wall, omega * scene.drum_radius / scene.radius, 0.0)  # v.t = 0: w r = Omega D/2
    out = bed.bed_outcomes(scene, time, still, np.zeros_like(vel), np.broadcast_to(rolling, spin.shape),
                           np.broadcast_to(phi[:1], phi.shape), contacts, drum)
    assert out["wall_speed_ratio"] == pytest.approx(1.0, rel=1e-12)  # the wall layer rolls with the wall
    assert out["resting_fraction"] == 1.0 and out["bulk_rotation_ratio"] == 0.0
    assert out["form_of_motion"] == "slipping"
    # the measures of criteria 3 alone (no rotation measured) would have said slumping
    assert bed.classify(0.0, 0.0, 1.0, 1.0, 0.0, 1.0) == "slumping"


def _flight_samples(drum_diameter, interval=0.01, duration=1.0):
    """Particle 0 falls freely from rest at the drum's centre (exact samples of the parabola) for
    0.06 s; particle 1 touches nothing at every sample but moves at a constant velocity
    (supported between the samples); the rest touch their neighbours and sit still."""
    n = 60
    scene = _made_up_scene(1.0, 0.0025, 0.5 * drum_diameter, n)
    time = np.arange(round(duration / interval) + 1) * interval
    pos = np.zeros((time.size, n, 2))
    pos[:, 2:, 1] = -0.5 * drum_diameter + 0.003
    pos[:, 2:, 0] = np.linspace(-0.3, 0.3, n - 2) * drum_diameter
    vel = np.zeros_like(pos)
    falling = (time >= 0.6) & (time <= 0.66 + 1e-9)
    since = time[falling] - 0.6
    pos[falling, 0, 1] = 0.02 * drum_diameter - 0.5 * 9.81 * since**2
    vel[falling, 0, 1] = -9.81 * since
    pos[:, 1] = [0.0, -0.1 * drum_diameter]
    vel[:, 1] = [0.01, 0.0]
    contacts = np.full((time.size, n), 2 << 1, dtype=np.int32)
    contacts[falling, 0] = 0
    contacts[:, 1] = 0
    return scene, time, pos, vel, contacts


@pytest.mark.unit
def test_the_flight_time_scales_with_the_drum():
    assert bed.flight_time(0.2, 9.81) == pytest.approx(bed.FLIGHT_TIME_FACTOR * math.sqrt(0.2 / 9.81))
    assert bed.flight_time(0.2, 9.81) == pytest.approx(2 * bed.flight_time(0.05, 9.81))
    assert bed.flight_time(0.2, 9.81) == pytest.approx(0.0714, abs=1e-4)
    assert bed.flight_intervals(0.05, 9.81, 0.01) == 4  # 0.0357 s: four intervals of 0.01 s
    assert bed.flight_intervals(0.05, 9.81, 0.05) == 2  # at least two
    # a free fall of 0.06 s is a throw in a 5-cm drum (0.036 s), not in a 20-cm one (0.071 s)
    for diameter, thrown in ((0.05, True), (0.2, False)):
        scene, time, pos, vel, contacts = _flight_samples(diameter)
        intervals = bed.flight_intervals(diameter, 9.81, 0.01)
        flight, throws = bed.flight_fraction(pos, vel, contacts, time, bed.window_start(time), scene.drum_radius,
                                             scene.radius, scene.free_flight_gap, 9.81, intervals)
        # particle 0 flies 6 intervals; from the `intervals`-th on it counts, up to the 6th
        assert flight == pytest.approx((6 - intervals + 1) / (51 * 60) if thrown else 0.0)
        assert throws == pytest.approx(1 / 60 if thrown else 0.0)  # particle 1 never flies: it is supported
        out = bed.bed_outcomes(scene, time, pos, vel, np.zeros(pos.shape[:2]), np.zeros(pos.shape[:2]), contacts,
                               time.copy())
        assert out["thrown_fraction"] == pytest.approx(throws) and out["flight_fraction"] == pytest.approx(flight)


@pytest.mark.unit
def test_a_flight_continues_across_the_chunks_a_recorder_is_fed():
    scene, time, pos, vel, contacts = _flight_samples(0.05)
    whole = bed.BedRecorder(scene, 0.5, 0.01)
    whole.add(time, pos, vel, np.zeros(pos.shape[:2]), np.zeros(pos.shape[:2]), contacts, time)
    parts = bed.BedRecorder(scene, 0.5, 0.01)
    for chunk in (slice(0, 63), slice(63, 64), slice(64, None)):  # cut inside the flight
        parts.add(time[chunk], pos[chunk], vel[chunk], np.zeros(pos[chunk].shape[:2]),
                  np.zeros(pos[chunk].shape[:2]), contacts[chunk], time[chunk])
    split, joined = parts.outcomes(), whole.outcomes()
    assert split.keys() == joined.keys()
    for key, value in joined.items():
        assert split[key] == value or (isinstance(value, float) and math.isnan(value) and math.isnan(split[key])), key
    assert joined["thrown_fraction"] == pytest.approx(1 / 60)


@pytest.mark.unit
def test_the_flowing_layer_is_measured_in_diameters_over_the_surface_chord():
    assert bed.surface_chord(0.5) == pytest.approx(2.0, abs=1e-9)  # a half-full drum: the diameter
    assert bed.surface_chord(0.0) == pytest.approx(0.0, abs=1e-6)
    theta = 2.0 * math.acos(0.4)  # a chord 0.4 R below the centre
    assert bed.surface_chord((theta - math.sin(theta)) / (2 * math.pi)) == pytest.approx(2 * math.sqrt(1 - 0.16))
    # a bed at rest, 10 columns x 6 rows; in each row one particle moves at +1 m/s and one at -1 m/s:
    # the bed's mean velocity and rotation stay 0, and exactly those 12 flow
    n, radius = 60, 0.005
    scene = _made_up_scene(1.0, radius, 0.1, n)
    x, y = np.meshgrid(np.linspace(-0.05, 0.05, 10), np.linspace(-0.09, -0.04, 6))
    pos = np.stack([x.ravel(), y.ravel()], axis=-1)
    vel = np.zeros_like(pos)
    vel[0::10, 0], vel[9::10, 0] = 1.0, -1.0
    contacts = np.full(n, 2 << 1, dtype=np.int32)
    area = np.full(n, math.pi * radius**2)
    fractions, rates, areas = bed.bed_motion(pos[None], vel[None], contacts[None], 0.1, area)
    assert fractions[0] == pytest.approx(12 / 60) and rates[0] == pytest.approx(0.0, abs=1e-12)
    assert areas[0] == pytest.approx(12 * math.pi * radius**2)
    samples = 21
    time = np.arange(samples) * 0.02
    out = bed.bed_outcomes(scene, time, np.broadcast_to(pos, (samples, n, 2)), np.broadcast_to(vel, (samples, n, 2)),
                           np.zeros((samples, n)), np.zeros((samples, n)), np.broadcast_to(contacts, (samples, n)),
                           0.1 * time)
    from drumsweep.scene import BED_PACKING_FRACTION

    expected = 12 * math.pi * radius**2 / BED_PACKING_FRACTION / (bed.surface_chord(0.3) * 0.1) / (2 * radius)
    assert out["flowing_fraction"] == pytest.approx(12 / 60)
    assert out["flowing_layer_d"] == pytest.approx(expected, rel=1e-12)
    assert out["resting_fraction"] == 0.0


@pytest.mark.unit
def test_the_forms_are_classified_in_their_order():
    # classify(centrifuged, thrown, wall ratio, resting, layer [d], bulk rotation)
    assert bed.classify(0.96, 0.5, 1.0, 0.0, 9.0, 1.0) == "centrifuging"
    assert bed.classify(0.5, bed.CATARACT_THROWN_FRACTION, 1.0, 0.0, 9.0, 0.5) == "cataracting"
    assert bed.classify(0.0, 0.0, 0.2, 0.9, 0.0, 0.5) == "slipping"  # sliding on the wall
    assert bed.classify(0.0, 0.0, 0.9, bed.SLIP_RESTING_FRACTION, 0.0, 0.09) == "slipping"  # not turning, not flowing
    assert bed.classify(0.0, 0.0, 0.9, 0.9, 0.0, 0.09) == "slumping"  # not turning, but it flows at times
    assert bed.classify(0.0, 0.0, 0.9, 1.0, 0.0, bed.SLIP_ROTATION_RATIO) == "slumping"  # turning with the drum
    assert bed.classify(0.0, 0.0, 0.9, bed.SLUMP_RESTING_FRACTION, 0.0, 0.5) == "slumping"
    assert bed.classify(0.0, 0.0, 0.9, 0.0, bed.CASCADE_LAYER_DIAMETERS, 0.5) == "cascading"
    assert bed.classify(0.0, 0.0, 0.9, 0.0, 1.9, 0.5) == "rolling"
    assert bed.FORMS == ("slipping", "slumping", "rolling", "cascading", "cataracting", "centrifuging")


# --------------------------------------------------------------------------- riding on a ramp (made-up samples)
def _layered_ramp(joins=(4.0, 6.0, 8.0), rate=2.0, interval=0.01, end=6.0, per_layer=20, falls=False):
    """A bed of three layers on a drum ramping up at ``rate`` from rest (Omega = rate t): layer k
    (k = 0 on the wall, 1.8 r apart inwards) rests at the bottom until Omega reaches joins[k] and
    turns rigidly with the drum from then on.  With ``falls`` the drum ramps down from rate x end
    instead, every layer turns with it from the start, and layer k drops 3 diameters towards the
    axis and stops once Omega falls to joins[k]."""
    radius, drum_radius = 0.005, 0.1
    n = per_layer * len(joins)
    scene = _made_up_scene(rate * end, radius, drum_radius, n, spin_up_time=end)
    time = np.arange(round(end / interval) + 1) * interval
    omega = rate * (end - time) if falls else rate * time
    drum = rate * (end * time - 0.5 * time**2) if falls else 0.5 * rate * time**2
    layer = np.repeat(np.arange(len(joins)), per_layer)
    rho = drum_radius - radius - 1.8 * radius * layer
    start = np.tile(np.linspace(-0.5, 0.5, per_layer), len(joins))
    joined = np.array(joins)[layer]
    moment = (end - joined / rate) if falls else joined / rate  # the time each particle joins or falls
    drum_then = np.interp(moment, time, drum)
    if falls:
        phi = start[None, :] + np.minimum(drum[:, None], drum_then[None, :])
        rho = np.where(time[:, None] >= moment[None, :], rho - 6 * radius, rho)
    else:
        phi = start[None, :] + np.maximum(drum[:, None] - drum_then[None, :], 0.0)
        rho = np.broadcast_to(rho, phi.shape)
    pos = np.stack([rho * np.sin(phi), -rho * np.cos(phi)], axis=-1)
    return scene, time, pos, phi, drum, omega, rho, moment, drum_then


@pytest.mark.unit
def test_the_riding_series_of_a_bed_whose_inner_layers_join_as_omega_rises():
    scene, time, pos, phi, drum, omega, rho, moment, drum_then = _layered_ramp()
    recorder = bed.RidingRecorder(scene)
    for chunk in (slice(0, 137), slice(137, 138), slice(138, None)):
        recorder.add(time[chunk], pos[chunk], phi[chunk], drum[chunk], omega[chunk], np.arange(time.size)[chunk])
    series = recorder.series()
    assert recorder.blocks == 8  # two revolutions in quarters
    assert set(series) == set(bed.RIDING_FIELDS) and series["fraction"].size == 15
    # every point: the window ends at a mark (the drum's turn first at a quarter revolution) ...
    index = np.searchsorted(time, series["time"])
    turned = drum[index] / bed.RIDING_INTERVAL
    assert np.all(turned - np.floor(turned + 1e-9) < (omega[index] * 0.01) / bed.RIDING_INTERVAL + 1e-9)
    assert np.array_equal(series["step"], index)
    start = np.searchsorted(time, series["window_start_time"])
    np.testing.assert_allclose(drum[index] - drum[start], 4 * math.pi, atol=0.13)  # marks overshoot < Omega dt
    # ... a particle rides there once it advanced by max(min_orbit_rate x the window's turn, 2 pi)
    # since the window's start (it turns with the drum from its join on), and the innermost riding
    # particle is on the innermost such layer
    turn = drum[index] - drum[start]
    advance = (np.maximum(drum[index][:, None] - drum_then[None, :], 0.0)
               - np.maximum(drum[start][:, None] - drum_then[None, :], 0.0))
    rides = advance >= np.maximum(0.5 * turn, 2 * math.pi)[:, None]
    np.testing.assert_array_equal(series["fraction"], rides.mean(axis=1))
    assert 0 < series["fraction"][0] < series["fraction"][-1] == 1.0
    innermost = np.where(rides, rho[0][None, :], np.inf).min(axis=1)
    np.testing.assert_allclose(series["innermost_radius"], np.where(np.isfinite(innermost), innermost, np.nan))
    depth = (scene.drum_radius - series["innermost_radius"]) / 0.01
    np.testing.assert_allclose(series["innermost_depth"], depth)
    assert np.nanmin(series["innermost_depth"]) == pytest.approx(0.5)  # the wall layer
    assert np.nanmax(series["innermost_depth"]) == pytest.approx(0.5 + 2 * 0.9)  # two layers in, 1.8 r apart
    # Omega at the window's middle: half the window's turn (a revolution) before its end
    middle = np.searchsorted(time, series["time"] - 0.5 * (series["time"] - series["window_start_time"]))
    assert np.all(series["omega"] < omega[index]) and np.all(series["omega_change"] > 0)
    np.testing.assert_allclose(drum[index] - drum[np.searchsorted(omega, series["omega"] - 1e-9)], 2 * math.pi,
                               atol=0.2)
    assert np.all(middle <= index)
    # the onset: every particle rides from the window whose middle is at the innermost layer's join,
    # within a quarter revolution (the marks' spacing) of Omega's rise
    up, down = bed.riding_thresholds(series, 1.0)
    assert 8.0 - 0.05 <= up <= 8.0 + 2.0 * bed.RIDING_INTERVAL / 8.0 + 0.05 and math.isnan(down)
    two_layers, _ = bed.riding_thresholds(series, 0.6)  # 40 of 60 particles: the second layer
    assert 6.0 - 0.05 <= two_layers <= 6.0 + 2.0 * bed.RIDING_INTERVAL / 6.0 + 0.05


@pytest.mark.unit
def test_the_riding_series_of_a_centrifuged_bed_whose_inner_layers_fall_as_omega_falls():
    """The loss: a layer that drops by more than a diameter counts no more from the first window
    that holds its drop; that window's middle lies up to a revolution before it."""
    scene, time, pos, phi, drum, omega, rho, moment, drum_then = _layered_ramp(falls=True)
    recorder = bed.RidingRecorder(scene, direction=1.0)
    recorder.add(time, pos, phi, drum, omega)
    series = recorder.series()
    index = np.searchsorted(time, series["time"])
    fallen = moment[None, :] <= time[index][:, None]  # dropped at or before the window's last sample
    np.testing.assert_allclose(series["fraction"], 1.0 - fallen.mean(axis=1), rtol=0, atol=1e-12)
    assert series["fraction"][0] == 1.0 and series["fraction"][-1] < 1.0
    assert np.all(series["omega_change"] < 0) and np.all(series["step"] == -1)
    up, down = bed.riding_thresholds(series, 1.0)  # the innermost layer falls at 8 rad/s
    assert math.isnan(up) and 8.0 < down <= 8.0 + 2.0 * 2 * math.pi / 8.0 + 0.05  # a revolution's fall
    _, two_layers = bed.riding_thresholds(series, 0.6)  # the second layer falls at 6 rad/s
    assert 6.0 < two_layers <= 6.0 + 2.0 * 2 * math.pi / 6.0 + 0.05


@pytest.mark.unit
def test_the_ramp_thresholds_read_from_a_riding_series():
    series = {"omega": np.array([1, 2, 3, 4, 5, 5, 5, 4, 3, 2, 1.0]),
              "omega_change": np.array([1, 1, 1, 1, 1, 0, 0, -1, -1, -1, -1.0]),
              "fraction": np.array([0, 0.5, 0.96, 0.9, 0.97, 1, 1, 1, 0.95, 0.94, 0.2])}
    assert bed.riding_thresholds(series) == (3.0, 2.0)  # the first crossings; 0.95 still counts as riding
    assert bed.riding_threshold_points(series) == (2, 9)
    up, down = bed.riding_thresholds(series, 1.0)
    assert math.isnan(up) and down == 3.0  # all of it joined during the hold (no rising point), lost at 3
    held = dict(series, omega_change=np.zeros(11))  # a drum that does not ramp has neither
    assert all(math.isnan(v) for v in bed.riding_thresholds(held))
    never = dict(series, fraction=np.full(11, 0.5))
    assert all(math.isnan(v) for v in bed.riding_thresholds(never))
    # a loss needs riding before: a bed that starts the falling branch below the level has none
    late = dict(series, fraction=np.array([0, 0, 0, 0, 0, 0.9, 0.9, 0.9, 0.5, 0.2, 0.0]))
    assert all(math.isnan(v) for v in bed.riding_thresholds(late))


@pytest.mark.unit
def test_a_ramping_bed_needs_omega_and_reports_its_thresholds():
    scene, time, pos, phi, drum, omega, rho, moment, drum_then = _layered_ramp()
    n = pos.shape[1]
    recorder = bed.BedRecorder(scene, 0.5 * time[-1], 0.01)
    contacts = np.full(phi.shape, 2 << 1, dtype=np.int32)
    with pytest.raises(ValueError, match="omega"):
        recorder.add(time, pos, np.zeros_like(pos), np.zeros((time.size, n)), phi, contacts, drum)
    recorder = bed.BedRecorder(scene, 0.5 * time[-1], 0.01)
    recorder.add(time, pos, np.zeros_like(pos), np.zeros((time.size, n)), phi, contacts, drum, omega)
    out = recorder.outcomes()
    assert set(out) == set(bed.EMPTY)
    series = recorder.rides.series()
    assert (out["omega_riding_up_rad_s"], out["omega_riding_down_rad_s"]) == pytest.approx(
        bed.riding_thresholds(series), nan_ok=True)
    assert out["omega_riding_up_rad_s"] == pytest.approx(8.0, abs=0.5)  # 95 %: the innermost layer too (2/3 < 0.95)


# --------------------------------------------------------------------------- riding on a ramp (a real run)
def test_a_ramping_bed_records_its_riding_series_into_its_run_file_and_the_run_table(tmp_path):
    """A short real ramp (D/d = 20, fill 0.3, Omega 0 -> 30 rad/s over 1 s, then held 0.6 s): the riding
    series is the result's extra, its thresholds are the outcome's columns, and the run file
    (trajectory and all: MDAnalysis still reads it) and the run table give it back."""
    from drumsweep import store

    scene = resolve(_bed_scene(**{"drum.omega": 30.0, "drum.spin_up_time": 1.0, "time.end": 1.6}))
    result = engine.run_scene(scene)
    assert result.ok and bed.ramps(scene)
    series = result.extra[bed.RIDING_SERIES_KEY]
    assert set(series) == set(bed.RIDING_FIELDS) and series["fraction"].size >= 10
    assert np.all(np.diff(series["time"]) > 0) and np.all((series["fraction"] >= 0) & (series["fraction"] <= 1))
    omega = series["omega"]
    assert np.all((omega > 0) & (omega <= 30.0)) and series["omega_change"][0] > 0
    up, down = bed.riding_thresholds(series)
    assert result.outcome["omega_riding_up_rad_s"] == pytest.approx(up, nan_ok=True)
    assert math.isnan(result.outcome["omega_riding_down_rad_s"]) and math.isnan(down)
    folder = store.OutputFolder(tmp_path / "out")
    path = store.write_run(folder, result)
    back = store.read_riding_series(path)
    for key, values in series.items():
        np.testing.assert_array_equal(back[key], values)
    mda = pytest.importorskip("MDAnalysis")
    universe = mda.Universe.empty(scene.count).load_new(str(path), format="H5MD", convert_units=False)
    assert universe.trajectory.n_frames == result.trajectory.time.size > series["fraction"].size
    universe.trajectory[universe.trajectory.n_frames - 1]  # every frame's observables are there
    # a run table line keeps the series too
    store.append_run_records(folder, [store.encode_run_record(result)])
    table_path = folder.run_path(result.run_id)
    path.unlink()
    back = store.read_riding_series(table_path)
    for key, values in series.items():
        np.testing.assert_allclose(back[key], values, equal_nan=True, rtol=0, atol=0)
    # a bed without a ramp has none
    plain = engine.run_scene(resolve(_bed_scene()), keep_trajectory=False)
    assert bed.RIDING_SERIES_KEY not in plain.extra
    assert store.read_riding_series(store.write_run(folder, plain)) is None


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
def test_a_frictionless_bed_resting_at_the_bottom_is_slipping():
    """mu = 0 between the particles, fill 0.3, D = 0.2 m, d = 5 mm, Fr = 0.09 (scripts/bed_forms.py):
    the bed rests at the bottom all the time, its wall layer rolling in place (the particles'
    surfaces keep up with the wall), and does not turn: slipping (criteria 3 said slumping)."""
    scene = resolve(scene_with(_paper_bed(0.09), {"contact.friction": 0.0}))
    out = engine.run_scene(scene, keep_trajectory=False).outcome
    assert out["status"] == "ok" and out["count"] == 413
    assert out["form_of_motion"] == "slipping", out
    assert out["resting_fraction"] == 1.0 and out["flowing_fraction"] == 0.0
    assert abs(out["bulk_rotation_ratio"]) < 0.1 * bed.SLIP_ROTATION_RATIO
    assert out["wall_speed_ratio"] == pytest.approx(1.0, abs=0.01)
    assert abs(out["dynamic_angle_deg"]) < 1.0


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
