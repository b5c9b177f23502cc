"""The bed path (``kernels.advance_bed``: particles in cell order, re-sorted at every rebuild of the
list, the forces in a pass over the listed pairs and one over the particles) and its threads
(``advance_bed_threads``): the same bits as the many-particle path, for every law, and the contact
history carried by pair across the re-sorts; sweep workers on one of numba's threads.

Why bits and not a tolerance (but for the metered shell's sums, a diagnostic summed in another
order): each particle's force adds up in ``advance_many``'s order (its wall
contact, then its pairs by the partner's index) and each pair's contact is computed from the same
numbers by the same arithmetic, so reordering the particles in memory changes no sum.  Threads
split the particles and the listed pairs into ranges, and no sum crosses a range.
"""
from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from drumsweep import engine, executor
from drumsweep import kernels as k
from drumsweep.config import Contact, Drum, Particles, Scene, Time, scene_with
from drumsweep.scene import CELL_LIST_MIN_COUNT, resolve

#: Laws and sizes the bed path must reproduce: the paper's (metered, as beds are by default), each law
#: that keeps a history (the spring; the EPSD rolling, here under Hertz), the asymmetric constant-torque
#: rolling, unequal sizes (per-particle and per-pair constants, Hertz-Mindlin from E and nu), and
#: frictionless clamped particles that do not rotate in an unmetered shell.  Each case compiles both
#: paths for its laws, so the laws share cases where the scene allows it.
CASES = {
    "paper": {},
    "spring, hertz + epsd": {"contact.tangential": "spring", "contact.normal": "hertz",
                             "contact.rolling_friction": 0.1},
    "constant_torque": {"contact.rolling_friction": 0.1, "contact.rolling_model": "constant_torque"},
    "hertz-mindlin, polydisperse": {"contact.tangential": "spring", "contact.normal": "hertz",
                                    "contact.youngs_modulus": 1.0e7, "contact.poisson_ratio": 0.3,
                                    "particles.size_distribution": {"kind": "uniform", "spread": 0.2}},
    "frictionless, non-rotating, clamped, unmetered": {
        "contact.friction": 0.0, "contact.wall_friction": 0.0, "particles.rotating": False,
        "contact.clamp_normal_force": True, "outcome.power": False},
}


def _bed(**changes):
    """A bed of about 200 rotating particles (D/d 28, fill 0.3) whose list is rebuilt tens of times
    in 0.1 s (drum at 10 rad/s)."""
    base = Scene(drum=Drum(diameter=0.28, omega=10.0), particles=Particles(fill=0.3, diameter=0.01, rotating=True),
                 contact=Contact(friction=0.5, wall_friction=0.5),
                 time=Time(end=0.1, sample_interval=0.01, settle_time=0.05))
    return resolve(scene_with(base, changes))


def _run(scene, start, path, threads=1):
    pos, vel, spin, contacts = (a.copy() for a in start)
    params, iparams = engine.kernel_parameters(scene)
    samples, summary = engine.sampled_run(pos, vel, spin, params, iparams, engine.contact_laws(scene),
                                          engine.particle_sizes(scene), contacts, threads, path)
    return samples, summary, contacts


def _assert_same_bits(a, b):
    (sa, suma, ca), (sb, sumb, cb) = a, b
    for name, x, y in zip(k.Chunk._fields, sa, sb, strict=True):
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), name
    # a metered shell's sums (beds are metered by default) add the same terms in the slots' order, not
    # the particles' nor the many-particle list's: equal but for rounding, which nothing feeds back
    meter = [k.S_METER_TIME, k.S_SHELL_WORK, k.S_SHELL_TORQUE, k.S_WALL_DISSIPATION, k.S_PAIR_DISSIPATION,
             k.S_GRAVITY_MOMENT]
    dynamics = np.setdiff1d(np.arange(k.N_SUMMARY), meter)
    assert suma[dynamics].tobytes() == sumb[dynamics].tobytes()
    np.testing.assert_allclose(sumb[meter], suma[meter], rtol=1e-12, atol=0)
    for x, y in ((ca.wall, cb.wall), (ca.pairs, cb.pairs), (ca.pair, cb.pair)):
        assert x.shape == y.shape and x.tobytes() == y.tobytes()


@pytest.mark.parametrize("case", CASES)
def test_the_bed_path_gives_the_many_particle_path_to_the_bit(case):
    scene = _bed(**CASES[case])
    assert scene.count >= CELL_LIST_MIN_COUNT
    assert engine.step_path(scene.count, engine.contact_laws(scene).shell) == "bed"
    start = engine.start_with_contacts(scene)
    many, bed = _run(scene, start, "many"), _run(scene, start, "bed")
    _assert_same_bits(many, bed)
    samples, summary, contacts = bed
    assert summary[k.S_STATUS] == k.STATUS_OK
    assert np.abs(samples.pos[-1] - samples.pos[0]).max() > 0.5 * scene.radius  # the bed moved ...
    if engine.contact_laws(scene).tangential == k.SpringShear(k.ConstantStiffness(), k.SpringSlip()):
        assert contacts.pairs.shape[0] > 20  # ... with a history carried through it


