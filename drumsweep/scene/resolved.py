"""The resolved scene: every number a run needs, frozen and typed, its serialisation and its run id."""
from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from ..bed import BED_CRITERIA_VERSION, is_bed
from ..config import renamed_fields
from ..lifters import LifterShape
from ..result import plain
from .contact import effective_modulus, mindlin_damping_scale, mindlin_ratio, tangential_mass
from .sizes import MASS_EXPONENT, size_bounds, size_factors

#: Bumped when a change alters simulation results; part of every run id.
MODEL_VERSION = 2  # 2: final held state (state, undecided, extension), drum angle windows, drum profiles
#: The rules by which a run whose drum ramps is stopped and decided, in the run id of such runs
#: only (a drum at constant Omega keeps its id): 2: no centrifugal early stop until the drum has
#: turned a window and a hold at its final speed.
RAMP_RULES_VERSION = 2

#: Fields renamed since model version 2 -> the name run files written before carry.
RENAMED: dict[str, str] = renamed_fields()

#: The keys ``ResolvedScene.law_constants`` adds to the "contact" group -> their fields.
LAW_FIELDS: dict[str, str] = {
    "normal": "normal_law", "hertz_stiffness": "hertz_stiffness", "hertz_damping_factor": "hertz_damping_factor",
    "impact_speed_max": "impact_speed_max", "tangential": "tangential_law",
    "tangential_stiffness": "tangential_stiffness", "wall_friction_static": "wall_friction_static",
    "friction_static": "friction_static", "rolling_model": "rolling_model", "rolling_friction": "rolling_friction",
    "rolling_damping": "rolling_damping", "rolling_stiffness_wall": "rolling_stiffness_wall",
    "rolling_stiffness_pair": "rolling_stiffness_pair", "rolling_damping_wall": "rolling_damping_wall",
    "rolling_damping_pair": "rolling_damping_pair", "wall_speed_at": "wall_speed_at",
    "youngs_modulus": "youngs_modulus", "poisson_ratio": "poisson_ratio",
    "tangential_damping_pair": "tangential_damping_pair", "tangential_damping_ratio": "tangential_damping_ratio",
    "slip_rule": "slip_rule", "friction_cap": "friction_cap",
}

