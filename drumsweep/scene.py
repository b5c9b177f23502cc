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
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from typing import Any

import numpy as np

from .bed import BED_CRITERIA_VERSION, is_bed
from .config import Contact, Scene
from .result import plain

#: Bumped when a change alters simulation results; part of every run id.
MODEL_VERSION = 2  # 2: final held state (state, undecided, extension), drum angle windows, drum profiles

#: Most steps of one run (or of its settling): the kernel counts steps in int64, and a run this
#: long takes minutes per particle already.
MAX_STEPS = 2_000_000_000

#: The largest impact speed assumed is at least this [m/s] (a drum at rest without gravity has none).
IMPACT_SPEED_FLOOR = 0.1

#: Fields renamed since model version 2 -> the name run files written before carry.
RENAMED: dict[str, str] = {"initial_orbital_rate": "initial_angular_velocity"}

#: The keys ``ResolvedScene.law_constants`` adds to the "contact" group -> their fields.
LAW_FIELDS: dict[str, str] = {
    "normal": "normal_law", "hertz_stiffness": "hertz_stiffness", "hertz_damping_factor": "hertz_damping_factor",
    "impact_speed_max": "impact_speed_max", "tangential": "tangential_law",
    "tangential_stiffness": "tangential_stiffness", "wall_friction_static": "wall_friction_static",
    "friction_static": "friction_static", "rolling_model": "rolling_model", "rolling_friction": "rolling_friction",
    "rolling_damping": "rolling_damping", "rolling_stiffness_wall": "rolling_stiffness_wall",
    "rolling_stiffness_pair": "rolling_stiffness_pair", "rolling_damping_wall": "rolling_damping_wall",
    "rolling_damping_pair": "rolling_damping_pair", "wall_speed_at": "wall_speed_at",
}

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

#: m ~ r^this: a sphere's mass grows with its volume, a disk's (per metre of length) with its area.
MASS_EXPONENT = {"sphere": 3, "disk": 2}
#: A lognormal size distribution is cut at this many standard deviations of ln d either side.
LOGNORMAL_CUT = 2.0

#: Field types ``ResolvedScene.to_dict`` copies as they are (anything else goes through ``plain``).
_PLAIN_SCALARS = (float, int, bool, str, type(None))