def test_a_lifted_bed_takes_the_many_particle_path():
    """The bed path has the smooth shell's wall alone: lifters are ``advance_many``'s."""
    lifted = engine.contact_laws(_bed(**{"drum.lifters": {"count": 8, "height": 0.02, "width": 0.01}})).shell
    assert isinstance(lifted.geometry, k.LiftedShell)
    assert engine.step_path(CELL_LIST_MIN_COUNT, lifted) == "many"
    assert engine.run_threads(5000, 2, lifted) == 1
    assert engine.step_path(CELL_LIST_MIN_COUNT, engine.contact_laws(_bed()).shell) == "bed"


def test_a_bed_run_rebuilds_and_re_sorts_its_list():
    scene = _bed(**CASES["spring, hertz + epsd"])
    pos, vel, spin, contacts = engine.start_with_contacts(scene)
    params, iparams = engine.kernel_parameters(scene)
    work, summary = engine.run_kernel(pos, vel, spin, params, iparams, engine.contact_laws(scene),
                                      contacts=contacts, path="bed")
    bed = work.bed
    assert bed.state[k.BS_REBUILDS] > 10
    assert sorted(bed.order) == list(range(scene.count)) and np.array_equal(bed.slot[bed.order], np.arange(scene.count))
    assert not np.array_equal(bed.order, np.arange(scene.count))  # the slots are not the particles' order
    # the slots are in cell order at the last rebuild: the cells of the reference positions ascend
    side = k.cell_grid_size(params[k.P_DRUM_RADIUS], k.neighbour_reach(params[k.P_RADIUS_MAX]))
    cell = np.floor((bed.reference + params[k.P_DRUM_RADIUS]) * side / (2 * params[k.P_DRUM_RADIUS])).astype(int)
    cells = cell[:, 1] * side + cell[:, 0]
    assert np.all(np.diff(cells) >= 0)


def _rebuilt(pos, history_by_pair, laws, radius=0.005, drum_radius=0.1):
    """A bed layout of particles at ``pos`` whose list carries ``history_by_pair`` ({(i, j): row}),
    rebuilt (``kernels.bed_rebuild``) from a list of those pairs in a scrambled order."""
    n = pos.shape[0]
    scene = resolve(scene_with(Scene(), {"particles.count": n, "drum.diameter": 2 * drum_radius,
                                         "particles.diameter": 2 * radius, "contact.tangential": "spring"}))
    params, iparams = engine.kernel_parameters(scene)
    work = engine.contact_workspace(pos, params, iparams, bed=True)
    bed = work.bed
    bed.body[:, k.B_X], bed.body[:, k.B_Y] = pos[:, 0], pos[:, 1]
    pairs = list(history_by_pair)
    order = np.random.default_rng(3).permutation(len(pairs))
    for row, q in enumerate(order):
        work.pairs[row] = pairs[q]
        work.history.pair[row] = history_by_pair[pairs[q]]
    found = k.bed_rebuild(bed, work.pairs, len(pairs), work.history, params, laws)
    return work, found


def test_the_history_follows_each_pair_across_a_re_sort():
    """Pairs keep their history by (i, j) when the slots are re-sorted and the rows rebuilt in
    another order; a pair new to the list starts from zero, and so do the rows beyond it."""
    rng = np.random.default_rng(7)
    radius = 0.005
    n = 60
    pos = np.column_stack([np.arange(n) * 1.8 * radius - 0.05, np.zeros(n)])  # a row: j = i + 1 in reach
    pos = pos[rng.permutation(n)]  # particle i anywhere in the row: the cell order is not the particles'
    laws = k.ContactLaws(k.LinearNormal(), k.SpringShear(k.ConstantStiffness(), k.SpringSlip()), k.NoRolling(),
                         k.AbsoluteLoad())
    touching = {}
    for i in range(n):
        for j in range(i + 1, n):
            if math.dist(pos[i], pos[j]) < 2.5 * radius:
                touching[(i, j)] = rng.normal(size=k.N_HISTORY)
    carried = dict(list(touching.items())[::2])  # the others are new to the list
    carried[(n - 1, n - 2)[::-1]] = carried.get((n - 2, n - 1), rng.normal(size=k.N_HISTORY))
    far = (0, n - 1) if math.dist(pos[0], pos[n - 1]) > 2.5 * radius else None
    if far is not None:
        carried[far] = rng.normal(size=k.N_HISTORY)  # no longer listed: its history is dropped
    work, found = _rebuilt(pos, carried, laws)
    assert found == len(touching)
    rows = {tuple(work.pairs[r]): r for r in range(found)}
    assert set(rows) == set(touching)
    for pair, r in rows.items():
        expected = carried.get(pair, np.zeros(k.N_HISTORY))
        assert work.history.pair[r].tobytes() == np.asarray(expected, dtype=float).tobytes(), pair
    assert not work.history.pair[found:len(carried) + 1].any()
    bed = work.bed
    for r in range(found):  # each row is (i, j), i < j as particles, and its slots hold them
        i, j = work.pairs[r]
        assert i < j and bed.order[bed.rows[r, 0]] == i and bed.order[bed.rows[r, 1]] == j