#: From this many particles on the neighbour list is built from a cell list (O(N)) rather
#: than by testing all pairs (O(N^2)), which is faster below it (scripts/bench_beds.py).
CELL_LIST_MIN_COUNT = 150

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
    tangential_damping: float  # gamma_s [N s/m] (of a wall contact; Mindlin's: its largest, see ``_shear_constants``)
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
    hertz_stiffness: float = 0.0  # k_h [N/m^1.5] (from E and nu: the reference particle's wall contact's)
    youngs_modulus: float = 0.0  # E [Pa] (0: k_h is hertz_stiffness for every contact)
    poisson_ratio: float = 0.0  # nu
    hertz_damping_factor: float = 0.0  # alpha: gamma(h) = alpha sqrt(m_eff k_h) h^0.25
    impact_speed_max: float = 0.0  # the largest impact speed expected (Hertz contact time, limits) [m/s]
    tangential_stiffness: float = 0.0  # k_t [N/m] (0 under Mindlin's spring, whose k_t is per contact)
    tangential_damping_pair: float = 0.0  # gamma_s of a pair contact under the spring law [N s/m]
    tangential_damping_ratio: float = 0.0  # zeta_t of the spring's dashpot (0 when gamma_s is given)
    slip_rule: str = "spring"  # or "spring_and_dashpot": what the spring keeps on slip
    wall_friction_static: float = 0.0
    friction_static: float = 0.0
    rolling_friction: float = 0.0  # mu_r
    rolling_damping: float = 0.0  # C_r / (2 sqrt(I_r k_r))
    rolling_stiffness_wall: float = 0.0  # k_r [N m/rad]
    rolling_stiffness_pair: float = 0.0
    rolling_damping_wall: float = 0.0  # C_r [N m s/rad]
    rolling_damping_pair: float = 0.0
    friction_cap: str = "absolute"  # or "compressive": the shear and rolling caps take max(f_n, 0)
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
    # Omega stays at omega_start this long before the spin-up ramp [s] (drum.hold_time)
    hold_time: float = 0.0
    # lifter bars on the shell (drum.lifters; count 0: a smooth shell)
    lifter_count: int = 0
    lifter_height: float = 0.0  # H [m]
    lifter_width: float = 0.0  # w, the top's width [m]
    lifter_face_angle: float = 0.0  # alpha, from the radial [rad]
    # the shell's meter (outcome.power; None: on for beds and lifted shells) and the start of its
    # observation window (outcome.power_from [s]; None: see ``observation_start``)
    power: bool | None = None
    power_from: float | None = None

    @property
    def lifted(self) -> bool:
        """Whether the shell has lifters (drum.lifters with a height > 0)."""
        return self.lifter_count > 0 and self.lifter_height > 0.0

    @property
    def lifters(self) -> LifterShape | None:
        """The lifters' shape (None for a smooth shell)."""
        if not self.lifted:
            return None
        return LifterShape(self.lifter_count, self.lifter_height, self.lifter_width, self.lifter_face_angle,
                           self.drum_radius)

    @property
    def metered(self) -> bool:
        """Whether the run measures the shell's torque and power and the energy and torque balances
        (outcome.power; by default beds and lifted shells)."""
        return self.power if self.power is not None else (is_bed(self) or self.lifted)

    @property
    def observation_start(self) -> float:
        """Where the meter's observation window opens [s]: outcome.power_from, or half of time.end, but not
        before the drum's ramps end (the window runs from there to the run's end)."""
        if self.power_from is not None:
            return self.power_from
        return max(0.5 * self.end_time, self.ramp_end)

    @property
    def critical_omega(self) -> float:
        """The classical critical speed sqrt(g / R), R = (D - d)/2 [rad/s] (nan without gravity)."""
        return math.sqrt(self.gravity / self.centre_radius) if self.gravity > 0 else math.nan

    @property
    def fraction_of_critical(self) -> float:
        """Omega / sqrt(g / R) of the plateau."""
        return self.omega / self.critical_omega if self.gravity > 0 else math.nan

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
        return self.hold_time + self.spin_up_time + self.spin_down_time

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
    def hertz_modulus(self) -> float:
        """4/3 E* of the Hertz law from E and nu [Pa]: k_h = this sqrt(R_eff) per contact (0 without E)."""
        if self.youngs_modulus == 0.0:
            return 0.0
        return 4.0 / 3.0 * effective_modulus(self.youngs_modulus, self.poisson_ratio)

    @property
    def hertz_stiffness_pair(self) -> float:
        """k_h of a pair of reference particles [N/m^1.5]: 4/3 E* sqrt(r/2) from E and nu, else hertz_stiffness."""
        if self.youngs_modulus == 0.0:
            return self.hertz_stiffness
        return self.hertz_modulus * math.sqrt(0.5 * self.radius)

    @property
    def hertz_damping_wall(self) -> float:
        """The Hertz dashpot's prefactor alpha sqrt(m k_h) of a wall contact [N s/m^1.25]."""
        return self.hertz_damping_factor * math.sqrt(self.mass * self.hertz_stiffness)

    @property
    def hertz_damping_pair(self) -> float:
        """alpha sqrt(m/2 k_h) of a pair contact [N s/m^1.25]."""
        return self.hertz_damping_factor * math.sqrt(0.5 * self.mass * self.hertz_stiffness_pair)

    @property
    def mindlin(self) -> bool:
        """Whether the tangential spring is Mindlin's (spring law, k_h from E and nu)."""
        return self.tangential_law == "spring" and self.youngs_modulus > 0.0

    @property
    def mindlin_ratio(self) -> float:
        """k_t / (k_h sqrt h) = 3 (1 - nu) / (2 - nu) of Mindlin's spring."""
        return mindlin_ratio(self.poisson_ratio)

    @property
    def mindlin_damping_scale(self) -> float:
        """Mindlin's dashpot over the Hertz one, gamma_t / (alpha sqrt(m_eff k_h) h^0.25), from zeta_t."""
        share = tangential_mass(self.mass, self.inertia, self.radius, self.rotating) / self.mass
        return mindlin_damping_scale(self.tangential_damping_ratio, self.hertz_damping_factor, share,
                                     self.poisson_ratio)

    def law_constants(self) -> dict[str, Any]:
        """The law names and the constants the chosen laws use, and the wall speed's radius if not the
        contact point's (none of it for the default laws)."""
        out: dict[str, Any] = {}
        if self.normal_law != "linear":
            out.update(normal=self.normal_law, hertz_stiffness=self.hertz_stiffness,
                       hertz_damping_factor=self.hertz_damping_factor, impact_speed_max=self.impact_speed_max)
            if self.youngs_modulus > 0.0:
                out.update(youngs_modulus=self.youngs_modulus, poisson_ratio=self.poisson_ratio)
        if self.tangential_law != "viscous":
            out.update(tangential=self.tangential_law, tangential_stiffness=self.tangential_stiffness,
                       wall_friction_static=self.wall_friction_static, friction_static=self.friction_static,
                       tangential_damping_pair=self.tangential_damping_pair,
                       tangential_damping_ratio=self.tangential_damping_ratio, slip_rule=self.slip_rule)
        if self.rolling_friction > 0.0:
            out.update(rolling_model=self.rolling_model, rolling_friction=self.rolling_friction,
                       rolling_damping_wall=self.rolling_damping_wall, rolling_damping_pair=self.rolling_damping_pair)
            if self.rolling_model == "epsd":  # constant_torque's C_r comes from dt alone
                out.update(rolling_damping=self.rolling_damping, rolling_stiffness_wall=self.rolling_stiffness_wall,
                           rolling_stiffness_pair=self.rolling_stiffness_pair)
        if not self.paper_laws or self.friction_cap != "absolute":
            out.update(friction_cap=self.friction_cap)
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
        if self.ramp_end > 0:  # likewise: only runs whose drum ramps are stopped by the ramp rules
            out["outcome"]["ramp_rules"] = RAMP_RULES_VERSION
        if self.size_distribution is not None:  # likewise only with a distribution
            out["particles"]["size_distribution"] = {"kind": self.size_distribution, "spread": self.size_spread,
                                                     "seed": self.size_seed}
        if self.hold_time > 0:  # likewise only with a hold
            out["drum"]["hold_time"] = self.hold_time
        if self.lifted:  # likewise only with lifters
            out["drum"]["lifters"] = {"count": self.lifter_count, "height": self.lifter_height,
                                      "width": self.lifter_width, "face_angle": self.lifter_face_angle}
        for key in ("power", "power_from"):  # likewise only when chosen
            if getattr(self, key) is not None:
                out["outcome"][key] = getattr(self, key)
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
        if "hold_time" in data["drum"]:  # stored only with a hold
            values["hold_time"] = data["drum"]["hold_time"]
        if "lifters" in data["drum"]:  # stored only with lifters
            lifters = data["drum"]["lifters"]
            values.update(lifter_count=lifters["count"], lifter_height=lifters["height"],
                          lifter_width=lifters["width"], lifter_face_angle=lifters["face_angle"])
        for key in ("power", "power_from"):  # stored only when chosen
            if key in data["outcome"]:
                values[key] = data["outcome"][key]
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
