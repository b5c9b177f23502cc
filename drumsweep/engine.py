"""One run: resolved scene -> start state -> kernel -> outcome.  No file I/O here.

``run_scene(resolved)`` is what sweeps and the CLI call; it returns a ``RunResult``.
``start_state`` builds the particles' positions and velocities at t = 0 (one particle on
the wall at the configured angle; N particles placed from the seed and settled with the
drum at rest), ``kernel_parameters`` packs the scene into the kernel's two small arrays.

The Python layer picks the compiled code: the time loop of the step path (``KERNELS``, one
particle or N), specialised by the laws' and sizes' types (``contact_laws``,
``particle_sizes``).  Numba compiles a kernel at its first call; ``drumsweep.compilation``
compiles the paths a sweep needs before its runs, so that ``wall_time_s`` (the kernel's own
time) never includes compiling there.
"""
from __future__ import annotations

import math
import os
import time as _time
from collections.abc import Callable

import numba
import numpy as np

from . import kernels as k
from .bed import is_bed
from .mill import meter_from_step
from .outcome import CO_ROTATION_RATE, FinalWindow, OutcomeRecorder
from .result import RunResult, Trajectory
from .scene import CELL_LIST_MIN_COUNT, ResolvedScene, hexagonal_sites

#: A speed above this multiple of the largest physical speed means the run blew up.
SPEED_LIMIT_FACTOR = 20.0
#: Settling ends early once every particle moves slower than this [m/s].
SETTLED_SPEED = 1.0e-3
#: ... under the tangential spring law, which can hold a pile at rest: it settles until the pile
#: is at rest (or time.settle_time ends), so that the run starts with its forces in balance.
SETTLED_SPEED_HELD = 1.0e-9


class KernelScene:
    """A resolved scene as the kernels read it: the value of every parameter slot, by the name
    ``PARAMETER_SLOTS`` gives (a field or property of the scene, or one of the derived values
    below).  ``n_steps`` overrides time.end (never extended); ``stop_on`` the early stops
    (None: the scene's); ``drum_at_rest`` replaces the drum's profile by Omega = 0 (settling).
    """

    def __init__(self, scene: ResolvedScene, n_steps: int | None = None, stop_on: int | None = None,
                 drum_at_rest: bool = False):
        self.scene = scene
        self.n_steps = scene.n_steps if n_steps is None else n_steps
        self.n_steps_cap = scene.n_steps_cap if n_steps is None else n_steps  # an explicit count is never extended
        if stop_on is None:
            # a bed runs at least to time.end: its measures are taken over the second half of it
            early = scene.early_stop and not is_bed(scene)
            stop_on = (k.STOP_CENTRIFUGAL | k.STOP_PERIODIC | k.STOP_NOT_FORMED) if early else 0
        self.stop_on = stop_on
        self.drum_at_rest = drum_at_rest
        self.observe_state = not drum_at_rest  # settling: nothing reads the state

    @property
    def co_rotation_rate(self) -> float:
        return CO_ROTATION_RATE

    def __getattr__(self, name: str):  # the scene's own fields and properties
        return getattr(self.scene, name)

    @property
    def hertz(self) -> bool:
        return self.scene.normal_law == "hertz"

    @property
    def normal_stiffness(self) -> float:
        """k_n, or k_h under the Hertz law (which reads its constants from the same slots), of a wall contact."""
        return self.scene.hertz_stiffness if self.hertz else self.scene.stiffness

    @property
    def normal_stiffness_pair(self) -> float:
        """k_n, or k_h under the Hertz law, of a pair contact (from E and nu, not the wall's)."""
        return self.scene.hertz_stiffness_pair if self.hertz else self.scene.stiffness

    @property
    def shear_damping_wall(self) -> float:
        """gamma_s of a wall contact, or Mindlin's dashpot over the Hertz one (``shear_coefficients``)."""
        return self.scene.mindlin_damping_scale if self.scene.mindlin else self.scene.tangential_damping

    @property
    def shear_damping_pair(self) -> float:
        """gamma_s of a pair contact (the spring law's own; the viscous law has one for both), or Mindlin's ratio."""
        if self.scene.mindlin:
            return self.scene.mindlin_damping_scale
        spring = self.scene.tangential_law == "spring"
        return self.scene.tangential_damping_pair if spring else self.scene.tangential_damping

    @property
    def shear_stiffness(self) -> float:
        """k_t of the spring law, or Mindlin's k_t / (k_h sqrt h)."""
        return self.scene.mindlin_ratio if self.scene.mindlin else self.scene.tangential_stiffness

    @property
    def normal_damping_wall(self) -> float:
        return self.scene.hertz_damping_wall if self.hertz else self.scene.damping_wall

    @property
    def normal_damping_pair(self) -> float:
        return self.scene.hertz_damping_pair if self.hertz else self.scene.damping_pair

    @property
    def inverse_mass(self) -> float:
        return 1.0 / self.scene.mass

    @property
    def inverse_inertia(self) -> float:
        return 1.0 / self.scene.inertia if self.scene.rotating else 0.0

    @property
    def speed_limit(self) -> float:
        """``SPEED_LIMIT_FACTOR`` times the largest physical speed: the wall's plus a fall across the drum."""
        scene = self.scene
        omega = 0.0 if self.drum_at_rest else scene.omega
        physical = (max(abs(omega), abs(scene.omega_start)) * scene.drum_radius
                    + math.sqrt(2.0 * scene.gravity * scene.drum_diameter) + 0.1)
        return SPEED_LIMIT_FACTOR * physical

    @property
    def settled_speed(self) -> float:
        return SETTLED_SPEED_HELD if self.scene.tangential_law == "spring" else SETTLED_SPEED

    def _profile(self, name: str) -> float:
        return 0.0 if self.drum_at_rest else getattr(self.scene, name)

    @property
    def drum_omega(self) -> float:
        return self._profile("omega")

    @property
    def drum_omega_start(self) -> float:
        return self._profile("omega_start")

    @property
    def drum_omega_end(self) -> float:
        return self._profile("omega_end")

    @property
    def drum_spin_up_time(self) -> float:
        return self._profile("spin_up_time")

    @property
    def drum_ramp_end(self) -> float:
        return self._profile("ramp_end")

    @property
    def drum_hold_time(self) -> float:
        return self._profile("hold_time")

    @property
    def meter_from_step(self) -> int:
        """The step at which a metered shell's observation window opens: the first sample at or after
        ``observation_start`` (-1: not metered, settling, or the window would open after time.end)."""
        return -1 if self.drum_at_rest else meter_from_step(self.scene, self.n_steps)

    @property
    def window_angle(self) -> float:
        return 2.0 * math.pi * self.scene.window_revolutions

    @property
    def hold_angle(self) -> float:
        return 2.0 * math.pi * self.scene.hold_revolutions