def _threads_case(monkeypatch, case):
    monkeypatch.setattr(engine, "THREADS_MIN_COUNT", 0)
    scene = _bed(**CASES[case])
    return scene, engine.start_with_contacts(scene)


@pytest.mark.slow  # the threaded kernel's cold compile takes a minute
@pytest.mark.parametrize("case", ["spring, hertz + epsd"])  # the paper's laws: the next test
def test_threads_give_the_one_thread_bits(monkeypatch, case):
    scene, start = _threads_case(monkeypatch, case)
    assert engine.run_threads(scene.count, 2) == min(2, numba.config.NUMBA_NUM_THREADS)
    one = _run(scene, start, "bed", threads=1)
    two = _run(scene, start, "bed", threads=2)
    _assert_same_bits(one, two)
    _assert_same_bits(one, _run(scene, start, "many"))


@pytest.mark.slow  # the threaded kernel's cold compile takes a minute
def test_more_chunks_than_threads_give_the_same_bits():
    """The passes split into as many chunks as the layout has (one per thread): three chunks on
    two threads, or on one, sum the same."""
    scene = _bed()
    pos, vel, spin = engine.start_state(scene)
    params, iparams = engine.kernel_parameters(scene)
    laws = engine.contact_laws(scene)
    results = []
    for kernel, chunks, threads in ((k.advance_bed, 1, 1), (k.advance_bed_threads, 3, 2),
                                    (k.advance_bed_threads, 3, 1)):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        p, v, w = pos.copy(), vel.copy(), spin.copy()
        work = engine.contact_workspace(p, params, iparams, bed=True, threads=chunks)
        n_pairs, _ = k.start_many(p, v, w, params, iparams, False, laws, k.MONODISPERSE, work)
        out = kernel(p, v, w, work.force, work.torque, work.wall_normal, work.contacts, work.pairs, n_pairs, params,
                     True, False, 0, 2000, *k.flat_laws(laws), work.history, k.MONODISPERSE, work.bed)
        results.append((p.tobytes(), v.tobytes(), w.tobytes(), work.force.tobytes(), out))
    assert results[0] == results[1] == results[2]


def test_run_threads_uses_threads_for_big_beds_only(monkeypatch):
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    big = engine.THREADS_MIN_COUNT
    assert engine.run_threads(big, 2) == 2
    assert engine.run_threads(big, 8) == 2  # at most numba's threads: the cores
    assert engine.run_threads(big - 1, 2) == 1
    assert engine.run_threads(big, 1) == 1
    assert engine.run_threads(20, 2) == engine.run_threads(1, 2) == 1  # not a bed


def _numba_threads_of_a_run(real_run_scene):
    def wrapper(*args, **kwargs):
        result = real_run_scene(*args, **kwargs)
        result.extra["numba_threads"] = numba.get_num_threads()
        return result
    return wrapper


def test_forked_sweep_workers_run_on_one_thread(monkeypatch):
    """The parent may run on two of numba's threads (a single run before, a notebook); its forked
    workers, which inherit that setting, run on one (``executor.pin_threads``)."""
    if not executor.fork_available() or numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs fork and two cores")
    monkeypatch.setattr(executor, "run_scene", _numba_threads_of_a_run(executor.run_scene))
    scene = resolve(scene_with(Scene(), {"particles.count": 2, "time.end": 0.05}))
    numba.set_num_threads(2)
    pool = executor.open_executor(2, pool="fork")
    try:
        pool.start([scene])
        batches = list(pool.results([[scene], [scene], [scene]], None))
    finally:
        pool.close()
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    threads = [r.extra["numba_threads"] for batch in batches for r in batch]
    assert threads == [1, 1, 1]


def test_a_task_runs_on_the_threads_it_is_given(monkeypatch):
    monkeypatch.setattr(executor, "run_scene", _numba_threads_of_a_run(executor.run_scene))
    scene = resolve(scene_with(Scene(), {"particles.count": 2, "time.end": 0.05}))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    (result,) = executor.run_task([scene], None)
    assert result.extra["numba_threads"] == 1  # a worker's task: one thread