#: The groups of ``ResolvedScene.to_dict`` (and of the run file's /parameters/scene): every
#: field of ``ResolvedScene`` but ``limits``, each in exactly one group.
SCENE_GROUPS: dict[str, tuple[str, ...]] = {
    "particles": ("count", "radius", "mass", "inertia", "rotating", "shape"),
    "drum": ("drum_radius", "omega", "spin_up_time", "omega_start", "spin_down_time", "gravity", "centre_radius"),
    "contact": ("stiffness", "restitution", "wall_friction", "friction", "clamp_normal_force", "damping_wall",
                "damping_pair", "tangential_damping", "tangential_mass_wall", "tangential_mass_pair",
                "contact_time_wall", "contact_time_pair"),
    "time": ("dt", "steps_per_sample", "sample_interval", "n_steps", "n_steps_cap", "end_time", "settle_time"),
    "initial": ("initial_angle", "initial_orbital_rate", "seed"),
    "outcome": ("window_revolutions", "min_orbit_rate", "hold_revolutions", "drift_tolerance", "max_end_factor",
                "wall_gap_tolerance", "free_flight_gap", "early_stop", "periodic_cycles", "periodic_tolerance"),
}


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
    initial_orbital_rate: float  # [rad/s]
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
    # the contact laws beyond the paper's (defaults: the paper's laws; see ``law_constants``)
    normal_law: str = "linear"
    tangential_law: str = "viscous"
    rolling_model: str = "epsd"
    wall_speed_at: str = "contact"  # or "centre": the wall speed Omega R_drum, or Omega R
    hertz_stiffness: float = 0.0  # k_h [N/m^1.5]
    hertz_damping_factor: float = 0.0  # alpha: gamma(h) = alpha sqrt(m_eff k_h) h^0.25
    impact_speed_max: float = 0.0  # the largest impact speed expected (Hertz contact time, limits) [m/s]
    tangential_stiffness: float = 0.0  # k_t [N/m]
    wall_friction_static: float = 0.0
    friction_static: float = 0.0
    rolling_friction: float = 0.0  # mu_r
    rolling_damping: float = 0.0  # C_r / (2 sqrt(I_r k_r))
    rolling_stiffness_wall: float = 0.0  # k_r [N m/rad]
    rolling_stiffness_pair: float = 0.0
    rolling_damping_wall: float = 0.0  # C_r [N m s/rad]
    rolling_damping_pair: float = 0.0
    # limits the config check reports
    limits: dict[str, float] = field(default_factory=dict)
    # filling degree of a bed (particles.fill; None when particles.count gave N)
    fill: float | None = None
    # a size distribution (particles.size_distribution; None: monodisperse).  ``radius``, ``mass``
    # and ``inertia`` are then those of the distribution's centre diameter, the reference the
    # dashpots are for, and dt and the limits are those of the smallest particle
    size_distribution: str | None = None  # "uniform" or "lognormal"
    size_spread: float = 0.0
    size_seed: int = 0

    @property
    def drum_diameter(self) -> float:
        return 2.0 * self.drum_radius

    @property
    def radius_min(self) -> float:
        """The smallest radius a particle can have [m] (``radius`` if monodisperse)."""
        return self.radius * size_bounds(self.size_distribution, self.size_spread)[0]

    @property
    def radius_max(self) -> float:
        """The largest radius a particle can have [m] (``radius`` if monodisperse)."""
        return self.radius * size_bounds(self.size_distribution, self.size_spread)[1]

    @cached_property
    def particle_radii(self) -> np.ndarray:
        """The N particles' radii [m], drawn from ``size_seed`` (read-only)."""
        radii = self.radius * size_factors(self.size_distribution, self.size_spread, self.count, self.size_seed)
        radii.flags.writeable = False
        return radii

    @cached_property
    def particle_masses(self) -> np.ndarray:
        """The N masses [kg] (per metre of length for disks; read-only): m (r_i / r)^3 for
        spheres, m (r_i / r)^2 for disks."""
        masses = self.mass * (self.particle_radii / self.radius) ** MASS_EXPONENT[self.shape]
        masses.flags.writeable = False
        return masses

    @property
    def particle_inertias(self) -> np.ndarray:
        """The N moments of inertia [kg m^2]: I (m_i / m) (r_i / r)^2 (the same shape at every size)."""
        return self.inertia * (self.particle_masses / self.mass) * (self.particle_radii / self.radius) ** 2

    @property
    def wall_speed_radius(self) -> float:
        """The wall's speed is Omega times this [m]: R_drum at the contact point (``wall_speed_at``
        contact), or R_drum - r, the radius of the particle centre on the wall (centre)."""
        return self.drum_radius - self.radius if self.wall_speed_at == "centre" else self.drum_radius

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

    @property
    def paper_laws(self) -> bool:
        """Whether the contact laws are the paper's (linear, viscous, no rolling friction)."""
        return self.normal_law == "linear" and self.tangential_law == "viscous" and self.rolling_friction == 0.0

    @property
    def hertz_damping_wall(self) -> float:
        """The Hertz dashpot's prefactor alpha sqrt(m k_h) of a wall contact [N s/m^1.25]."""
        return self.hertz_damping_factor * math.sqrt(self.mass * self.hertz_stiffness)

    @property
    def hertz_damping_pair(self) -> float:
        """alpha sqrt(m/2 k_h) of a pair contact [N s/m^1.25]."""
        return self.hertz_damping_factor * math.sqrt(0.5 * self.mass * self.hertz_stiffness)

    def law_constants(self) -> dict[str, Any]:
        """The law names and the constants the chosen laws use, and the wall speed's radius if not the
        contact point's (none of it for the default laws)."""
        out: dict[str, Any] = {}
        if self.normal_law != "linear":
            out.update(normal=self.normal_law, hertz_stiffness=self.hertz_stiffness,
                       hertz_damping_factor=self.hertz_damping_factor, impact_speed_max=self.impact_speed_max)
        if self.tangential_law != "viscous":
            out.update(tangential=self.tangential_law, tangential_stiffness=self.tangential_stiffness,
                       wall_friction_static=self.wall_friction_static, friction_static=self.friction_static)
        if self.rolling_friction > 0.0:
            out.update(rolling_model=self.rolling_model, rolling_friction=self.rolling_friction,
                       rolling_damping=self.rolling_damping, rolling_stiffness_wall=self.rolling_stiffness_wall,
                       rolling_stiffness_pair=self.rolling_stiffness_pair,
                       rolling_damping_wall=self.rolling_damping_wall, rolling_damping_pair=self.rolling_damping_pair)
        if self.wall_speed_at != "contact":
            out.update(wall_speed_at=self.wall_speed_at)
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict (json/yaml-safe), grouped like the config (``SCENE_GROUPS``)."""
        out: dict[str, Any] = {"model_version": MODEL_VERSION}
        for group, keys in SCENE_GROUPS.items():
            # getattr, not dataclasses.asdict (which deep-copies every field): the values are
            # scalars, and plain() is only needed for what is not a plain Python scalar
            values = {}
            for key in keys:
                value = getattr(self, key)
                values[key] = value if type(value) in _PLAIN_SCALARS else plain(value)
            out[group] = values
        # the laws beyond the paper's only when chosen: the paper's scenes keep their run ids
        out["contact"].update(self.law_constants())
        if self.fill is not None:  # only beds: the run ids of counted scenes stay what they were
            out["particles"]["fill"] = self.fill
        if is_bed(self):  # likewise: only beds are measured by the bed criteria
            out["outcome"]["bed_criteria"] = BED_CRITERIA_VERSION
        if self.size_distribution is not None:  # likewise only with a distribution
            out["particles"]["size_distribution"] = {"kind": self.size_distribution, "spread": self.size_spread,
                                                     "seed": self.size_seed}
        out["limits"] = {key: float(value) for key, value in self.limits.items()}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ResolvedScene:
        """The scene ``to_dict`` wrote, typed again; ``ValueError`` naming the first missing key.

        Nothing is guessed: a dict from another model version that lacks a field is refused.
        """
        version = data.get("model_version")
        values: dict[str, Any] = {}
        for group, keys in SCENE_GROUPS.items():
            section = data.get(group)
            for key in keys:
                if isinstance(section, Mapping) and key not in section and RENAMED.get(key) in section:
                    key_written = RENAMED[key]  # a run file written before the rename
                    values[key] = section[key_written]
                    continue
                if not isinstance(section, Mapping) or key not in section:
                    raise ValueError(f"the resolved scene has no {group}.{key} (written by model version "
                                     f"{version}, this drumsweep writes {MODEL_VERSION}); rerun the run")
                values[key] = section[key]
        # the laws beyond the paper's are stored only when chosen (``law_constants``); a scene
        # without them ran the paper's laws, the fields' defaults
        contact = data["contact"]
        for key, name in LAW_FIELDS.items():
            if key in contact:
                values[name] = contact[key]
        if "fill" in data["particles"]:  # stored for beds only; a counted scene has none
            values["fill"] = data["particles"]["fill"]
        if "size_distribution" in data["particles"]:  # stored only when the sizes are drawn
            sizes = data["particles"]["size_distribution"]
            values.update(size_distribution=sizes["kind"], size_spread=sizes["spread"], size_seed=sizes["seed"])
        values["limits"] = {key: float(value) for key, value in (data.get("limits") or {}).items()}
        return cls(**values)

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


@functools.lru_cache(maxsize=64)
def hertz_impact(damping_factor: float, step: float = 1e-3) -> tuple[float, float, float]:
    """(e_n, contact time, largest overlap) of x'' = -x^1.5 - alpha x^0.25 x', x(0) = 0, x'(0) = 1.

    The Hertz law with its dashpot, m h'' = -k_h h^1.5 - alpha sqrt(m k_h) h^0.25 h', in the
    units h = H x, t = T tau with T = (m / k_h)^0.4 v^-0.2 and H = v T (v: the impact speed):
    alpha is its only parameter, so e_n does not depend on v, the contact time is tau_c T
    and the largest overlap x_max H.  Undamped (alpha = 0): tau_c = 3.2181, x_max = 1.0934
    (the closed forms 2 B(2/5, 1/2) (5/4)^0.4 / 2.5 and (5/4)^0.4).  Classical RK4 in steps
    of ``step``; the separation is interpolated linearly (error ~1e-6).
    """
    def accel(x: float, rate: float) -> float:
        x = max(x, 0.0)
        root = math.sqrt(x)
        return -x * root - damping_factor * math.sqrt(root) * rate

    x, rate, tau, x_max = 0.0, 1.0, 0.0, 0.0
    while True:
        k1x, k1v = rate, accel(x, rate)
        k2x, k2v = rate + 0.5 * step * k1v, accel(x + 0.5 * step * k1x, rate + 0.5 * step * k1v)
        k3x, k3v = rate + 0.5 * step * k2v, accel(x + 0.5 * step * k2x, rate + 0.5 * step * k2v)
        k4x, k4v = rate + step * k3v, accel(x + step * k3x, rate + step * k3v)
        x_new = x + step / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
        rate_new = rate + step / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        if x_new <= 0.0 and tau > 0.0:
            share = x / (x - x_new)
            return -(rate + share * (rate_new - rate)), tau + share * step, x_max
        x, rate, tau = x_new, rate_new, tau + step
        x_max = max(x_max, x)


def hertz_damping_factor(restitution: float) -> float:
    """alpha = sqrt(5) |ln e_n| / sqrt(pi^2 + ln^2 e_n) of the Hertz dashpot (the usual Tsuji-type
    form, sqrt(5)/2 times the linear law's 2 beta / omega0).

    e_n does not depend on the impact speed with this dashpot (``hertz_impact``), and solving
    ``hertz_impact`` gives back e_n within 1e-6 for e_n in [0.1, 0.99] (step 2.5e-4; the
    error shrinks with the step), so the closed form is used as it is.
    """
    log_e = math.log(restitution)
    return -math.sqrt(5.0) * log_e / math.sqrt(math.pi**2 + log_e**2)


def hertz_contact(stiffness: float, effective_mass: float, damping_factor: float,
                  speed: float) -> tuple[float, float]:
    """(contact time [s], largest overlap [m]) of a Hertz impact at ``speed`` [m/s]."""
    _, tau, x_max = hertz_impact(damping_factor)
    time_unit = (effective_mass / stiffness) ** 0.4 * speed**-0.2
    return tau * time_unit, x_max * speed * time_unit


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
                  stiffness: float, restitution: float, tangential_damping: float, friction: float, *,
                  normal_contacts: tuple[float, float, float, float] | None = None) -> ContactModes:
    """The normal and tangential modes whose one-step stability sets the limits (see the module docstring).

    A pure function of the resolved numbers.  Each configuration also lists the smaller ones it
    contains (the wall alone, an isolated pair), so the limits never rise with N.
    ``normal_contacts`` = (k wall, gamma wall, k pair, gamma pair) replaces the linear law's
    k_n and gamma_n by a linearised law's (the Hertz law at its largest overlap).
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

    if normal_contacts is None:
        normal = [("wall", k_over_m, 2.0 * beta_wall)]
        if neighbours >= 2:
            normal.append(("ring", 4.0 * cos_sq * k_over_m, 4.0 * cos_sq * beta_pair))
        if neighbours >= 6:
            normal.append(("bed", 6.0 * k_over_m, 6.0 * beta_pair))
    else:
        k_wall, gamma_wall, k_pair, gamma_pair = normal_contacts
        normal = [("wall", k_wall / mass, gamma_wall / mass)]
        if neighbours >= 2:
            normal.append(("ring", 4.0 * cos_sq * k_pair / mass, 4.0 * cos_sq * gamma_pair / mass))
        if neighbours >= 6:
            normal.append(("bed", 6.0 * k_pair / mass, 6.0 * gamma_pair / mass))
    tangential = [("wall", gamma / tangential_wall)]
    if neighbours >= 2 and friction > 0.0:  # mu = 0: the Coulomb cap of a pair is 0, no shear
        tangential.append(("pair", 2.0 * gamma / tangential_wall))
        ring = ring_spin_rate(mass, rotational_mass, sine) if rotating else 4.0 * cos_sq / mass
        tangential.append(("ring", gamma * ring))
        if neighbours >= 6:
            tangential.append(("bed", gamma * (12.0 / rotational_mass if rotating else 6.0 / mass)))
    return ContactModes(neighbours, tuple(normal), tuple(tangential))


def rolling_modes(count: int, inertia: float, wall: tuple[float, float],
                  pair: tuple[float, float]) -> tuple[tuple[str, float, float], ...]:
    """Modes of the rolling laws: (mode, omega0^2 [1/s^2], damping rate c [1/s]) for the spin of
    the most-contacted particle, from (k_r, C_r) of a wall and of a pair contact.

    The rolling torque acts on the relative rotation (w_i - Omega at the wall, w_i - w_j for a
    pair) alone, so the spins see the graph Laplacian of the contacts times k_r / I: 1 for the
    wall, 2 for an isolated pair, 4 (pair) + 1 (wall) for a ring particle (neighbours turning
    in antiphase), 9 (pair) for the triangular lattice (its zone-edge mode).  The shear couples
    to the spin too; that coupling is left out, as between the normal and shear limits.
    """
    neighbours = assumed_neighbours(count)
    (k_wall, c_wall), (k_pair, c_pair) = wall, pair
    modes = [("wall", k_wall / inertia, c_wall / inertia)]
    if neighbours >= 2:
        modes.append(("pair", 2.0 * k_pair / inertia, 2.0 * c_pair / inertia))
        modes.append(("ring", (4.0 * k_pair + k_wall) / inertia, (4.0 * c_pair + c_wall) / inertia))
    if neighbours >= 6:
        modes.append(("bed", 9.0 * k_pair / inertia, 9.0 * c_pair / inertia))
    return tuple(modes)


def mode_limit(omega0_sq: float, damping: float) -> float:
    """``stability_limit`` of one mode, with a first guess from its own time scales."""
    guess = min(2.0 / omega0_sq**0.5 if omega0_sq > 0 else math.inf, 2.0 / damping if damping > 0 else math.inf)
    return stability_limit(omega0_sq, damping, 0.1 * guess) if math.isfinite(guess) else math.inf


def particle_mass_inertia(shape: str, radius: float, density: float) -> tuple[float, float]:
    """Mass [kg] and moment of inertia [kg m^2]; a disk is per metre of length."""
    if shape == "sphere":
        mass = density * 4.0 / 3.0 * math.pi * radius**3
        return mass, 0.4 * mass * radius**2
    mass = density * math.pi * radius**2
    return mass, 0.5 * mass * radius**2


# --------------------------------------------------------------------------- resolve
def _without_unused_laws(scene: ResolvedScene) -> ResolvedScene:
    """``scene`` with the constants of the laws it does not use at their field defaults: a
    resolved scene carries only what its run uses, and ``from_dict(to_dict())`` gives it back."""
    kept = scene.law_constants()
    defaults = {f.name: f.default for f in fields(ResolvedScene)}
    return replace(scene, **{name: defaults[name] for key, name in LAW_FIELDS.items() if key not in kept})


def resolve(scene: Scene) -> ResolvedScene:
    """Compute masses, damping, t_c, dt and limits; raise ``SceneError`` naming the key."""
    p, c, t = scene.particles, scene.contact, scene.time
    radius = 0.5 * p.diameter
    drum_radius = 0.5 * scene.drum.diameter
    mass, inertia = particle_mass_inertia(p.shape, radius, p.density)
    sizes = p.size_distribution
    kind, spread = (sizes.kind, sizes.spread) if sizes is not None else (None, 0.0)
    smallest, largest = (radius * bound for bound in size_bounds(kind, spread))
    if sizes is not None and c.rolling_friction > 0:
        raise SceneError("scene.particles.size_distribution: rolling resistance is not available for unequal "
                         "particles yet; remove the size_distribution or set contact.rolling_friction: 0")

    if p.fill is not None:
        count = bed_count(p.fill, drum_radius, radius, size_mean_square(kind, spread))
        if count < 2:
            raise SceneError(f"scene.particles.fill: {p.fill:g} of a drum of D = {scene.drum.diameter} m holds "
                             f"{count} particles of d = {p.diameter} m; raise the fill or lower the diameter")
        if count > hexagonal_site_count(drum_radius, largest):
            reachable = p.fill * hexagonal_site_count(drum_radius, largest) / count
            raise SceneError(f"scene.particles.fill: the start lattice, spaced for the largest particle "
                             f"(d = {2 * largest:.3g} m), holds {hexagonal_site_count(drum_radius, largest)} of "
                             f"the {count} particles; use a fill of at most {reachable:.2f} or a narrower "
                             "size_distribution")
    else:
        count = p.count
        if count > 1 and count > placement_capacity(drum_radius, largest):
            raise SceneError(
                f"scene.particles.count: {count} particles of d = {2 * largest:.3g} m do not fit in a drum of "
                f"D = {scene.drum.diameter} m (at most {placement_capacity(drum_radius, largest)}; "
                "particles.fill places up to a fill of 0.7)"
            )
        if count == 1 and sizes is not None:
            raise SceneError("scene.particles.size_distribution: one particle has one size; remove the "
                             "size_distribution or place more particles")

    if c.rolling_friction > 0 and not p.rotating:
        raise SceneError("scene.contact.rolling_friction: rolling resistance acts on the spin, and these particles "
                         "do not turn; set particles.rotating: true or rolling_friction: 0")
    # dt and the stability limits are the smallest particle's: its contacts are the shortest
    # and its modes the fastest (the reference particle's, the centre of the distribution, if
    # monodisperse)
    reference = (mass, inertia, radius)
    if sizes is not None:
        mass, inertia = particle_mass_inertia(p.shape, smallest, p.density)
        radius = smallest
    m_wall, m_pair = mass, 0.5 * mass
    fastest_wall = max(abs(scene.drum.omega), abs(scene.drum.omega_start)) * drum_radius
    # the fastest impact expected: the wall's speed plus a fall across the drum
    impact_speed = max(fastest_wall + math.sqrt(2.0 * scene.gravity * 2 * drum_radius), IMPACT_SPEED_FLOOR)
    hertz = c.normal == "hertz"
    alpha = hertz_damping_factor(c.restitution) if hertz else 0.0
    normal_contacts = None
    if hertz:  # the shortest contact is the fastest impact's, and its largest overlap the stiffest
        t_c_wall, overlap_wall = hertz_contact(c.hertz_stiffness, m_wall, alpha, impact_speed)
        t_c_pair, overlap_pair = hertz_contact(c.hertz_stiffness, m_pair, alpha, impact_speed)
        # linearised at the largest overlap: stiffness d f_n / dh = 1.5 k_h h^0.5, dashpot gamma(h)
        normal_contacts = tuple(
            value for m_eff, h in ((m_wall, overlap_wall), (m_pair, overlap_pair))
            for value in (1.5 * c.hertz_stiffness * math.sqrt(h),
                          alpha * math.sqrt(m_eff * c.hertz_stiffness) * h**0.25))
    else:
        t_c_wall = contact_time(c.stiffness, m_wall, c.restitution)
        t_c_pair = contact_time(c.stiffness, m_pair, c.restitution)
    t_c_min = t_c_pair if count > 1 else t_c_wall

    tangential_wall = 1.0 / (1.0 / mass + radius**2 / inertia) if p.rotating else mass
    tangential_pair = 0.5 * tangential_wall
    gamma_s = c.tangential_damping if c.tangential_damping is not None else default_tangential_damping(
        c, *reference, p.rotating, impact_speed)  # the reference particle's (the one timed, if all are equal)
    spring = c.tangential == "spring"
    k_t = (c.tangential_stiffness if c.tangential_stiffness is not None else 2.0 / 7.0 * c.stiffness)

    modes = contact_modes(count, p.rotating, mass, inertia, radius, drum_radius, c.stiffness, c.restitution,
                          gamma_s, c.friction, normal_contacts=normal_contacts)
    dt_normal = min(stability_limit(omega0_sq, damping, t_c_min / 50) for _, omega0_sq, damping in modes.normal)
    tangential_rate = max(rate for _, rate in modes.tangential)
    if spring:  # the spring's K_t = k_t sum t t^T has the dashpot's modes: omega0^2 = k_t rate / gamma_s
        dt_tangential = mode_limit(k_t * tangential_rate / gamma_s, tangential_rate)
    else:
        dt_tangential = stability_limit(0.0, tangential_rate, 1.0 / tangential_rate)

    rolling = rolling_constants(c, mass, inertia, radius, p.rotating)
    dt_rolling = math.inf
    if c.rolling_friction > 0:
        epsd = c.rolling_model == "epsd"
        rolling_rates = rolling_modes(count, inertia, (rolling["rolling_stiffness_wall"] * epsd,
                                                         rolling["rolling_damping_wall"]),
                                      (rolling["rolling_stiffness_pair"] * epsd, rolling["rolling_damping_pair"]))
        dt_rolling = min(mode_limit(omega0_sq, damping) for _, omega0_sq, damping in rolling_rates)
    max_rate = (fastest_wall + math.sqrt(2.0 * scene.gravity * 2 * drum_radius) + 1e-12) / (
        drum_radius - largest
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
    if spring:
        limits["tangential_mode_omega0_sq"] = k_t * tangential_rate / gamma_s
    if hertz:
        limits["hertz_overlap_wall"] = overlap_wall
        limits["hertz_overlap_pair"] = overlap_pair
    if c.rolling_friction > 0:
        limits["dt_stability_rolling"] = dt_rolling
        limits["rolling_mode_omega0_sq"] = max(omega0_sq for _, omega0_sq, _ in rolling_rates)
        limits["rolling_mode_rate"] = max(damping for _, _, damping in rolling_rates)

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
    if dt_target > dt_rolling:
        key = key if t.dt is not None else "scene.contact.rolling_damping"
        raise SceneError(
            f"{key}: dt = {dt_target:.3g} s exceeds the stability limit {dt_rolling:.3g} s of the rolling "
            f"{'spring and dashpot' if c.rolling_model == 'epsd' else 'slope'} of {assumed['normal']} "
            f"(k_r = {rolling['rolling_stiffness_pair']:.3g} N m/rad, C_r = {rolling['rolling_damping_pair']:.3g} "
            f"N m s/rad per pair); use a dt below {dt_rolling:.3g} s or a smaller rolling_damping"
        )
    steps_per_sample = max(1, math.ceil(t.sample_interval / dt_target - 1e-9))
    dt = t.sample_interval / steps_per_sample
    n_steps = math.ceil(t.end / dt - 1e-9)
    n_steps_cap = math.ceil(scene.outcome.max_end_factor * t.end / dt - 1e-9)
    settle_steps = math.ceil(t.settle_time / dt - 1e-9) if count > 1 else 0
    if max(n_steps_cap, settle_steps) > MAX_STEPS:
        key, what = ("time.end", "time.end x outcome.max_end_factor") if n_steps_cap >= settle_steps else (
            "time.settle_time", "time.settle_time")
        raise SceneError(f"scene.{key}: {what} / dt gives {max(n_steps_cap, settle_steps):.3g} steps of "
                         f"dt = {dt:.3g} s (at most {MAX_STEPS:.0e}); shorten {key} or raise dt (time.dt, "
                         "time.steps_per_contact, a softer contact.stiffness)")
    n_samples = math.ceil(n_steps_cap / steps_per_sample) + 1
    sample_bytes = n_samples * count * SAMPLE_BYTES_PER_PARTICLE
    if sample_bytes > SAMPLE_MEMORY_LIMIT:
        shortest = t.sample_interval * sample_bytes / SAMPLE_MEMORY_LIMIT
        raise SceneError(
            f"scene.time.sample_interval: {n_samples} samples (to outcome.max_end_factor x time.end) of {count} "
            f"particles need {sample_bytes / 1e6:.0f} MB of sample arrays (at most {SAMPLE_MEMORY_LIMIT / 1e6:.0f} "
            f"MB); use a sample_interval of at least {shortest:.2g} s, or a shorter time.end"
        )

    mass, inertia, radius = reference
    return _without_unused_laws(ResolvedScene(
        count=count, radius=radius, mass=mass, inertia=inertia, rotating=p.rotating, shape=p.shape,
        drum_radius=drum_radius, omega=scene.drum.omega, spin_up_time=scene.drum.spin_up_time,
        omega_start=scene.drum.omega_start, spin_down_time=scene.drum.spin_down_time,
        gravity=scene.gravity, centre_radius=drum_radius - radius,
        stiffness=c.stiffness, restitution=c.restitution, wall_friction=c.wall_friction, friction=c.friction,
        clamp_normal_force=c.clamp_normal_force,
        damping_wall=normal_damping(c.stiffness, mass, c.restitution),  # the reference's: see particle_sizes
        damping_pair=normal_damping(c.stiffness, 0.5 * mass, c.restitution),
        tangential_damping=gamma_s, tangential_mass_wall=tangential_wall, tangential_mass_pair=tangential_pair,
        contact_time_wall=t_c_wall, contact_time_pair=t_c_pair,
        dt=dt, steps_per_sample=steps_per_sample, sample_interval=t.sample_interval, n_steps=n_steps,
        n_steps_cap=n_steps_cap, end_time=n_steps * dt, settle_time=t.settle_time if count > 1 else 0.0,
        initial_angle=scene.initial.angle, initial_orbital_rate=scene.initial.orbital_rate, seed=scene.seed,
        window_revolutions=scene.outcome.window_revolutions, min_orbit_rate=scene.outcome.min_orbit_rate,
        hold_revolutions=scene.outcome.hold_revolutions, drift_tolerance=scene.outcome.drift_tolerance,
        max_end_factor=scene.outcome.max_end_factor,
        wall_gap_tolerance=scene.outcome.wall_gap_tolerance, free_flight_gap=scene.outcome.free_flight_gap,
        early_stop=scene.outcome.early_stop, periodic_cycles=scene.outcome.periodic_cycles,
        periodic_tolerance=math.radians(scene.outcome.periodic_tolerance_deg),
        normal_law=c.normal, tangential_law=c.tangential, rolling_model=c.rolling_model,
        wall_speed_at=c.wall_speed_at, hertz_stiffness=c.hertz_stiffness, hertz_damping_factor=alpha,
        impact_speed_max=impact_speed, tangential_stiffness=k_t,
        wall_friction_static=c.wall_friction_static if c.wall_friction_static is not None else c.wall_friction,
        friction_static=c.friction_static if c.friction_static is not None else c.friction,
        rolling_friction=c.rolling_friction, rolling_damping=c.rolling_damping, **rolling,
        limits=limits, fill=p.fill, size_distribution=kind, size_spread=spread,
        size_seed=sizes.seed if sizes is not None else 0,
    ))


def default_tangential_damping(c: Contact, mass: float, inertia: float, radius: float, rotating: bool,
                               impact_speed: float) -> float:
    """gamma_s = 5 m_t / t_c of a wall contact of a particle of this mass, inertia and radius
    (m_t its tangential mass): sticking is Coulomb-limited, far below the stability limit.
    (Cheap to repeat: the Hertz impact it scales is cached, ``hertz_impact``.)"""
    if c.normal == "hertz":
        t_c = hertz_contact(c.hertz_stiffness, mass, hertz_damping_factor(c.restitution), impact_speed)[0]
    else:
        t_c = contact_time(c.stiffness, mass, c.restitution)
    tangential = 1.0 / (1.0 / mass + radius**2 / inertia) if rotating else mass
    return 5.0 * tangential / t_c


def rolling_constants(c: Contact, mass: float, inertia: float, radius: float, rotating: bool) -> dict[str, float]:
    """k_r and C_r of a wall and of a pair contact (Ai et al. 2011): k_r = 2.25 k_n mu_r^2 r_eff^2
    (their 3D rolling stiffness; r_eff = r at the wall, r/2 for a pair of equal particles) and
    C_r = rolling_damping x 2 sqrt(I_r k_r), I_r the moment of inertia about the contact point,
    I + m r^2 at the wall and half of it for a pair.  Zeros without rolling friction.
    """
    out = {}
    for kind, r_eff, inertia_r in (("wall", radius, inertia + mass * radius**2),
                                   ("pair", 0.5 * radius, 0.5 * (inertia + mass * radius**2))):
        k_r = 2.25 * c.stiffness * c.rolling_friction**2 * r_eff**2 if rotating else 0.0
        out[f"rolling_stiffness_{kind}"] = k_r
        out[f"rolling_damping_{kind}"] = c.rolling_damping * 2.0 * math.sqrt(inertia_r * k_r)
    return out


def bed_count(fill: float, drum_radius: float, radius: float, mean_square: float = 1.0) -> int:
    """N of a bed filling the fraction ``fill`` of the drum's cross-section when settled.

    N pi <r^2> = fill x ``BED_PACKING_FRACTION`` x pi R_drum^2, i.e. N = fill phi (D/d)^2 / <(r_i/r)^2>
    (``mean_square``, 1 if monodisperse: ``size_mean_square``), rounded to the nearest whole particle.
    """
    return int(round(fill * BED_PACKING_FRACTION * (drum_radius / radius) ** 2 / mean_square))


def size_bounds(kind: str | None, spread: float) -> tuple[float, float]:
    """(smallest, largest) r_i / r of a size distribution ((1, 1) for None)."""
    if kind == "uniform":
        return 1.0 - spread, 1.0 + spread
    if kind == "lognormal":
        return math.exp(-LOGNORMAL_CUT * spread), math.exp(LOGNORMAL_CUT * spread)
    return 1.0, 1.0


def size_mean_square(kind: str | None, spread: float) -> float:
    """<(r_i / r)^2> of a size distribution: 1 + spread^2/3 (uniform); for the lognormal cut at
    c = ``LOGNORMAL_CUT`` standard deviations, exp(2 s^2) (Phi(c - 2s) - Phi(-c - 2s)) / (Phi(c) - Phi(-c))."""
    if kind == "uniform":
        return 1.0 + spread**2 / 3.0
    if kind == "lognormal":
        def phi(x: float) -> float:
            return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))
        c = LOGNORMAL_CUT
        return math.exp(2.0 * spread**2) * (phi(c - 2.0 * spread) - phi(-c - 2.0 * spread)) / (phi(c) - phi(-c))
    return 1.0