#: What fills each slot of the kernels' parameter arrays: (slot, ``KernelScene`` attribute).
#: The one place that says what a slot holds; docs/architecture.md lists it (``slot_table``).
PARAMETER_SLOTS: tuple[tuple[str, str], ...] = (
    ("P_STIFFNESS", "normal_stiffness"),
    ("P_DAMPING_WALL", "normal_damping_wall"),
    ("P_DAMPING_PAIR", "normal_damping_pair"),
    ("P_TANGENTIAL_DAMPING", "shear_damping_wall"),
    ("P_WALL_FRICTION", "wall_friction"),
    ("P_FRICTION", "friction"),
    ("P_DRUM_RADIUS", "drum_radius"),
    ("P_OMEGA", "drum_omega"),
    ("P_SPIN_UP_TIME", "drum_spin_up_time"),
    ("P_GRAVITY", "gravity"),
    ("P_RADIUS_MAX", "radius_max"),
    ("P_INV_MASS", "inverse_mass"),
    ("P_INV_INERTIA", "inverse_inertia"),
    ("P_DT", "dt"),
    ("P_GAP_TOLERANCE", "wall_gap_tolerance"),
    ("P_FREE_FLIGHT_GAP", "free_flight_gap"),
    ("P_MIN_ORBIT_RATE", "min_orbit_rate"),
    ("P_PERIODIC_TOLERANCE", "periodic_tolerance"),
    ("P_RADIUS_MIN", "radius_min"),
    ("P_SPEED_LIMIT", "speed_limit"),
    ("P_SETTLED_SPEED", "settled_speed"),
    ("P_OMEGA_START", "drum_omega_start"),
    ("P_OMEGA_END", "drum_omega_end"),
    ("P_RAMP_END", "drum_ramp_end"),
    ("P_WINDOW_ANGLE", "window_angle"),
    ("P_HOLD_ANGLE", "hold_angle"),
    ("P_DRIFT_TOLERANCE", "drift_tolerance"),
    ("P_TANGENTIAL_STIFFNESS", "shear_stiffness"),
    ("P_WALL_FRICTION_STATIC", "wall_friction_static"),
    ("P_FRICTION_STATIC", "friction_static"),
    ("P_ROLLING_FRICTION", "rolling_friction"),
    ("P_ROLLING_STIFFNESS_WALL", "rolling_stiffness_wall"),
    ("P_ROLLING_STIFFNESS_PAIR", "rolling_stiffness_pair"),
    ("P_ROLLING_DAMPING_WALL", "rolling_damping_wall"),
    ("P_ROLLING_DAMPING_PAIR", "rolling_damping_pair"),
    ("P_WALL_SPEED_RADIUS", "wall_speed_radius"),
    ("P_HOLD_TIME", "drum_hold_time"),
    ("P_CO_ROTATION_RATE", "co_rotation_rate"),
    ("P_TANGENTIAL_DAMPING_PAIR", "shear_damping_pair"),
    ("P_STIFFNESS_PAIR", "normal_stiffness_pair"),
    ("P_HERTZ_MODULUS", "hertz_modulus"),
    ("P_LIFTER_COUNT", "lifter_count"),
    ("P_LIFTER_HEIGHT", "lifter_height"),
    ("P_LIFTER_WIDTH", "lifter_width"),
    ("P_LIFTER_FACE_ANGLE", "lifter_face_angle"),
    ("I_STEPS", "n_steps"),
    ("I_STEPS_PER_SAMPLE", "steps_per_sample"),
    ("I_STEPS_CAP", "n_steps_cap"),
    ("I_PERIODIC_CYCLES", "periodic_cycles"),
    ("I_STOP_ON", "stop_on"),
    ("I_ROTATING", "rotating"),
    ("I_CLAMP", "clamp_normal_force"),
    ("I_CELL_LIST", "cell_list"),
    ("I_OBSERVE_STATE", "observe_state"),
    ("I_METER_FROM", "meter_from_step"),
)


