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
import time as _time

import numpy as np

from . import kernels as k
from .outcome import run_outcome
from .result import RunResult, Trajectory
from .scene import ResolvedScene, hexagonal_sites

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
            stop_on = (k.STOP_CENTRIFUGAL | k.STOP_PERIODIC) if scene.early_stop else 0
        self.stop_on = stop_on
        self.drum_at_rest = drum_at_rest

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
    ("P_TANGENTIAL_DAMPING_PAIR", "shear_damping_pair"),
    ("P_STIFFNESS_PAIR", "normal_stiffness_pair"),
    ("P_HERTZ_MODULUS", "hertz_modulus"),
    ("I_STEPS", "n_steps"),
    ("I_STEPS_PER_SAMPLE", "steps_per_sample"),
    ("I_STEPS_CAP", "n_steps_cap"),
    ("I_PERIODIC_CYCLES", "periodic_cycles"),
    ("I_STOP_ON", "stop_on"),
    ("I_ROTATING", "rotating"),
    ("I_CLAMP", "clamp_normal_force"),
    ("I_CELL_LIST", "cell_list"),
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
    return k.ContactLaws(normal, tangential, rolling, load)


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
                      sizes: k.Monodisperse | k.Polydisperse = k.MONODISPERSE, pairs: bool = True) -> k.Workspace:
    """The zeroed ``kernels.Workspace`` of a time loop over the particles at ``pos`` (N, 2).

    With ``pairs`` the neighbour list has ``kernels.pair_capacity`` rows (for the largest to
    the smallest radius, ``kernels.P_RADIUS_MAX`` / ``kernels.P_RADIUS_MIN``) and, if the
    scene uses the cell list (``kernels.I_CELL_LIST``), a cell grid over the drum of cells at
    least the list's reach wide; without, no rows (one particle: ``integrate_one``).
    """
    n = pos.shape[0]
    radius = params[k.P_RADIUS_MAX]
    rows = k.pair_capacity.py_func(n, radius / params[k.P_RADIUS_MIN]) if pairs else 0
    cells = 1
    if pairs and iparams[k.I_CELL_LIST]:
        side = k.cell_grid_size.py_func(params[k.P_DRUM_RADIUS], k.neighbour_reach.py_func(radius))
        cells = side * side + 1 + 2 * n
    history = k.ContactHistory(np.zeros((n, k.N_HISTORY)), np.zeros((rows, k.N_HISTORY)),
                               np.zeros((rows, 2), dtype=np.int64), np.zeros((rows, k.N_HISTORY)))
    radii = sizes.radius if isinstance(sizes, k.Polydisperse) else np.full(n, radius)
    return k.Workspace(np.zeros((n, 2)), np.zeros(n), np.zeros(n), np.zeros(n, dtype=np.int32),
                       np.zeros((rows, 2), dtype=np.int64), pos.copy(), np.zeros(cells, dtype=np.int64), history,
                       radii, np.zeros(n), np.full(n, -1, dtype=np.int64), np.full(k.N_TRACK, -1, dtype=np.int64),
                       k.periodic_detector.py_func(int(iparams[k.I_PERIODIC_CYCLES])))


def _run_kernel(pos, vel, spin, params, iparams, laws=k.PAPER_LAWS, sizes=k.MONODISPERSE, contacts=None):
    """Samples (pos, vel, spin, phi, wall f_n, contacts, drum angle, window rate) and the summary;
    ``contacts`` (a ``ContactState``): the history the run starts from, and then ends with."""
    n = pos.shape[0]
    path = step_path(n)
    kernel = KERNELS[path]
    work = contact_workspace(pos, params, iparams, sizes, pairs=path == "many")
    if contacts is not None:
        contacts.load(work, pos, params)
    n_samples = math.ceil(iparams[k.I_STEPS_CAP] / iparams[k.I_STEPS_PER_SAMPLE])
    s_pos = np.empty((n_samples + 1, n, 2))
    s_vel = np.empty((n_samples + 1, n, 2))
    s_spin = np.empty((n_samples + 1, n))
    s_phi = np.empty((n_samples + 1, n))
    s_wall = np.empty((n_samples + 1, n))
    s_contacts = np.empty((n_samples + 1, n), dtype=np.int32)
    s_drum = np.empty(n_samples + 1)
    s_rate = np.empty(n_samples + 1)
    summary = np.zeros(k.N_SUMMARY)
    kernel(pos, vel, spin, params, iparams, work, s_pos, s_vel, s_spin, s_phi, s_wall, s_contacts, s_drum, s_rate,
           summary, laws, sizes)
    if contacts is not None:
        contacts.keep(work)
    used = int(summary[k.S_SAMPLES])
    samples = tuple(a[:used] for a in (s_pos, s_vel, s_spin, s_phi, s_wall, s_contacts, s_drum, s_rate))
    return samples, summary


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
        """Put this history into ``work`` (a fresh ``engine.contact_workspace`` of particles at ``pos``)."""
        work.history.wall[:] = self.wall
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
    for the largest particle."""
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
    if len(sites) < n:
        raise RuntimeError(f"a hexagonal lattice holds {len(sites)} particles in this drum, not {n}")
    pos = np.array(sites[:n])
    return pos + rng.uniform(-0.004 * radius, 0.004 * radius, size=pos.shape)


def settle(scene: ResolvedScene, pos: np.ndarray, contacts: ContactState | None = None,
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Let placed particles fall and come to rest with the drum at rest (settle_time at most);
    ``contacts`` (``ContactState``), if given, ends with the settled contacts' history."""
    vel = np.zeros_like(pos)
    spin = np.zeros(pos.shape[0])
    n_steps = math.ceil(scene.settle_time / scene.dt - 1e-9)
    if n_steps == 0:
        return pos, vel, spin
    params, iparams = kernel_parameters(scene, n_steps=n_steps, stop_on=k.STOP_SETTLED, drum_at_rest=True)
    _, summary = _run_kernel(pos, vel, spin, params, iparams, contact_laws(scene), particle_sizes(scene), contacts)
    if summary[k.S_STATUS] != k.STATUS_OK:
        raise RuntimeError(f"settling failed: {k.STATUS_NAMES[int(summary[k.S_STATUS])]}")
    vel[:] = 0.0  # the drum starts from rest, and so do the particles
    spin[:] = 0.0
    return pos, vel, spin