def size_factors(kind: str | None, spread: float, count: int, seed: int) -> np.ndarray:
    """``count`` ratios r_i / r drawn from a size distribution with ``seed`` (ones for None).

    The lognormal's draws beyond the cut are drawn again (a truncated distribution, not a
    clipped one), so the ratios lie within ``size_bounds``.
    """
    if kind is None:
        return np.ones(count)
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        return rng.uniform(1.0 - spread, 1.0 + spread, size=count)
    normal = rng.standard_normal(count)
    while (outside := np.abs(normal) > LOGNORMAL_CUT).any():
        normal[outside] = rng.standard_normal(int(outside.sum()))
    return np.exp(spread * normal)


def placement_capacity(drum_radius: float, radius: float) -> int:
    """The most particles ``engine.place_particles`` can place without overlap (``radius`` the
    largest particle's: it spaces them).

    Random sequential placement jams near an area fraction of 0.55 of the disk the centres
    may occupy; half of ((R - r)/r)^2 stays below that (40 for D/d = 10; 45 placed, 50 failed).
    """
    return max(1, int(0.5 * ((drum_radius - radius) / radius) ** 2))


#: Lattice spacing of a bed's start, in largest particle diameters: the particles start just apart.
LATTICE_SPACING = 1.01


@functools.lru_cache(maxsize=64)
def hexagonal_sites(drum_radius: float, radius: float) -> tuple[tuple[float, float], ...]:
    """The sites (x, y) of the start lattice of a bed, lowest first (each row from its middle out).

    Rows of spacing ``LATTICE_SPACING`` x 2 ``radius`` (the largest particle's), sqrt(3)/2 of
    that apart, from the drum's lowest point up; every site whose particle lies inside the
    drum, a hundredth of a radius off the wall.  It fills the drum's cross-section up to a
    fill of ~0.9 of equal particles.
    """
    spacing = 2.0 * radius * LATTICE_SPACING
    row_height = spacing * math.sqrt(3.0) / 2.0
    reach = drum_radius - radius - 1e-2 * radius
    sites = []
    for row in range(int(2.0 * reach / row_height) + 1):
        y = -reach + row * row_height
        half = math.sqrt(max(reach * reach - y * y, 0.0))
        shift = 0.5 * spacing if row % 2 else 0.0
        first = -math.floor((half + shift) / spacing)
        for j in range(first, math.floor((half - shift) / spacing) + 1):
            x = j * spacing + shift
            if x * x + y * y <= reach * reach:
                sites.append((y, abs(x), x))
    sites.sort()
    return tuple((x, y) for y, _, x in sites)