def kernel_parameters(scene: ResolvedScene, n_steps: int | None = None, stop_on: int | None = None,
                      drum_at_rest: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The float and integer parameter arrays of ``kernels.integrate``, filled from
    ``PARAMETER_SLOTS`` (the arguments: ``KernelScene``)."""
    view = KernelScene(scene, n_steps, stop_on, drum_at_rest)
    params = np.zeros(k.N_FLOAT_PARAMS)
    iparams = np.zeros(k.N_INT_PARAMS, dtype=np.int64)
    for slot, attribute in PARAMETER_SLOTS:
        target = params if slot.startswith("P_") else iparams
        target[getattr(k, slot)] = getattr(view, attribute)
    return params, iparams


def slot_table() -> str:
    """``PARAMETER_SLOTS`` as a Markdown table: slot, index, what fills it (docs/architecture.md)."""
    lines = ["| kernel slot | index | filled from (`engine.KernelScene`) |", "|---|---|---|"]
    for slot, attribute in PARAMETER_SLOTS:
        array = "params" if slot.startswith("P_") else "iparams"
        lines.append(f"| `{slot}` | `{array}[{getattr(k, slot)}]` | `{attribute}` |")
    return "\n".join(lines) + "\n"


def contact_laws(scene: ResolvedScene) -> k.ContactLaws:
    """The kernel's law types of the scene (they pick the compiled kernel; ``kernels.PAPER_LAWS``
    for the paper's)."""
    normal = k.LinearNormal()
    if scene.normal_law == "hertz":
        normal = k.HertzMaterialNormal() if scene.youngs_modulus > 0.0 else k.HertzNormal()
    tangential = k.ViscousShear()
    if scene.tangential_law == "spring":
        tangential = k.SpringShear(k.MindlinStiffness() if scene.mindlin else k.ConstantStiffness(),
                                   k.SpringAndDashpotSlip() if scene.slip_rule == "spring_and_dashpot"
                                   else k.SpringSlip())
    rolling = k.NoRolling()
    if scene.rolling_friction > 0.0:
        rolling = k.EpsdRolling() if scene.rolling_model == "epsd" else k.ConstantTorqueRolling()
    load = k.CompressiveLoad() if scene.friction_cap == "compressive" else k.AbsoluteLoad()
    return k.ContactLaws(normal, tangential, rolling, load, shell(scene))


def shell(scene: ResolvedScene) -> k.Shell:
    """The kernel's shell of the scene: smooth or lifted, metered or not (``kernels.SMOOTH_SHELL`` for the paper's)."""
    return k.Shell(k.LiftedShell() if scene.lifted else k.SmoothShell(),
                   k.Metered() if scene.metered else k.Unmetered())


def law_names(laws: k.ContactLaws) -> tuple[str, ...]:
    """The laws' types by name, those with options with their options' (``SpringShear(MindlinStiffness,
    SpringSlip)``): one name per compiled law."""
    names = []
    for law in laws:
        options = ", ".join(type(option).__name__ for option in law)
        names.append(f"{type(law).__name__}({options})" if options else type(law).__name__)
    return tuple(names)


def particle_sizes(scene: ResolvedScene) -> k.Monodisperse | k.Polydisperse:
    """The kernel's sizes of the scene: ``kernels.MONODISPERSE``, or the per-particle arrays of a
    size distribution (for the scene's dt).

    The parameters' dashpots are those of the reference particle (``scene.mass``); a contact's
    is scaled by sqrt(m_eff / m_eff,ref), so that every contact has the scene's restitution.
    """
    if scene.size_distribution is None:
        return k.MONODISPERSE
    dt = scene.dt
    masses = np.array(scene.particle_masses)
    inverse_inertia = 1.0 / scene.particle_inertias if scene.rotating else np.zeros(scene.count)
    ratio = masses / scene.mass
    return k.Polydisperse(np.array(scene.particle_radii), 0.5 * dt / masses, 0.5 * dt * inverse_inertia,
                          masses * scene.gravity, ratio, np.sqrt(ratio))


def contact_workspace(pos: np.ndarray, params: np.ndarray, iparams: np.ndarray,
                      sizes: k.Monodisperse | k.Polydisperse = k.MONODISPERSE, pairs: bool = True,
                      ring_capacity: int = 1, chunk_samples: int = 1, bed: bool = False,
                      threads: int = 1) -> k.Workspace:
    """The zeroed ``kernels.Workspace`` of a time loop over the particles at ``pos`` (N, 2).

    With ``pairs`` the neighbour list has ``kernels.pair_capacity`` rows (for the largest to
    the smallest radius, ``kernels.P_RADIUS_MAX`` / ``kernels.P_RADIUS_MIN``) and, if the
    scene uses the cell list (``kernels.I_CELL_LIST``), a cell grid over the drum of cells at
    least the list's reach wide; without, no rows (one particle: ``integrate_one``).  A lifted shell
    (``kernels.P_LIFTER_COUNT``) gives each particle a second row of wall history, its lifter contact's.
    The ``kernels.Ring`` has ``ring_capacity`` cycling rows, the ``kernels.Chunk`` ``chunk_samples`` rows.
    With ``bed`` (the bed path, ``integrate_bed``) its ``kernels.Bed`` layout has a row per row of
    the list and ``threads`` chunks (``bed_layout``); else it is empty.
    """
    n = pos.shape[0]
    radius = params[k.P_RADIUS_MAX]
    rows = k.pair_capacity.py_func(n, radius / params[k.P_RADIUS_MIN]) if pairs else 0
    cells = 1
    if pairs and (iparams[k.I_CELL_LIST] or bed):
        side = k.cell_grid_size.py_func(params[k.P_DRUM_RADIUS], k.neighbour_reach.py_func(radius))
        cells = side * side + 1 + 2 * n
    lifted = params[k.P_LIFTER_COUNT] >= 1 and params[k.P_LIFTER_HEIGHT] > 0
    history = k.ContactHistory(np.zeros(((2 if lifted else 1) * n, k.N_HISTORY)), np.zeros((rows, k.N_HISTORY)),
                               np.zeros((rows, 2), dtype=np.int64), np.zeros((rows, k.N_HISTORY)),
                               np.zeros(k.N_SHELL))
    radii = sizes.radius if isinstance(sizes, k.Polydisperse) else np.full(n, radius)
    return k.Workspace(
        force=np.zeros((n, 2)), torque=np.zeros(n), wall_normal=np.zeros(n), contacts=np.zeros(n, dtype=np.int32),
        pairs=np.zeros((rows, 2), dtype=np.int64), reference=pos.copy(), grid=np.zeros(cells, dtype=np.int64),
        history=history, radii=radii, phi_wrapped=np.zeros(n), phi_unwrapped=np.zeros(n),
        last_off_wall=np.full(n, -1, dtype=np.int64), track=np.full(k.N_TRACK, -1, dtype=np.int64),
        ftrack=np.zeros(k.N_FTRACK),
        detector=k.periodic_detector.py_func(int(iparams[k.I_PERIODIC_CYCLES])),
        loop=np.zeros(k.N_LOOP, dtype=np.int64), overlap=np.zeros(1), ring=ring_arrays(ring_capacity, n),
        chunk=chunk_arrays(chunk_samples, n),
        bed=bed_layout(n, rows, cells, threads) if bed else bed_layout(0, 0, 0, 1))


def bed_layout(n: int, rows: int, cells: int, chunks: int = 1) -> k.Bed:
    """A ``kernels.Bed`` for N = ``n`` particles, a list of ``rows`` rows, the cell list's workspace of
    ``cells`` entries and ``chunks`` chunks per pass (one per thread); zeroed, the slots in the
    particles' order.  The rows' arrays are ``np.zeros``: the pages a run never reaches cost no memory."""
    return k.Bed(
        order=np.arange(n, dtype=np.int64), slot=np.arange(n, dtype=np.int64), body=np.zeros((n, k.N_BODY)),
        reference=np.zeros((n, 2)), wall_normal=np.zeros(n), contacts=np.zeros(n, dtype=np.int32),
        out_start=np.zeros(n + 1, dtype=np.int64), entry_start=np.zeros(n + 1, dtype=np.int64),
        entries=np.zeros(2 * rows, dtype=np.int64), rows=np.zeros((rows, 2), dtype=np.int64),
        row_in=np.zeros((chunks, k.N_ROW_IN * k.ROW_BLOCK)), row_out=np.zeros((k.N_ROW_OUT, rows)),
        scratch_body=np.zeros((n, k.N_BODY)),
        cells=np.zeros(cells, dtype=np.int64), scratch=np.zeros(n + 1 + rows, dtype=np.int64),
        chunk_moved=np.zeros(chunks, dtype=np.int64), chunk_largest=np.zeros(chunks),
        chunk_meter=np.zeros((chunks, k.N_CHUNK_METER)),
        state=np.zeros(k.N_BED_STATE, dtype=np.int64))


def ring_arrays(capacity: int, n: int) -> k.Ring:
    """A ``kernels.Ring`` of ``capacity`` cycling rows (and the start's row) for N = ``n``.

    Uninitialised (the loop writes every row before it reads it): a large array's memory is
    then taken only as the run reaches it, and a short run pays nothing for the rows it never uses.
    """
    return k.Ring(np.empty((capacity + 1, n)), np.empty((capacity + 1, n)), np.empty(capacity + 1),
                  np.empty(capacity + 1))


def chunk_arrays(samples: int, n: int) -> k.Chunk:
    """A ``kernels.Chunk`` of ``samples`` rows for N = ``n``, uninitialised like ``ring_arrays``."""
    return k.Chunk(np.empty((samples, n, 2)), np.empty((samples, n, 2)), np.empty((samples, n)),
                   np.empty((samples, n)), np.empty((samples, n)), np.empty((samples, n), dtype=np.int32),
                   np.empty(samples), np.empty(samples, dtype=np.int64))


def grown_ring(ring: k.Ring, sample: int, oldest: int) -> k.Ring:
    """``ring`` moved into one of twice its capacity: samples ``oldest`` to ``sample`` - 1 (those
    a window still reads, and the newest) and the start keep their places' meaning."""
    capacity = ring.drum.shape[0] - 1
    bigger = 2 * capacity
    grown = ring_arrays(bigger, ring.phi.shape[1])
    for old, new in zip(ring, grown):
        new[bigger] = old[capacity]  # the start
        for sample_k in range(max(oldest, 1), sample):
            new[sample_k % bigger] = old[sample_k % capacity]
    return grown


def _oldest_needed(work: k.Workspace, sample: int) -> int:
    """The oldest sample the state's windows still read (``kernels.oldest_needed``)."""
    return k.oldest_needed.py_func(work.track, sample)


#: Bytes the samples of one chunk may take (``kernels.Chunk``): a run hands its samples over
#: to the outcome and the trajectory in chunks of about this size.
CHUNK_BYTES = 4_000_000
#: Bytes per particle and sample of a chunk (positions, velocities, spins, angles, wall
#: forces, contacts) and per sample (drum angle, step).
CHUNK_BYTES_PER_SAMPLE = (7 * 8 + 4, 16)
#: Most bytes the state's ring may grow to (its angles and spins over the windows' span): a
#: run whose windows span more fails with a reason that names the settings to change.
RING_MEMORY_LIMIT = 1.0e9


def chunk_samples(scene: ResolvedScene) -> int:
    """Rows of a run's chunk: ``CHUNK_BYTES`` worth, at most the run's samples to the cap."""
    per_particle, per_sample = CHUNK_BYTES_PER_SAMPLE
    fitting = CHUNK_BYTES // (per_particle * scene.count + per_sample)
    return int(max(1, min(fitting, math.ceil(scene.n_steps_cap / scene.steps_per_sample) + 1)))


def ring_capacity(scene: ResolvedScene) -> int:
    """A first capacity of the state's ring: the samples of the windows' span at the plateau's
    Omega (the ring grows if a slower drum needs more), at most the run's samples to the cap."""
    samples = math.ceil(scene.n_steps_cap / scene.steps_per_sample) + 1
    if scene.omega == 0:
        return samples
    span = 2.0 * math.pi * (scene.window_revolutions + scene.hold_revolutions) / abs(scene.omega)
    return int(max(2, min(samples, math.ceil(span / scene.sample_interval) + 2)))


def check_ring_memory(capacity: int, n: int) -> None:
    """Refuse a ring of the state's windows of ``capacity`` samples of ``n`` particles beyond
    ``RING_MEMORY_LIMIT`` (a ``RuntimeError`` naming the settings to change)."""
    if capacity * n * 16 > RING_MEMORY_LIMIT:
        raise RuntimeError(f"the centrifugal state's windows span {capacity} samples of {n} particles, more "
                           f"than {RING_MEMORY_LIMIT / 1e9:g} GB: lengthen time.sample_interval or shorten "
                           "outcome.window_revolutions / hold_revolutions")


def run_kernel(pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, params: np.ndarray, iparams: np.ndarray,
               laws: k.ContactLaws = k.PAPER_LAWS, sizes: k.Monodisperse | k.Polydisperse = k.MONODISPERSE,
               on_chunk: Callable[[k.Chunk, int], None] | None = None, ring_capacity: int = 2,
               chunk_samples: int = 1024, contacts: ContactState | None = None, threads: int = 1,
               path: str | None = None) -> tuple[k.Workspace, np.ndarray]:
    """Run the time loop of N particles to its end; returns its ``Workspace`` and summary.

    ``pos``, ``vel``, ``spin`` hold the start and are advanced in place.  The loop hands its
    samples over chunk by chunk: ``on_chunk(chunk, first)`` gets each ``kernels.Chunk`` (its
    arrays cut to the samples it holds, reused by the next call: copy what you keep) and the
    run's index of its first sample.  The state's ring grows when a window needs more samples
    (``RING_MEMORY_LIMIT``: a ``RuntimeError`` beyond).  ``contacts`` (a ``ContactState``): the
    contact history the run starts from, and then ends with.  ``threads``: numba's threads the run
    may use (``run_threads``: a bed's path only; the same bits with any number).  ``path``: the step
    path (``step_path``'s by default; tests compare the paths on one scene).
    """
    n = pos.shape[0]
    path = step_path(n, laws.shell) if path is None else path
    threads = run_threads(n, threads, laws.shell) if path == "bed" else 1
    kernel = KERNELS[path] if threads == 1 else k.integrate_bed_threads
    if threads > 1:
        use_threads(threads)
    observing = bool(iparams[k.I_OBSERVE_STATE])
    if observing:
        check_ring_memory(ring_capacity, n)
    work = contact_workspace(pos, params, iparams, sizes, pairs=path != "one",
                             ring_capacity=ring_capacity if observing else 1, chunk_samples=chunk_samples,
                             bed=path == "bed", threads=threads)
    if contacts is not None:
        contacts.load(work, pos, params)
    summary = np.zeros(k.N_SUMMARY)
    while True:
        returned = kernel(pos, vel, spin, params, iparams, work, summary, laws, sizes)
        count = int(work.loop[k.L_CHUNK_COUNT])
        if on_chunk is not None and count:
            on_chunk(k.Chunk(*(a[:count] for a in work.chunk)), int(work.loop[k.L_CHUNK_START]))
        if returned == k.RETURN_DONE:
            if contacts is not None:
                contacts.keep(work)
            return work, summary
        if returned == k.RETURN_RING_FULL:
            sample = int(work.loop[k.L_SAMPLE])
            capacity = work.ring.drum.shape[0] - 1
            check_ring_memory(2 * capacity, n)
            work = work._replace(ring=grown_ring(work.ring, sample, _oldest_needed(work, sample)))


def sampled_run(pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, params: np.ndarray, iparams: np.ndarray,
                laws: k.ContactLaws = k.PAPER_LAWS, sizes: k.Monodisperse | k.Polydisperse = k.MONODISPERSE,
                contacts: ContactState | None = None, threads: int = 1, path: str | None = None,
                ) -> tuple[k.Chunk, np.ndarray]:
    """``run_kernel`` keeping every sample: (a ``kernels.Chunk`` of all of them, the summary).
    For tests and benchmarks of short runs: its memory grows with the run."""
    chunks: list[k.Chunk] = []
    _, summary = run_kernel(pos, vel, spin, params, iparams, laws, sizes,
                            lambda chunk, first: chunks.append(k.Chunk(*(a.copy() for a in chunk))),
                            ring_capacity=2, chunk_samples=1024, contacts=contacts, threads=threads, path=path)
    return k.Chunk(*(np.concatenate(parts) for parts in zip(*chunks))), summary


def final_window(work: k.Workspace, summary: np.ndarray) -> FinalWindow:
    """The samples of the run's last window (from ``summary[S_WINDOW_START]``, or the start, to
    the last), in order, from the state's ring of a finished run."""
    first, last = max(int(summary[k.S_WINDOW_START]), 0), int(summary[k.S_SAMPLES]) - 1
    capacity = work.ring.drum.shape[0] - 1
    rows = [k.ring_index.py_func(sample, capacity) for sample in range(first, last + 1)]
    return FinalWindow(work.ring.phi[rows], work.ring.spin[rows], work.ring.drum[rows])


# --------------------------------------------------------------------------- start state
class ContactState:
    """The contacts' history between kernel runs (of laws that keep one; all zeros otherwise).

    ``wall`` (N, ``kernels.N_HISTORY``): each particle's wall contact; ``pairs`` (M, 2) int64 and
    ``pair`` (M, N_HISTORY): the touching pairs (i, j), i < j, sorted, and their histories.  Pairs
    are kept by (i, j), not by row: a run builds its own neighbour list, and ``load`` puts each
    pair's history into that list's row (``kernels.rebuild_keeping_history``).
    """

    def __init__(self, wall: np.ndarray, pairs: np.ndarray | None = None, pair: np.ndarray | None = None):
        self.wall = np.array(wall, dtype=np.float64)
        self.pairs = np.zeros((0, 2), dtype=np.int64) if pairs is None else np.array(pairs, dtype=np.int64)
        self.pair = np.zeros((0, k.N_HISTORY)) if pair is None else np.array(pair, dtype=np.float64)

    @classmethod
    def fresh(cls, count: int) -> ContactState:
        """No contact has any history (every contact starts from zero)."""
        return cls(np.zeros((count, k.N_HISTORY)))

    def copy(self) -> ContactState:
        return ContactState(self.wall, self.pairs, self.pair)

    def load(self, work: k.Workspace, pos: np.ndarray, params: np.ndarray) -> None:
        """Put this history into ``work`` (a fresh ``engine.contact_workspace`` of particles at ``pos``;
        a lifted shell's lifter rows start from zero if this history has none)."""
        rows = min(self.wall.shape[0], work.history.wall.shape[0])
        work.history.wall[:rows] = self.wall[:rows]
        rows = self.pairs.shape[0]
        if rows == 0 or work.pairs.shape[0] == 0:
            return
        # the pairs as the rows of a list, then the list the run's start builds: each pair's history
        # goes to its row there (the start's list_neighbours gives the same rows from the same positions)
        work.pairs[:rows] = self.pairs
        work.history.pair[:rows] = self.pair
        reach = k.neighbour_reach.py_func(params[k.P_RADIUS_MAX])
        k.rebuild_keeping_history(pos, reach, params[k.P_DRUM_RADIUS], work.pairs, rows, work.grid, work.history)

    def keep(self, work: k.Workspace) -> None:
        """Take the history ``work`` ends with: every row of its list with a history (the rows beyond
        its current pairs have none, ``kernels.rebuild_keeping_history``)."""
        self.wall = work.history.wall.copy()
        held = np.flatnonzero(np.any(work.history.pair != 0.0, axis=1))
        held = held[np.lexsort((work.pairs[held, 1], work.pairs[held, 0]))]  # by (i, j): the bed path's rows are not
        self.pairs = work.pairs[held].copy()
        self.pair = work.history.pair[held].copy()


def one_particle_contacts(scene: ResolvedScene, pos: np.ndarray) -> ContactState:
    """The wall contact's history of one particle at rest at ``pos`` that holds it there, if the laws
    can: the shear spring carries the tangential load m g sin(phi) (up to mu_w,static f_n), and a
    rotating particle's epsd rolling spring its torque r m g sin(phi) (up to mu_r r f_n); fresh
    otherwise (no spring, or a rotating particle without rolling resistance, which cannot rest)."""
    contacts = ContactState.fresh(1)
    x, y = pos[0]
    dist = math.hypot(x, y)
    overlap = dist + scene.radius - scene.drum_radius
    if scene.tangential_law != "spring" or overlap <= 0.0 or (scene.rotating and scene.rolling_friction == 0.0):
        return contacts
    normal = scene.mass * scene.gravity * -y / dist  # m g cos(phi), the static normal force
    tangential = scene.mass * scene.gravity * x / dist  # m g sin(phi) along t = (-n_y, n_x): F_s balancing gravity
    limit = scene.wall_friction_static * normal
    force = min(max(tangential, -limit), limit)
    stiffness = (scene.mindlin_ratio * scene.hertz_stiffness * math.sqrt(overlap) if scene.mindlin
                 else scene.tangential_stiffness)
    contacts.wall[0, k.H_SHEAR] = -force / stiffness  # at rest: F_s = -k_t xi
    if scene.rotating and scene.rolling_model == "epsd":  # at rest the rolling torque is M_k: r F_s + M_k = 0
        cap = scene.rolling_friction * scene.radius * normal
        contacts.wall[0, k.H_ROLLING] = min(max(-scene.radius * force, -cap), cap)
    return contacts


def static_overlap(scene: ResolvedScene, normal_load: float) -> float:
    """The overlap [m] at which a wall contact carries ``normal_load`` [N]: f / k_n, or (f / k_h)^(2/3)."""
    if scene.normal_law == "hertz":
        return (normal_load / scene.hertz_stiffness) ** (2.0 / 3.0)
    return normal_load / scene.stiffness


def one_particle_start(scene: ResolvedScene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One particle resting on the wall at the initial angle, at its static overlap."""
    angle = scene.initial_angle
    normal_load = scene.mass * max(scene.gravity * math.cos(angle), 0.0)
    overlap = static_overlap(scene, normal_load)
    distance = scene.centre_radius + overlap
    pos = np.array([[distance * math.sin(angle), -distance * math.cos(angle)]])
    rate = scene.initial_orbital_rate
    vel = np.array([[distance * rate * math.cos(angle), distance * rate * math.sin(angle)]])
    return pos, vel, np.zeros(1)


def place_particles(scene: ResolvedScene, rng: np.random.Generator) -> np.ndarray:
    """N non-overlapping centres in the lower part of the drum (raised until they fit), spaced
    for the largest particle, clear of the lifters."""
    n, radius = scene.count, scene.radius_max
    reach = scene.drum_radius - radius - 1e-3 * radius
    clearance = (2.0 * radius * 1.02) ** 2
    ceiling = 0.0
    while True:
        pos = np.empty((n, 2))
        placed = 0
        for _ in range(400 * n):
            r = reach * math.sqrt(rng.random())
            theta = 2.0 * math.pi * rng.random()
            x, y = r * math.cos(theta), r * math.sin(theta)
            if y > ceiling:
                continue
            if placed and np.min((pos[:placed, 0] - x) ** 2 + (pos[:placed, 1] - y) ** 2) < clearance:
                continue
            if scene.lifted and scene.lifters.clearance(x, y) < 1.02 * radius:
                continue
            pos[placed] = (x, y)
            placed += 1
            if placed == n:
                return pos
        if ceiling > reach:
            raise RuntimeError(f"could not place {n} particles without overlap")
        ceiling += radius


def lattice_particles(scene: ResolvedScene, rng: np.random.Generator) -> np.ndarray:
    """N centres on a hexagonal lattice in the bottom of the drum (a bed before settling): the N
    lowest of ``scene.hexagonal_sites``, spaced for the largest particle.

    The lattice fills the drum's cross-section up to fill ~0.9, so any fill up to 0.7 of equal
    particles is placed.  Each centre is then moved by up to 0.004 r along x and y, from the
    seed: still apart (the gap between neighbours is 0.02 r), and each seed settles into a bed
    of its own.
    """
    n, radius = scene.count, scene.radius_max
    sites = hexagonal_sites(scene.drum_radius, radius)
    if scene.lifted:  # the sites clear of the lifters (by more than the jitter below)
        shape = scene.lifters
        sites = [site for site in sites if shape.clearance(*site) > radius * 1.01]
    if len(sites) < n:
        raise RuntimeError(f"a hexagonal lattice holds {len(sites)} particles in this drum"
                           + (" between its lifters" if scene.lifted else "") + f", not {n}")
    pos = np.array(sites[:n])
    return pos + rng.uniform(-0.004 * radius, 0.004 * radius, size=pos.shape)


def settle(scene: ResolvedScene, pos: np.ndarray, contacts: ContactState | None = None, threads: int = 1,
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Let placed particles fall and come to rest with the drum at rest (settle_time at most);
    ``contacts`` (``ContactState``), if given, ends with the settled contacts' history.  ``threads``:
    as ``run_kernel``'s."""
    vel = np.zeros_like(pos)
    spin = np.zeros(pos.shape[0])
    n_steps = math.ceil(scene.settle_time / scene.dt - 1e-9)
    if n_steps == 0:
        return pos, vel, spin
    params, iparams = kernel_parameters(scene, n_steps=n_steps, stop_on=k.STOP_SETTLED, drum_at_rest=True)
    _, summary = run_kernel(pos, vel, spin, params, iparams, contact_laws(scene), particle_sizes(scene),
                            chunk_samples=chunk_samples(scene), contacts=contacts, threads=threads)
    if summary[k.S_STATUS] != k.STATUS_OK:
        raise RuntimeError(f"settling failed: {k.STATUS_NAMES[int(summary[k.S_STATUS])]}")
    vel[:] = 0.0  # the drum starts from rest, and so do the particles
    spin[:] = 0.0
    return pos, vel, spin


def start_state(scene: ResolvedScene, threads: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pos, vel, spin) at t = 0; ``start_with_contacts`` also gives the contacts' history there."""
    return start_with_contacts(scene, threads)[:3]


def start_with_contacts(scene: ResolvedScene, threads: int = 1,
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, ContactState]:
    """(pos, vel, spin, contacts) at t = 0: one particle at rest on the wall, its contact holding it
    (``one_particle_contacts``), or N particles settled (on ``threads``, ``run_kernel``), with the
    history their contacts settled into."""
    if scene.count == 1:
        pos, vel, spin = one_particle_start(scene)
        return pos, vel, spin, one_particle_contacts(scene, pos)
    rng = np.random.default_rng(scene.seed)
    placed = lattice_particles(scene, rng) if scene.fill is not None else place_particles(scene, rng)
    contacts = ContactState.fresh(scene.count)
    return (*settle(scene, placed, contacts, threads), contacts)


# --------------------------------------------------------------------------- one run
def beyond_stability_limit(scene: ResolvedScene) -> str:
    """Why ``scene.dt`` exceeds a stability limit of ``scene.limits`` ('' if it does not).

    ``scene.resolve`` never builds such a scene; one made by hand (``dataclasses.replace``)
    may, and its result would not be trustworthy even where it happens not to blow up.
    """
    for key in ("dt_stability_normal", "dt_stability_tangential", "dt_stability_rolling"):
        limit = scene.limits.get(key)
        if limit is not None and scene.dt > limit * (1 + 1e-9):
            return f"dt: {scene.dt:.3g} s exceeds the stability limit {key} = {limit:.3g} s"
    return ""


def simulate(scene: ResolvedScene, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray,
             keep_trajectory: bool = True, check_limits: bool = True, frames: FrameSink | None = None,
             stride: int = 1, contacts: ContactState | None = None, threads: int = 1) -> RunResult:
    """Run the kernel from a given start state.

    The run's samples go, chunk by chunk as it runs, to its outcome (``outcome.OutcomeRecorder``)
    and, every ``stride``-th sample, to the trajectory: to ``frames`` (a ``FrameSink``, e.g. a run
    file being written) if given, else, with ``keep_trajectory``, into the result's trajectory.
    A dt beyond the scene's stability limits gives a failed result without running, unless
    ``check_limits`` is false (the stability benchmark measures where runs really blow up).
    ``wall_time_s`` is the kernel's own time with the handing over of its samples.
    ``contacts``: the contacts' history at the start (``start_with_contacts``; None: none).
    ``threads``: numba's threads the run may use (``run_threads``); its outcome is the same with any.
    """
    if check_limits and (reason := beyond_stability_limit(scene)):
        return failed_result(scene, reason)
    pos, vel, spin = (np.array(a, dtype=np.float64, order="C", copy=True) for a in (pos, vel, spin))
    params, iparams = kernel_parameters(scene)
    recorder = OutcomeRecorder(scene)
    collected: list[Trajectory] = []
    sink = frames if frames is not None else (collected.append if keep_trajectory else None)

    def on_chunk(chunk: k.Chunk, first: int) -> None:
        recorder.add(chunk)
        if sink is not None:
            rows = np.nonzero((first + np.arange(chunk.step.size)) % stride == 0)[0]
            if rows.size:
                sink(trajectory_frames(chunk, rows, scene.dt))

    began = _time.perf_counter()
    start_contacts = None if contacts is None else contacts.copy()
    try:
        work, summary = run_kernel(pos, vel, spin, params, iparams, contact_laws(scene), particle_sizes(scene),
                                   on_chunk, ring_capacity(scene), chunk_samples(scene), start_contacts, threads)
    except RuntimeError as err:  # the state's ring would not fit
        return failed_result(scene, str(err))
    wall_time = _time.perf_counter() - began
    outcome = recorder.outcome(summary, final_window(work, summary), wall_time)
    trajectory = Trajectory.join(collected) if frames is None and keep_trajectory else None
    return RunResult(run_id=scene.run_id, scene=scene, outcome=outcome, trajectory=trajectory,
                     extra={"max_overlap_m": float(summary[k.S_MAX_OVERLAP]), **recorder.extra()})


#: Where a run's trajectory frames go as it runs: called with each chunk's frames.
FrameSink = Callable[[Trajectory], None]


def trajectory_frames(chunk: k.Chunk, rows: np.ndarray, dt: float) -> Trajectory:
    """The ``rows`` of a ``kernels.Chunk`` as trajectory frames (copies)."""
    phi = chunk.phi[rows]
    return Trajectory(time=chunk.step[rows] * dt, step=chunk.step[rows].copy(), position=chunk.pos[rows],
                      velocity=chunk.vel[rows], spin=chunk.spin[rows], phi=np.angle(np.exp(1j * phi)),
                      phi_unwrapped=phi, wall_contact=(chunk.contacts[rows] & 1).astype(bool),
                      wall_normal_force=chunk.wall_normal[rows], drum_angle=chunk.drum[rows])


def run_scene(scene: ResolvedScene, keep_trajectory: bool = True, check_limits: bool = True,
              frames: FrameSink | None = None, stride: int = 1, threads: int = 1) -> RunResult:
    """Build the start state and run one scene (see ``simulate`` for the arguments; ``threads`` for
    the settling too)."""
    if check_limits and (reason := beyond_stability_limit(scene)):
        return failed_result(scene, reason)
    try:
        pos, vel, spin, contacts = start_with_contacts(scene, threads)
    except RuntimeError as err:
        return failed_result(scene, str(err))
    return simulate(scene, pos, vel, spin, keep_trajectory=keep_trajectory, check_limits=check_limits, frames=frames,
                    stride=stride, contacts=contacts, threads=threads)


def failed_result(scene: ResolvedScene, reason: str) -> RunResult:
    from .result import OUTCOME_COLUMNS

    outcome = {key: float("nan") for key in OUTCOME_COLUMNS}
    outcome.update(status="failed", failure_reason=reason, centrifugal=False, state="failed", regime="",
                   free_flight=False, steps=0, simulated_time_s=0.0, wall_time_s=0.0, stopped_early=False,
                   stop_reason="failed", skipped_time_s=0.0, count=scene.count, froude=scene.froude,
                   form_of_motion="", state_co_rotating="failed", fraction_of_critical=scene.fraction_of_critical)
    return RunResult(run_id=scene.run_id, scene=scene, outcome=outcome)


# --------------------------------------------------------------------------- kernel choice
#: The time-loop kernel of each step path (``step_path``).
KERNELS = {"one": k.integrate_one, "many": k.integrate_many, "bed": k.integrate_bed}
#: A bed of fewer particles than this runs on one thread whatever it may use (``run_threads``): below
#: it the threads' start and join at each pass of a step cost more than they share
#: (``scripts/bench_scaling.py`` times both against N).
THREADS_MIN_COUNT = 2000


#: How long numba's OpenMP threads spin between two parallel passes before they sleep (libgomp's
#: GOMP_SPINCOUNT, about 1e5 spins per ms): a bed's step is two passes microseconds apart, and
#: threads that sleep between them and are woken for each cost more than the pass shares
#: (``scripts/bench_scaling.py`` times both); they spin about 0.1 s after a run, then sleep.
THREAD_SPIN_COUNT = "10000000"


def use_threads(threads: int) -> None:
    """Run numba's parallel kernels in this process on ``threads`` threads; set their spin before
    they start (``THREAD_SPIN_COUNT``, unless GOMP_SPINCOUNT is set: the user's wins)."""
    os.environ.setdefault("GOMP_SPINCOUNT", THREAD_SPIN_COUNT)
    numba.set_num_threads(threads)


def step_path(count: int, shell: k.Shell = k.SMOOTH_SHELL) -> str:
    """The step path of N particles: "one" (``kernels.integrate_one``, no pair search), "many"
    (``integrate_many``) or, from ``scene.CELL_LIST_MIN_COUNT`` particles on in a smooth shell (the
    paper's, metered or not; lifters are ``advance_many``'s), "bed" (``integrate_bed``: the particles
    in cell order, the same bits as "many")."""
    if count == 1:
        return "one"
    smooth = isinstance(shell.geometry, k.SmoothShell)
    return "bed" if count >= CELL_LIST_MIN_COUNT and smooth else "many"


def run_threads(count: int, threads: int, shell: k.Shell = k.SMOOTH_SHELL) -> int:
    """numba's threads a run of ``count`` particles uses when it may use ``threads``: one, unless it
    is a bed (``step_path``) of at least ``THREADS_MIN_COUNT`` particles; at most the threads numba
    has (``numba.config.NUMBA_NUM_THREADS``, the cores by default)."""
    if threads <= 1 or step_path(count, shell) != "bed" or count < THREADS_MIN_COUNT:
        return 1
    return max(1, min(threads, numba.config.NUMBA_NUM_THREADS))
