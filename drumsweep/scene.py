"""Resolve a validated ``config.Scene`` into every number a kernel needs, and refuse what cannot run.

Contact model (paper eqs. fn and fs).  For a contact of effective mass m_eff (m for the
wall, m/2 for a pair of equal particles):

    omega0 = sqrt(k_n / m_eff),  beta = -ln(e_n) omega0 / sqrt(pi^2 + ln^2 e_n),
    gamma_n = 2 m_eff beta,      t_c = pi / sqrt(omega0^2 - beta^2).

The tangential mass of a contact is m_t = 1 / (1/m + r^2/I) for a rotating particle (2m/7
for a sphere) and m for a non-rotating one; a pair has half of it.  The default shear
coefficient is gamma_s = 5 m_t,wall / t_c,wall: its creep speed at a tangential load m g,
g t_c / 5 ~ 2 mm/s, is small against any wall speed of interest, so sticking is
Coulomb-limited, and gamma_s dt / m_t stays ~0.2 at the default dt.

Time step: dt = t_c / steps_per_contact of the stiffest contact present (pair if N > 1),
shrunk so that the sample interval is a whole number of steps.

Stability limits
----------------
A limit is the largest dt for which one integrator step (``step_matrix``) of a linear mode
x'' = -omega0^2 x - c x' has spectral radius <= 1 (``stability_limit``; pure damping,
omega0 = 0, gives dt < 2/c).  The modes are those of the most-contacted particle the scene
can have (``contact_modes``), so the limits count contacts; a dt above either limit is
refused, naming the key and the limit.  Write J = I / r^2 (0.4 m for a sphere, 0.5 m for a
disk), s = sin(alpha) = r / (R_drum - r) (alpha: half the angle two touching neighbours on
the wall subtend at the drum centre) and c2 = 1 - s^2 = cos^2(alpha).

Which particle (``assumed_neighbours``):

    N = 1:      the wall contact alone;
    N = 2, 3:   a ring particle: the wall and 2 touching neighbours on the wall;
    N >= 4:     a particle of a hexagonally packed bed: 6 neighbours (the 2D kissing number).

Linearised about a contact network, the normal forces give f = -K x with
K = k_n sum_c b_c b_c^T (b_c picks n.(x_i - x_j) of a pair, n.x_i of a wall contact), the
shear forces below the Coulomb cap f = -C v with C = gamma_s sum_c t_c t_c^T, where t_c picks
the contact's relative surface velocity: pair (v_i - v_j).t + (w_i + w_j) r, wall v_i.t + w_i r.
The mode rates are the largest eigenvalues of M^-1 K and M^-1 C, M = diag(m, m, J) per
particle:

    normal (omega0^2; c = omega0^2 gamma_n / k_n of the contacts in the mode):
      wall          k_n / m                     c = 2 beta_wall
      ring          4 c2 k_n / m                c = 4 c2 beta_pair   (neighbours pushed in
                                                 antiphase along the ring, Bloch k = pi)
      bed           6 k_n / m                   c = 6 beta_pair      (triangular lattice, the
                                                 zone-edge mode; an isolated pair has 2 k_n / m)
    tangential (rate / gamma_s):
      wall          1 / m_t,wall
      pair          2 / m_t,wall = 1 / m_t,pair (an isolated pair)
      ring, rotating      largest eigenvalue of [[(1 + 4 s^2)/m, (1 - 4 s)/m],
                                                 [(1 - 4 s)/J,        5/J   ]]
                          (every particle of the ring spinning alike, Bloch k = 0, in the
                          variables (v.t along the wall, w r); the flat-wall limit s -> 0 is
                          (13.5 + sqrt 142.25)/2 = 12.71 gamma_s/m for spheres, against 7 for
                          an isolated pair and 3.5 for the wall)
      ring, non-rotating  4 c2 / m     (neighbours moving radially in antiphase)
      bed, rotating       12 / J       (uniform spin of the triangular lattice: 30 gamma_s/m
                                        for spheres, 24 for disks)
      bed, non-rotating   6 / m

A pair contact with mu = 0 carries no shear (its Coulomb cap is 0), so with
``contact.friction`` = 0 the tangential limit counts the wall contact only; the wall contact
is always counted.  The normal limit is the smallest, the tangential one 2 / (largest rate)
over the modes of the assumed particle and of the smaller configurations it contains.
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .config import Scene
from .result import plain

#: Bumped when a change alters simulation results; part of every run id.
MODEL_VERSION = 2  # 2: final held state (state, undecided, extension), drum angle windows, drum profiles

#: Area fraction of a settled monodisperse bed: N = fill x this x (D/d)^2 particles fill the
#: fraction ``fill`` of the drum's cross-section (measured by scripts/bed_packing.py).
BED_PACKING_FRACTION = 0.86
#: From this many particles on the neighbour list is built from a cell list (O(N)) rather
#: than by testing all pairs (O(N^2)), which is faster below it (scripts/bench_beds.py).
CELL_LIST_MIN_COUNT = 150
#: Largest size of a run's sample arrays (positions, velocities, spins, angles, wall forces
#: and contacts of every particle at every sample up to the cap) [bytes]; a worker holds them
#: while it runs and must stay under 500 MB resident.
SAMPLE_MEMORY_LIMIT = 250e6
#: Bytes per particle per sample of those arrays (7 float64 and one int32).
SAMPLE_BYTES_PER_PARTICLE = 7 * 8 + 4

#: Field types ``ResolvedScene.to_dict`` copies as they are (anything else goes through ``plain``).
_PLAIN_SCALARS = (float, int, bool, str, type(None))


class SceneError(ValueError):
    """A scene that cannot be run; the message names the key and the limit."""


@dataclass(frozen=True)
class ResolvedScene:
    """Everything a run needs, SI units.  Built by ``resolve``; never edited afterwards."""

    # particles (monodisperse)
    count: int
    radius: float  # [m]
    mass: float  # [kg]
    inertia: float  # [kg m^2]; kept even when non-rotating
    rotating: bool
    shape: str
    # drum and gravity
    drum_radius: float  # [m]
    omega: float  # plateau of the drum profile [rad/s]
    spin_up_time: float  # [s]
    omega_start: float  # Omega at t = 0 of a ramp [rad/s]
    spin_down_time: float  # [s]
    gravity: float  # [m/s^2]
    centre_radius: float  # R = drum_radius - radius [m]
    # contact
    stiffness: float  # k_n [N/m]
    restitution: float
    wall_friction: float
    friction: float
    clamp_normal_force: bool
    damping_wall: float  # gamma_n of a wall contact [N s/m]
    damping_pair: float  # gamma_n of a pair contact [N s/m]
    tangential_damping: float  # gamma_s [N s/m]
    tangential_mass_wall: float  # [kg]
    tangential_mass_pair: float  # [kg]
    contact_time_wall: float  # t_c [s]
    contact_time_pair: float  # [s]
    # time
    dt: float  # [s]
    steps_per_sample: int
    sample_interval: float  # [s], = steps_per_sample * dt
    n_steps: int  # to time.end
    n_steps_cap: int  # an undecided run may go on to this many steps
    end_time: float  # [s]
    settle_time: float  # [s]
    # start
    initial_angle: float  # [rad]
    initial_angular_velocity: float  # [rad/s]
    seed: int
    # outcome criteria
    window_revolutions: float
    min_orbit_rate: float
    wall_gap_tolerance: float  # [m]
    free_flight_gap: float  # [m]
    hold_revolutions: float
    drift_tolerance: float
    max_end_factor: float
    early_stop: bool
    periodic_cycles: int
    periodic_tolerance: float  # [rad]
    # limits the config check reports
    limits: dict[str, float] = field(default_factory=dict)
    # filling degree of a bed (particles.fill; None when particles.count gave N)
    fill: float | None = None

    @property
    def drum_diameter(self) -> float:
        return 2.0 * self.drum_radius

    @property
    def omega_end(self) -> float:
        """Omega after the profile's ramps [rad/s]."""
        return self.omega_start if self.spin_down_time > 0 else self.omega

    @property
    def ramp_end(self) -> float:
        """Time after which Omega is constant [s]."""
        return self.spin_up_time + self.spin_down_time

    @property
    def cell_list(self) -> bool:
        """Whether the neighbour list comes from a cell list (N >= ``CELL_LIST_MIN_COUNT``).

        Either search gives the same pair rows in the same order, so the choice changes speed
        only, never a result, and is not part of the run id.
        """
        return self.count >= CELL_LIST_MIN_COUNT

    @property
    def froude(self) -> float:
        """Froude number Omega^2 (D/2) / g of the plateau speed (inf without gravity)."""
        return self.omega**2 * self.drum_radius / self.gravity if self.gravity > 0 else math.inf

    @property
    def wall_speed(self) -> float:
        """Speed of the drum surface Omega D/2 [m/s]."""
        return self.omega * self.drum_radius

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (json/yaml-safe), grouped like the config."""
        groups = {
            "particles": ["count", "radius", "mass", "inertia", "rotating", "shape"],
            "drum": ["drum_radius", "omega", "spin_up_time", "omega_start", "spin_down_time", "gravity",
                     "centre_radius"],
            "contact": [
                "stiffness", "restitution", "wall_friction", "friction", "clamp_normal_force",
                "damping_wall", "damping_pair", "tangential_damping", "tangential_mass_wall",
                "tangential_mass_pair", "contact_time_wall", "contact_time_pair",
            ],
            "time": ["dt", "steps_per_sample", "sample_interval", "n_steps", "n_steps_cap", "end_time", "settle_time"],
            "initial": ["initial_angle", "initial_angular_velocity", "seed"],
            "outcome": [
                "window_revolutions", "min_orbit_rate", "hold_revolutions", "drift_tolerance", "max_end_factor",
                "wall_gap_tolerance", "free_flight_gap", "early_stop", "periodic_cycles", "periodic_tolerance",
            ],
        }
        out: dict[str, Any] = {"model_version": MODEL_VERSION}
        for group, keys in groups.items():
            # getattr, not dataclasses.asdict (which deep-copies every field): the values are
            # scalars, and plain() is only needed for what is not a plain Python scalar
            values = {}
            for key in keys:
                value = getattr(self, key)
                values[key] = value if type(value) in _PLAIN_SCALARS else plain(value)
            out[group] = values
        if self.fill is not None:  # only beds: the run ids of counted scenes stay what they were
            out["particles"]["fill"] = self.fill
        out["limits"] = {key: float(value) for key, value in self.limits.items()}
        return out

    @cached_property
    def run_id(self) -> str:
        """16 hex digits of sha256 over the resolved physics and the model version.

        The ``limits`` are derived numbers and the early-stop switch does not change what a
        finished run found, so neither enters the hash.  Computed once per scene (the scene is
        frozen; ``dataclasses.replace`` makes a new one).
        """
        data = self.to_dict()
        data.pop("limits")
        data["outcome"] = {k: v for k, v in data["outcome"].items() if k != "early_stop"}
        canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------- contact numbers
def damping_rate(stiffness: float, effective_mass: float, restitution: float) -> float:
    """beta [1/s] of a linear spring-dashpot that gives restitution e_n."""
    omega0 = math.sqrt(stiffness / effective_mass)
    log_e = math.log(restitution)
    return -log_e * omega0 / math.sqrt(math.pi**2 + log_e**2)


def normal_damping(stiffness: float, effective_mass: float, restitution: float) -> float:
    """gamma_n = 2 m_eff beta [N s/m]."""
    return 2.0 * effective_mass * damping_rate(stiffness, effective_mass, restitution)


def contact_time(stiffness: float, effective_mass: float, restitution: float) -> float:
    """t_c = pi / sqrt(omega0^2 - beta^2) [s]."""
    omega0_sq = stiffness / effective_mass
    beta = damping_rate(stiffness, effective_mass, restitution)
    return math.pi / math.sqrt(omega0_sq - beta**2)


def step_matrix(dt: float, omega0_sq: float, damping: float) -> np.ndarray:
    """One integrator step as a linear map of (x, v, a) for a = -omega0^2 x - damping v.

    The integrator (``kernels.integrate``) kicks half a step, drifts, evaluates forces at the
    new position and the half-step velocity, then kicks the other half.
    """
    # v_h = v + dt/2 a ; x' = x + dt v_h ; a' = -w2 x' - c v_h ; v' = v_h + dt/2 a'
    v_h = np.array([0.0, 1.0, 0.5 * dt])
    x_new = np.array([1.0, 0.0, 0.0]) + dt * v_h
    a_new = -omega0_sq * x_new - damping * v_h
    v_new = v_h + 0.5 * dt * a_new
    return np.vstack([x_new, v_new, a_new])


@functools.lru_cache(maxsize=1024)  # sweeps resolve many scenes with the same contacts
def stability_limit(omega0_sq: float, damping: float, dt_guess: float) -> float:
    """Largest dt for which ``step_matrix`` has spectral radius <= 1 (bisection)."""

    def stable(dt: float) -> bool:
        radius = max(abs(np.linalg.eigvals(step_matrix(dt, omega0_sq, damping))))
        return radius <= 1.0 + 1e-9

    low, high = 0.0, dt_guess
    while stable(high):
        low, high = high, 2.0 * high
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stable(mid) else (low, mid)
    return low


# --------------------------------------------------------------------------- stability modes
def assumed_neighbours(count: int) -> int:
    """Neighbours of the most-contacted particle the stability limits assume for N particles.

    0 for one particle (the wall only); 2 for N = 2, 3 (a ring particle: the wall and two
    touching neighbours on it); 6 for N >= 4 (a particle inside a hexagonally packed bed).
    """
    # Why 6 from N = 4 on: the drum scenes (N <= 40 for D/d = 10) settle into a heap several
    # layers deep, not a ring.  Measured on settled piles (rotating, mu = mu_w = 0.5, seeds 1-3):
    # a particle with the wall and 3 neighbours from N = 6 (13.1 gamma_s/m, above the ring's
    # 12.7), 5-6 contacts from N = 12, and fastest shear modes of 19-24 gamma_s/m for N = 20-40
    # (normal 4.3-5.3 k_n/m, above the ring's 4).  A wall particle there has at most 3
    # neighbours (wall + 4 would give 22.6 gamma_s/m), so the interior particle of the
    # triangular lattice (30 gamma_s/m, 6 k_n/m) bounds them all; for N = 4-6 it is
    # conservative, which costs nothing at the default gamma_s and dt (3.3x margin).
    if count <= 1:
        return 0
    return 2 if count <= 3 else 6


def contact_assumption(count: int, friction: float) -> dict[str, str]:
    """What the normal and the tangential limit assume, in words (for messages and ``describe``)."""
    neighbours = assumed_neighbours(count)
    particle = {0: "the wall contact (one particle)", 2: "a ring particle (the wall + 2 neighbours)",
                6: "a packed-bed particle (6 neighbours)"}[neighbours]
    tangential = particle
    if neighbours and friction == 0.0:
        tangential = "the wall contact (mu = 0: pair contacts carry no shear)"
    return {"normal": particle, "tangential": tangential}


def ring_sine(drum_radius: float, radius: float) -> float:
    """s = sin(alpha) = r / (R_drum - r): two touching neighbours on the wall are 2 alpha apart."""
    return min(1.0, radius / (drum_radius - radius))


def ring_spin_rate(mass: float, rotational_mass: float, sine: float) -> float:
    """Largest eigenvalue / gamma_s of the uniform-spin mode of a ring of rotating particles [1/kg].

    Per particle, in (v.t along the wall, w r), a wall contact (v.t + w r) and one pair
    contact (-2 s v.t + 2 w r) give C / gamma_s = [[1 + 4 s^2, 1 - 4 s], [1 - 4 s, 5]], masses
    (m, J): the eigenvalue is (a + d)/2 + sqrt((a - d)^2/4 + b^2) with a = (1 + 4 s^2)/m,
    d = 5/J, b^2 = (1 - 4 s)^2 / (m J).
    """
    a = (1.0 + 4.0 * sine**2) / mass
    d = 5.0 / rotational_mass
    b_sq = (1.0 - 4.0 * sine) ** 2 / (mass * rotational_mass)
    return 0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b_sq)


@dataclass(frozen=True)
class ContactModes:
    """Linear modes of the most-contacted particle: what the stability limits are computed for."""

    neighbours: int  # of the assumed particle (``assumed_neighbours``)
    normal: tuple[tuple[str, float, float], ...]  # (mode, omega0^2 [1/s^2], damping rate c [1/s])
    tangential: tuple[tuple[str, float], ...]  # (mode, damping rate gamma_s x eigenvalue [1/s])


def contact_modes(count: int, rotating: bool, mass: float, inertia: float, radius: float, drum_radius: float,
                  stiffness: float, restitution: float, tangential_damping: float, friction: float) -> ContactModes:
    """The normal and tangential modes whose one-step stability sets the limits (see the module docstring).

    A pure function of the resolved numbers.  Each configuration also lists the smaller ones it
    contains (the wall alone, an isolated pair), so the limits never rise with N.
    """
    neighbours = assumed_neighbours(count)
    k_over_m = stiffness / mass
    beta_wall = damping_rate(stiffness, mass, restitution)
    beta_pair = damping_rate(stiffness, 0.5 * mass, restitution)  # gamma_n,pair / m
    sine = ring_sine(drum_radius, radius)
    cos_sq = 1.0 - sine**2
    rotational_mass = inertia / radius**2
    tangential_wall = 1.0 / (1.0 / mass + radius**2 / inertia) if rotating else mass
    gamma = tangential_damping

    normal = [("wall", k_over_m, 2.0 * beta_wall)]
    tangential = [("wall", gamma / tangential_wall)]
    if neighbours >= 2:
        normal.append(("ring", 4.0 * cos_sq * k_over_m, 4.0 * cos_sq * beta_pair))
    if neighbours >= 6:
        normal.append(("bed", 6.0 * k_over_m, 6.0 * beta_pair))
    if neighbours >= 2 and friction > 0.0:  # mu = 0: the Coulomb cap of a pair is 0, no shear
        tangential.append(("pair", 2.0 * gamma / tangential_wall))
        ring = ring_spin_rate(mass, rotational_mass, sine) if rotating else 4.0 * cos_sq / mass
        tangential.append(("ring", gamma * ring))
        if neighbours >= 6:
            tangential.append(("bed", gamma * (12.0 / rotational_mass if rotating else 6.0 / mass)))
    return ContactModes(neighbours, tuple(normal), tuple(tangential))


def particle_mass_inertia(shape: str, radius: float, density: float) -> tuple[float, float]:
    """Mass [kg] and moment of inertia [kg m^2]; a disk is per metre of length."""
    if shape == "sphere":
        mass = density * 4.0 / 3.0 * math.pi * radius**3
        return mass, 0.4 * mass * radius**2
    mass = density * math.pi * radius**2
    return mass, 0.5 * mass * radius**2


# --------------------------------------------------------------------------- resolve
def resolve(scene: Scene) -> ResolvedScene:
    """Compute masses, damping, t_c, dt and limits; raise ``SceneError`` naming the key."""
    p, c, t = scene.particles, scene.contact, scene.time
    radius = 0.5 * p.diameter
    drum_radius = 0.5 * scene.drum.diameter
    mass, inertia = particle_mass_inertia(p.shape, radius, p.density)

    if p.fill is not None:
        count = bed_count(p.fill, drum_radius, radius)
        if count < 2:
            raise SceneError(f"scene.particles.fill: {p.fill:g} of a drum of D = {scene.drum.diameter} m holds "
                             f"{count} particles of d = {p.diameter} m; raise the fill or lower the diameter")
    else:
        count = p.count
        if count > 1 and count > placement_capacity(drum_radius, radius):
            raise SceneError(
                f"scene.particles.count: {count} particles of d = {p.diameter} m do not fit in a drum of "
                f"D = {scene.drum.diameter} m (at most {placement_capacity(drum_radius, radius)}; "
                "particles.fill places up to a fill of 0.7)"
            )

    m_wall, m_pair = mass, 0.5 * mass
    t_c_wall = contact_time(c.stiffness, m_wall, c.restitution)
    t_c_pair = contact_time(c.stiffness, m_pair, c.restitution)
    t_c_min = t_c_pair if count > 1 else t_c_wall

    tangential_wall = 1.0 / (1.0 / mass + radius**2 / inertia) if p.rotating else mass
    tangential_pair = 0.5 * tangential_wall
    gamma_s = c.tangential_damping if c.tangential_damping is not None else 5.0 * tangential_wall / t_c_wall

    modes = contact_modes(count, p.rotating, mass, inertia, radius, drum_radius, c.stiffness, c.restitution,
                          gamma_s, c.friction)
    dt_normal = min(stability_limit(omega0_sq, damping, t_c_min / 50) for _, omega0_sq, damping in modes.normal)
    tangential_rate = max(rate for _, rate in modes.tangential)
    dt_tangential = stability_limit(0.0, tangential_rate, 1.0 / tangential_rate)
    fastest_wall = max(abs(scene.drum.omega), abs(scene.drum.omega_start)) * drum_radius
    max_rate = (fastest_wall + math.sqrt(2.0 * scene.gravity * 2 * drum_radius) + 1e-12) / (
        drum_radius - radius
    )
    sample_max = 0.5 * math.pi / max_rate
    limits = {
        "dt_stability_normal": dt_normal,
        "dt_stability_tangential": dt_tangential,
        "sample_interval_max": sample_max,
        "contact_time_min": t_c_min,
        # the rates behind the two limits, for the config check (``describe``)
        "normal_mode_omega0_sq": max(omega0_sq for _, omega0_sq, _ in modes.normal),
        "tangential_mode_rate": tangential_rate,
    }

    if t.sample_interval > sample_max:
        raise SceneError(
            f"scene.time.sample_interval: {t.sample_interval:g} s is too long to follow the angle "
            f"(a particle may turn more than 90 deg between samples); use at most {sample_max:.3g} s"
        )
    if t.dt is not None:
        dt_target, key = t.dt, "scene.time.dt"
    else:
        dt_target, key = t_c_min / t.steps_per_contact, "scene.time.steps_per_contact"
    assumed = contact_assumption(count, c.friction)
    if dt_target > dt_normal:
        raise SceneError(
            f"{key}: dt = {dt_target:.3g} s exceeds the stability limit {dt_normal:.3g} s of the normal spring-dashpot "
            f"of {assumed['normal']} (t_c = {t_c_min:.3g} s); use a dt below {dt_normal:.3g} s"
            + (f" (steps_per_contact >= {t_c_min / dt_normal:.2f})" if t.dt is None else "")
        )
    if dt_target > dt_tangential:
        # gamma_s is the culprit when it was set and dt was not; the limit scales as 1 / gamma_s
        if c.tangential_damping is not None and t.dt is None:
            key = "scene.contact.tangential_damping"
        raise SceneError(
            f"{key}: dt = {dt_target:.3g} s exceeds the stability limit {dt_tangential:.3g} s of the tangential "
            f"damping gamma_s = {gamma_s:.3g} N s/m of {assumed['tangential']} "
            f"({tangential_rate * mass / gamma_s:.3g} gamma_s/m; t_c = {t_c_min:.3g} s); use a dt below "
            f"{dt_tangential:.3g} s"
            + (f" (steps_per_contact >= {t_c_min / dt_tangential:.2f})" if t.dt is None else "")
            + f" or gamma_s below {gamma_s * dt_tangential / dt_target:.3g} N s/m"
        )
    steps_per_sample = max(1, math.ceil(t.sample_interval / dt_target - 1e-9))
    dt = t.sample_interval / steps_per_sample
    n_steps = math.ceil(t.end / dt - 1e-9)
    n_steps_cap = math.ceil(scene.outcome.max_end_factor * t.end / dt - 1e-9)
    n_samples = math.ceil(n_steps_cap / steps_per_sample) + 1
    sample_bytes = n_samples * count * SAMPLE_BYTES_PER_PARTICLE
    if sample_bytes > SAMPLE_MEMORY_LIMIT:
        shortest = t.sample_interval * sample_bytes / SAMPLE_MEMORY_LIMIT
        raise SceneError(
            f"scene.time.sample_interval: {n_samples} samples (to outcome.max_end_factor x time.end) of {count} "
            f"particles need {sample_bytes / 1e6:.0f} MB of sample arrays (at most {SAMPLE_MEMORY_LIMIT / 1e6:.0f} "
            f"MB); use a sample_interval of at least {shortest:.2g} s, or a shorter time.end"
        )
    if n_steps_cap > 2_000_000_000:
        raise SceneError(f"scene.time.end: {n_steps_cap} steps (with outcome.max_end_factor) is too many; "
                         "shorten time.end or raise dt")

    return ResolvedScene(
        count=count, radius=radius, mass=mass, inertia=inertia, rotating=p.rotating, shape=p.shape,
        drum_radius=drum_radius, omega=scene.drum.omega, spin_up_time=scene.drum.spin_up_time,
        omega_start=scene.drum.omega_start, spin_down_time=scene.drum.spin_down_time,
        gravity=scene.gravity, centre_radius=drum_radius - radius,
        stiffness=c.stiffness, restitution=c.restitution, wall_friction=c.wall_friction, friction=c.friction,
        clamp_normal_force=c.clamp_normal_force,
        damping_wall=normal_damping(c.stiffness, m_wall, c.restitution),
        damping_pair=normal_damping(c.stiffness, m_pair, c.restitution),
        tangential_damping=gamma_s, tangential_mass_wall=tangential_wall, tangential_mass_pair=tangential_pair,
        contact_time_wall=t_c_wall, contact_time_pair=t_c_pair,
        dt=dt, steps_per_sample=steps_per_sample, sample_interval=t.sample_interval, n_steps=n_steps,
        n_steps_cap=n_steps_cap, end_time=n_steps * dt, settle_time=t.settle_time if count > 1 else 0.0,
        initial_angle=scene.initial.angle, initial_angular_velocity=scene.initial.angular_velocity, seed=scene.seed,
        window_revolutions=scene.outcome.window_revolutions, min_orbit_rate=scene.outcome.min_orbit_rate,
        hold_revolutions=scene.outcome.hold_revolutions, drift_tolerance=scene.outcome.drift_tolerance,
        max_end_factor=scene.outcome.max_end_factor,
        wall_gap_tolerance=scene.outcome.wall_gap_tolerance, free_flight_gap=scene.outcome.free_flight_gap,
        early_stop=scene.outcome.early_stop, periodic_cycles=scene.outcome.periodic_cycles,
        periodic_tolerance=math.radians(scene.outcome.periodic_tolerance_deg),
        limits=limits, fill=p.fill,
    )


def bed_count(fill: float, drum_radius: float, radius: float) -> int:
    """N of a bed filling the fraction ``fill`` of the drum's cross-section when settled.

    N pi r^2 = fill x ``BED_PACKING_FRACTION`` x pi R_drum^2, i.e. N = fill phi (D/d)^2,
    rounded to the nearest whole particle.
    """
    return int(round(fill * BED_PACKING_FRACTION * (drum_radius / radius) ** 2))


def placement_capacity(drum_radius: float, radius: float) -> int:
    """The most particles ``engine.place_particles`` can place without overlap.

    Random sequential placement jams near an area fraction of 0.55 of the disk the centres
    may occupy; half of ((R - r)/r)^2 stays below that (40 for D/d = 10; 45 placed, 50 failed).
    """
    return max(1, int(0.5 * ((drum_radius - radius) / radius) ** 2))


def describe_profile(r: ResolvedScene) -> str:
    """The drum's Omega(t) in words."""
    if r.ramp_end == 0:
        return "constant from t = 0"
    parts = []
    if r.spin_up_time > 0:
        parts.append(f"from {r.omega_start:g} rad/s to Omega over {r.spin_up_time:g} s")
    if r.spin_down_time > 0:
        parts.append(f"back to {r.omega_start:g} rad/s over {r.spin_down_time:g} s")
    return ", then ".join(parts)