def hexagonal_site_count(drum_radius: float, radius: float) -> int:
    """How many particles the start lattice (``hexagonal_sites``) holds."""
    return len(hexagonal_sites(drum_radius, radius))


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


def describe_laws(r: ResolvedScene) -> list[tuple[str, str]]:
    """Rows of ``describe`` for the contact laws: their resolved constants and time scales against dt."""
    rolling = "off" if r.rolling_friction == 0 else r.rolling_model
    rows = [("contact laws", f"normal {r.normal_law}, tangential {r.tangential_law}, rolling {rolling}")]
    if r.normal_law == "hertz":
        rows.append(("Hertz normal law", (
            f"k_h = {r.hertz_stiffness:.4g} N/m^1.5, dashpot alpha sqrt(m_eff k_h) h^0.25 with alpha = "
            f"{r.hertz_damping_factor:.4g} ({r.hertz_damping_wall:.4g} / {r.hertz_damping_pair:.4g} N s/m^1.25 wall "
            f"/ pair); at the largest expected impact speed {r.impact_speed_max:.3g} m/s: t_c = "
            f"{r.contact_time_wall:.4g} / {r.contact_time_pair:.4g} s, largest overlap "
            f"{r.limits['hertz_overlap_wall']:.3g} / {r.limits['hertz_overlap_pair']:.3g} m; "
            f"dt = t_c,min / {r.limits['contact_time_min'] / r.dt:.1f} (t_c grows as v^-0.2 at slower impacts)")))
    if r.tangential_law == "spring":
        period_wall = 2.0 * math.pi * math.sqrt(r.tangential_mass_wall / r.tangential_stiffness)
        period_pair = 2.0 * math.pi * math.sqrt(r.tangential_mass_pair / r.tangential_stiffness)
        shortest = period_pair if r.count > 1 else period_wall
        rows.append(("tangential spring", (
            f"k_t = {r.tangential_stiffness:.4g} N/m with dashpot gamma_s, sticking up to mu_w,static = "
            f"{r.wall_friction_static:g} / mu_static = {r.friction_static:g}, sliding at mu_w / mu; period "
            f"2 pi sqrt(m_t/k_t) wall / pair = {period_wall:.4g} / {period_pair:.4g} s = {shortest / r.dt:.0f} dt "
            f"(the shortest present)")))
    if r.rolling_friction > 0:
        inertia_wall = r.inertia + r.mass * r.radius**2
        text = (f"mu_r = {r.rolling_friction:g}, cap mu_r r_eff |f_n| (r_eff = r at the wall, r/2 for a pair); "
                f"C_r = {r.rolling_damping_wall:.4g} / {r.rolling_damping_pair:.4g} N m s/rad wall / pair "
                f"({r.rolling_damping:g} x critical of k_r = {r.rolling_stiffness_wall:.4g} / "
                f"{r.rolling_stiffness_pair:.4g} N m/rad)")
        if r.rolling_model == "epsd":
            period_wall = 2.0 * math.pi * math.sqrt(inertia_wall / r.rolling_stiffness_wall)
            period_pair = 2.0 * math.pi * math.sqrt(0.5 * inertia_wall / r.rolling_stiffness_pair)
            text += (f"; rolling spring period 2 pi sqrt(I_r/k_r) wall / pair = {period_wall:.4g} / "
                     f"{period_pair:.4g} s = {min(period_wall, period_pair) / r.dt:.0f} dt")
        else:
            text += "; below the cap the torque is C_r |w_rel| (continuous at w_rel = 0: it creeps at M / C_r)"
        rows.append((f"rolling ({r.rolling_model})", text))
        rows.append(("stability limit (rolling)", (
            f"dt <= {r.limits['dt_stability_rolling']:.4g} s for {contact_assumption(r.count, r.friction)['normal']}: "
            f"fastest rolling mode omega0^2 = {r.limits['rolling_mode_omega0_sq']:.4g} 1/s^2, damping "
            f"{r.limits['rolling_mode_rate']:.4g} 1/s")))
    if r.wall_speed_at != "contact":
        rows.append(("wall speed", (
            f"Omega x {r.wall_speed_radius:.4g} m, at the particle centre's radius R = (D - d)/2 (wall_speed_at: "
            f"{r.wall_speed_at}): a particle riding with the wall orbits at Omega, not Omega D/(2R) = "
            f"{r.drum_radius / r.wall_speed_radius:.4g} Omega")))
    return rows