def start_state(scene: ResolvedScene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pos, vel, spin) at t = 0; ``start_with_contacts`` also gives the contacts' history there."""
    return start_with_contacts(scene)[:3]


def start_with_contacts(scene: ResolvedScene) -> tuple[np.ndarray, np.ndarray, np.ndarray, ContactState]:
    """(pos, vel, spin, contacts) at t = 0: one particle at rest on the wall, its contact holding it
    (``one_particle_contacts``), or N particles settled, with the history their contacts settled into."""
    if scene.count == 1:
        pos, vel, spin = one_particle_start(scene)
        return pos, vel, spin, one_particle_contacts(scene, pos)
    rng = np.random.default_rng(scene.seed)
    placed = lattice_particles(scene, rng) if scene.fill is not None else place_particles(scene, rng)
    contacts = ContactState.fresh(scene.count)
    return (*settle(scene, placed, contacts), contacts)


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
             keep_trajectory: bool = True, check_limits: bool = True, contacts: ContactState | None = None,
             ) -> RunResult:
    """Run the kernel from a given start state; the result's trajectory holds every sample.

    A dt beyond the scene's stability limits gives a failed result without running, unless
    ``check_limits`` is false (the stability benchmark measures where runs really blow up).
    ``contacts``: the contacts' history at the start (``start_with_contacts``; None: none).
    """
    if check_limits and (reason := beyond_stability_limit(scene)):
        return failed_result(scene, reason)
    pos, vel, spin = (np.array(a, dtype=np.float64, order="C", copy=True) for a in (pos, vel, spin))
    params, iparams = kernel_parameters(scene)
    began = _time.perf_counter()
    samples, summary = _run_kernel(pos, vel, spin, params, iparams, contact_laws(scene), particle_sizes(scene),
                                   None if contacts is None else contacts.copy())
    wall_time = _time.perf_counter() - began
    s_pos, s_vel, s_spin, s_phi, s_wall, s_contacts, s_drum, s_rate = samples
    steps = np.arange(s_pos.shape[0], dtype=np.int64) * scene.steps_per_sample
    steps[-1] = min(steps[-1], int(summary[k.S_STEPS]))
    time = steps * scene.dt
    outcome = run_outcome(scene, summary, time, s_phi, s_spin, s_drum, wall_time, on_wall=(s_contacts & 1).astype(bool),
                          pos=s_pos, vel=s_vel, contacts=s_contacts)
    trajectory = None
    if keep_trajectory:
        wrapped = np.angle(np.exp(1j * s_phi))
        trajectory = Trajectory(
            time=time, step=steps, position=s_pos, velocity=s_vel, spin=s_spin, phi=wrapped,
            phi_unwrapped=s_phi, wall_contact=(s_contacts & 1).astype(bool), wall_normal_force=s_wall,
            drum_angle=s_drum,
        )
    return RunResult(run_id=scene.run_id, scene=scene, outcome=outcome, trajectory=trajectory,
                     extra={"max_overlap_m": float(summary[k.S_MAX_OVERLAP])})


def run_scene(scene: ResolvedScene, keep_trajectory: bool = True, check_limits: bool = True) -> RunResult:
    """Build the start state and run one scene (see ``simulate`` for ``check_limits``)."""
    if check_limits and (reason := beyond_stability_limit(scene)):
        return failed_result(scene, reason)
    try:
        pos, vel, spin, contacts = start_with_contacts(scene)
    except RuntimeError as err:
        return failed_result(scene, str(err))
    return simulate(scene, pos, vel, spin, keep_trajectory=keep_trajectory, check_limits=check_limits,
                    contacts=contacts)


def failed_result(scene: ResolvedScene, reason: str) -> RunResult:
    from .result import OUTCOME_COLUMNS

    outcome = {key: float("nan") for key in OUTCOME_COLUMNS}
    outcome.update(status="failed", failure_reason=reason, centrifugal=False, state="failed", regime="",
                   free_flight=False, steps=0, simulated_time_s=0.0, wall_time_s=0.0, stopped_early=False,
                   stop_reason="failed", skipped_time_s=0.0, count=scene.count, froude=scene.froude,
                   form_of_motion="")
    return RunResult(run_id=scene.run_id, scene=scene, outcome=outcome)


# --------------------------------------------------------------------------- kernel choice
#: The time-loop kernel of each step path (``step_path``).
KERNELS = {"one": k.integrate_one, "many": k.integrate_many}


def step_path(count: int) -> str:
    """The step path of N particles: "one" (``kernels.integrate_one``, no pair search) or "many"."""
    return "one" if count == 1 else "many"