def describe(resolved: ResolvedScene) -> list[tuple[str, str]]:
    """Rows (quantity, value) for ``drumsweep check``."""
    r = resolved
    assumed = contact_assumption(r.count, r.friction)
    rows = [
        ("particles", (f"fill {r.fill:g}: " if r.fill is not None else "")
         + f"N = {r.count} {'rotating' if r.rotating else 'non-rotating'} {r.shape}s, "
                      f"d = {2 * r.radius:g} m, m = {r.mass:.4g} kg, I = {r.inertia:.4g} kg m^2"),
        ("drum", f"D = {r.drum_diameter:g} m, Omega = {r.omega:g} rad/s (wall speed {r.wall_speed:.4g} m/s), "
                 + describe_profile(r)),
        ("centre radius R", f"{r.centre_radius:g} m; sqrt(g/R) = {math.sqrt(r.gravity / r.centre_radius):.4g} rad/s"
         if r.gravity > 0 else f"{r.centre_radius:g} m"),
        ("contact", f"k_n = {r.stiffness:g} N/m, e_n = {r.restitution:g}, mu_w = {r.wall_friction:g}, "
                    f"mu = {r.friction:g}, clamp f_n >= 0: {r.clamp_normal_force}"),
        ("gamma_n wall / pair", f"{r.damping_wall:.4g} / {r.damping_pair:.4g} N s/m"),
        ("gamma_s", f"{r.tangential_damping:.4g} N s/m (tangential mass wall {r.tangential_mass_wall:.4g} kg, "
                    f"pair {r.tangential_mass_pair:.4g} kg)"),
        ("t_c wall / pair", f"{r.contact_time_wall:.4g} / {r.contact_time_pair:.4g} s"),
        ("dt", f"{r.dt:.4g} s = t_c,min / {r.limits['contact_time_min'] / r.dt:.1f}; "
               f"{r.n_steps} steps to t = {r.end_time:g} s"),
        ("stability limit (normal)", f"dt <= {r.limits['dt_stability_normal']:.4g} s for {assumed['normal']}: "
                                     f"omega0^2 = {r.limits['normal_mode_omega0_sq'] * r.mass / r.stiffness:.3g} "
                                     f"k_n/m"),
        ("stability limit (tangential)", f"dt <= {r.limits['dt_stability_tangential']:.4g} s for "
                                         f"{assumed['tangential']}: fastest shear mode "
                                         f"{r.limits['tangential_mode_rate'] * r.mass / r.tangential_damping:.3g} "
                                         f"gamma_s/m = {r.limits['tangential_mode_rate']:.4g} 1/s"),
        ("sample interval", f"{r.sample_interval:g} s = {r.steps_per_sample} steps "
                            f"(at most {r.limits['sample_interval_max']:.3g} s)"),
        ("settling", (f"{r.settle_time:g} s at most with the drum at rest, from "
                      + ("a hexagonal lattice" if r.fill is not None else "random positions")
                      if r.count > 1 else "none (one particle)")),
        ("neighbour search", "cell list" if r.cell_list else "all pairs"),
        ("centrifugal criterion", f"every particle within {r.wall_gap_tolerance:g} m of the wall and advancing "
                                  f">= {r.min_orbit_rate:g} x the drum over {r.window_revolutions:g} revolutions, "
                                  f"held {r.hold_revolutions:g} revolutions beyond the first window"),
        ("undecided", f"held less than that, lost less than that ago, or a ring on the wall whose orbit rate "
                      f"rose > {r.drift_tolerance:g} over the hold; then the run goes on to at most "
                      f"{r.max_end_factor:g} x time.end ({r.n_steps_cap} steps)"),
        ("early stop", f"{'on' if r.early_stop else 'off'} (centrifugal, or {r.periodic_cycles} periodic cycles "
                       f"within {math.degrees(r.periodic_tolerance):g} deg below 90 deg)"),
        ("run id", r.run_id),
    ]
    return rows