def describe_sizes(r: ResolvedScene) -> list[tuple[str, str]]:
    """The size distribution's row of ``describe`` (none if monodisperse)."""
    if r.size_distribution is None:
        return []
    what = (f"d uniform in [{2 * r.radius_min:.4g}, {2 * r.radius_max:.4g}] m" if r.size_distribution == "uniform"
            else f"ln d normal about ln {2 * r.radius:g} m, sd {r.size_spread:g}, cut to "
                 f"[{2 * r.radius_min:.4g}, {2 * r.radius_max:.4g}] m")
    radii = r.particle_radii
    return [("size distribution", f"{what} (seed {r.size_seed}); drawn: d from {2 * radii.min():.4g} to "
                                  f"{2 * radii.max():.4g} m, mean {2 * radii.mean():.4g} m; the dashpots scale "
                                  "with sqrt(m_eff) (one e_n for every contact), dt and the limits are the "
                                  "smallest particle's, the neighbour list's reach the largest's")]


def describe(resolved: ResolvedScene) -> list[tuple[str, str]]:
    """Rows (quantity, value) for ``drumsweep check``."""
    r = resolved
    assumed = contact_assumption(r.count, r.friction)
    rows = [
        ("particles", (f"fill {r.fill:g}: " if r.fill is not None else "")
         + f"N = {r.count} {'rotating' if r.rotating else 'non-rotating'} {r.shape}s, "
                      f"d = {2 * r.radius:g} m, m = {r.mass:.4g} kg, I = {r.inertia:.4g} kg m^2"),
        *describe_sizes(r),
        ("drum", f"D = {r.drum_diameter:g} m, Omega = {r.omega:g} rad/s (wall speed {r.wall_speed:.4g} m/s), "
                 + describe_profile(r)),
        ("centre radius R", f"{r.centre_radius:g} m; sqrt(g/R) = {math.sqrt(r.gravity / r.centre_radius):.4g} rad/s"
         if r.gravity > 0 else f"{r.centre_radius:g} m"),
        ("contact", f"k_n = {r.stiffness:g} N/m, e_n = {r.restitution:g}, mu_w = {r.wall_friction:g}, "
                    f"mu = {r.friction:g}, clamp f_n >= 0: {r.clamp_normal_force}"),
        ("gamma_n wall / pair", f"{r.damping_wall:.4g} / {r.damping_pair:.4g} N s/m"
         + (" (of the linear law; not used under normal: hertz)" if r.normal_law == "hertz" else "")),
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
                                         f"gamma_s/m = {r.limits['tangential_mode_rate']:.4g} 1/s"
                                         + (f", with the spring omega0^2 = "
                                            f"{r.limits['tangential_mode_omega0_sq']:.4g} 1/s^2"
                                            if r.tangential_law == "spring" else "")),
        *describe_laws(r),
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
