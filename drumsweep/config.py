"""The YAML config: schema, loading and error messages.

A config is pure data.  ``load_config(path)`` reads YAML with ``yaml.safe_load`` and
validates it against the pydantic models below; every model forbids unknown keys, so a
typo is an error that names the dotted key.  Units are SI (m, kg, s, N, rad, rad/s) and
are given in each field's description.  Nothing here runs anything: ``drumsweep.scene``
turns a validated ``Scene`` into the numbers a kernel needs.

Shape::

    name: fig3a-critical-omega
    scene:
      drum:      {diameter: 0.10, omega: 20.0}
      particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
      contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
      time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
    sweep:  {kind: critical_omega, ...}     # optional
"""
from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    AliasChoices,
    BaseModel,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    field_validator,
    model_validator,
)

_ABSENT = object()


class ConfigError(Exception):
    """Bad input: the message is one line per problem, each naming the key or file."""


#: Most runs one sweep may ask for in a round (a grid's points, a first round's runs): beyond it
#: planning alone would take minutes and its tables gigabytes.  Also the longest range.
MAX_SWEEP_RUNS = 100_000
#: Most bytes a run may keep per sample over its whole length (``outcome.OutcomeRecorder``: the
#: time and the mean angle of every sample, ``BYTES_PER_SAMPLE``, whatever N): beyond it a run
#: would die of memory instead of being refused.
MAX_SAMPLE_BYTES = 4.0e9
#: Bytes a run keeps of each sample to its end.
BYTES_PER_SAMPLE = 16


class _Model(BaseModel):
    # allow_inf_nan=False: a NaN or an infinity in any float field is refused here, naming the
    # key, instead of failing deep in the resolution or the kernel
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


# --------------------------------------------------------------------------- scene
def _one_of(data: Any, key: str, default: str, both: str, neither: str) -> Any:
    """A model's raw ``data`` with ``key`` given in place of ``default`` (a key with a default value, which it
    then clears); ``both`` and ``neither`` are the messages refusing both given or neither."""
    if not isinstance(data, Mapping):
        return data
    value, other = data.get(key), data.get(default, _ABSENT)
    if value is not None and other is _ABSENT:
        return {**data, default: None}
    if value is not None and other is not None:
        raise ValueError(both)
    if value is None and other is None:
        raise ValueError(neither)
    return data


class Lifters(_Model):
    count: int = Field(ge=1, le=360, description="number of lifter bars, evenly spaced round the shell")
    height: float = Field(ge=0, le=1.0e3, description="their height H inward from the shell [m]; 0 = a smooth "
                          "shell (no lifters)")
    width: float = Field(gt=0, le=1.0e3, description="the width w of their top, the face that points at the axis "
                         "[m]")
    face_angle_deg: float = Field(0.0, ge=0, lt=80, description="the angle alpha of each face from the radial "
                                  "direction [deg]: the faces lean out from the top's corners down to the shell, "
                                  "so the base is wider than the top (0 = radial faces, a rectangular bar)")


class Drum(_Model):
    diameter: float = Field(0.10, gt=0, le=1.0e3, description="inner drum diameter D [m]")
    omega: float | None = Field(20.0, ge=-1.0e6, le=1.0e6,
                                description="drum angular velocity Omega [rad/s]; > 0 turns counter-clockwise; "
                                "null when fraction_of_critical gives it (give one of them)")
    fraction_of_critical: float | None = Field(
        None, ge=-1.0e3, le=1.0e3, description="Omega as a fraction of the classical critical speed: Omega = "
        "fraction x sqrt(g / R), R = (D - d) / 2 (an alternative to omega: give one of them; needs gravity > 0)")
    lifters: Lifters | None = Field(
        None, description="null: a smooth shell; else lifter bars on the shell that turn with it ({count, height, "
        "width, face_angle_deg}): the particles' contacts with their faces and corners follow the wall's laws")
    spin_up_time: float = Field(
        0.0, ge=0, le=1.0e9,
        description="time over which Omega ramps linearly from omega_start to omega [s]; 0 = impulsive start"
    )
    omega_start: float = Field(
        0.0, ge=-1.0e6, le=1.0e6, description="Omega at t = 0 of a ramp (spin_up_time or spin_down_time > 0) [rad/s]"
    )
    spin_down_time: float = Field(
        0.0, ge=0, le=1.0e9, description="after the spin-up, Omega ramps linearly from omega back to omega_start "
        "over this time and stays there [s]; 0 = no ramp down"
    )
    hold_time: float = Field(
        0.0, ge=0, le=1.0e9, description="Omega stays at omega_start this long before the spin-up ramp begins [s] "
        "(a spin-down protocol forms the centrifugal state at its start speed first); 0 = no hold"
    )

    @model_validator(mode="before")
    @classmethod
    def _omega_or_fraction(cls, data: Any) -> Any:
        """A fraction of critical replaces the default omega; both given is refused."""
        return _one_of(data, "fraction_of_critical", "omega",
                       "drum.fraction_of_critical: give omega or fraction_of_critical, not both (remove one of them)",
                       "drum.omega: give a drum speed, or a fraction_of_critical instead")

    @model_validator(mode="after")
    def _start_needs_ramp(self) -> Drum:
        if self.omega_start != 0 and self.spin_up_time == 0 and self.spin_down_time == 0 and self.hold_time == 0:
            raise ValueError("drum.omega_start: only used by a ramp; set spin_up_time, spin_down_time or "
                             "hold_time > 0, or remove omega_start")
        return self


class SizeDistribution(_Model):
    kind: Literal["uniform", "lognormal"] = Field(
        description="uniform: d uniform in [diameter (1 - spread), diameter (1 + spread)]; lognormal: ln d normal "
        "about ln diameter (the median) with standard deviation spread, cut at 2 spread either side"
    )
    spread: float = Field(
        gt=0, le=0.5, description="uniform: the half-width relative to diameter, in (0, 0.5]; lognormal: the "
        "standard deviation of ln d, in (0, 0.25]"
    )
    seed: int = Field(0, ge=0, le=2**63 - 1, description="random seed of the particles' diameters")

    @model_validator(mode="after")
    def _lognormal_spread(self) -> SizeDistribution:
        if self.kind == "lognormal" and self.spread > 0.25:
            raise ValueError(f"spread: {self.spread:g} is too wide for a lognormal (at most 0.25: the largest "
                             "particle at most e = 2.7 times the smallest)")
        return self


class Particles(_Model):
    count: int | None = Field(
        1, ge=1, le=10_000_000,
        description="number of particles N; null when fill gives it (exactly one of count and fill)"
    )
    fill: float | None = Field(
        None, gt=0, le=0.7, description="filling degree: the fraction of the drum's cross-section the settled bed "
        "occupies, in (0, 0.7]; N = round(fill x packing fraction x (D/d)^2) particles are placed on a "
        "hexagonal lattice and settled (an alternative to count: give one of them)"
    )
    diameter: float = Field(
        0.01, ge=1.0e-9, le=1.0e3, description="particle diameter d [m] (with a size_distribution: its centre)"
    )
    size_distribution: SizeDistribution | None = Field(
        None, description="null: every particle has the diameter; else the particles' diameters are drawn from "
        "this distribution (N > 1, no rolling_friction)"
    )
    density: float = Field(2500.0, ge=1.0e-6, le=1.0e6, description="material density rho [kg/m^3]")
    rotating: bool = Field(
        False, description="true: translation + spin; false: translation only (the paper's glued-spheres particle)"
    )
    shape: Literal["sphere", "disk"] = Field(
        "sphere", description="sphere: m = rho 4/3 pi r^3, I = 2/5 m r^2; disk (per metre of length): "
        "m = rho pi r^2, I = 1/2 m r^2"
    )

    @model_validator(mode="before")
    @classmethod
    def _count_or_fill(cls, data: Any) -> Any:
        """A fill replaces the default count; both given (or neither) is refused."""
        return _one_of(data, "fill", "count", "particles: give count or fill, not both (remove one of them)",
                       "particles.count: give a number of particles, or a fill instead")

    @property
    def is_bed(self) -> bool:
        """Whether the particles are given as a filling degree (a bed) rather than a count."""
        return self.fill is not None


class Contact(_Model):
    stiffness: float = Field(1.0e4, ge=1.0e-6, le=1.0e12, description="normal spring constant k_n [N/m]")
    restitution: float = Field(0.9, gt=0, le=1, description="normal restitution coefficient e_n, in (0, 1]")
    wall_friction: float = Field(0.47, ge=0, le=1.0e6, description="particle-wall Coulomb friction coefficient mu_w")
    friction: float = Field(0.0, ge=0, le=1.0e6, description="particle-particle Coulomb friction coefficient mu")
    tangential_damping: float | None = Field(
        None,
        ge=1.0e-12,
        le=1.0e12,
        description="viscous shear coefficient gamma_s [N s/m]; null = 5 m_t / t_c (m_t the tangential mass "
        "of a wall contact, t_c its contact time; under normal: hertz the contact time of a 1 m/s impact), which "
        "makes sticking Coulomb-limited and stays far below the stability limit; tangential: spring: the dashpot "
        "of its spring, null = tangential_damping_ratio's",
    )
    clamp_normal_force: bool = Field(
        False, description="clamp f_n = k_n h + gamma_n dh/dt at 0 (no dashpot pull at separation); paper: false"
    )
    friction_cap: Literal["absolute", "compressive"] | None = Field(
        None, description="the normal load that caps the shear and rolling forces: absolute = mu |f_n| (the "
        "paper's: friction also while the dashpot pulls, f_n < 0); compressive = mu max(f_n, 0) (no friction in "
        "tension); null = absolute under the paper's laws (linear, viscous, no rolling friction), compressive "
        "under any other"
    )
    normal: Literal["linear", "hertz"] = Field(
        "linear", description="normal law: linear = k_n h + gamma_n dh/dt (the paper); hertz = k_h h^1.5 + a "
        "dashpot gamma(h) = alpha sqrt(m_eff k_h) h^0.25 whose alpha gives restitution e_n at every impact speed"
    )
    hertz_stiffness: float | None = Field(
        None, gt=0, description="Hertz spring constant k_h [N/m^1.5] of normal: hertz, one for every contact; "
        "null = 5.7e5, which gives the default sphere (d = 1 cm, rho = 2500) hitting the wall at 1 m/s the contact "
        "time of the linear default (k_n = 1e4 N/m, e_n = 0.9), unless youngs_modulus and poisson_ratio give k_h "
        "per contact instead"
    )
    youngs_modulus: float | None = Field(
        None, gt=0, le=1.0e15, description="Young's modulus E [Pa] of normal: hertz (with poisson_ratio; instead of "
        "hertz_stiffness): k_h = 4/3 E* sqrt(R_eff) per contact, E* = E / (2 (1 - nu^2)), the wall of the same "
        "material as the particles, R_eff = r R_drum / (R_drum - r) at the wall and r_i r_j / (r_i + r_j) for a "
        "pair; with tangential: spring, Mindlin's k_t = 8 G* sqrt(R_eff h) per contact"
    )
    poisson_ratio: float | None = Field(
        None, ge=0, lt=0.5, description="Poisson's ratio nu of normal: hertz with youngs_modulus, in [0, 0.5): "
        "E* = E / (2 (1 - nu^2)), G* = G / (2 (2 - nu)), G = E / (2 (1 + nu))"
    )
    tangential: Literal["viscous", "spring"] = Field(
        "viscous", description="tangential law: viscous = -sign(v) min(gamma_s |v|, mu f_n) (the paper; creeps "
        "under any load); spring = Cundall-Strack spring k_t plus dashpot gamma_s per contact, sticking up to "
        "mu_static f_n and sliding at mu f_n"
    )
    tangential_stiffness: float | None = Field(
        None, gt=0, description="tangential spring k_t [N/m] of tangential: spring; null = 2/7 k_n (k_n: the "
        "linear law's stiffness, also under normal: hertz with hertz_stiffness; with youngs_modulus k_t is "
        "Mindlin's, per contact)"
    )
    tangential_damping_ratio: float | None = Field(
        None, ge=0, le=10, description="damping ratio zeta_t of the dashpot of tangential: spring, which is then "
        "2 zeta_t sqrt(m_t k_t) per contact (m_t the contact's tangential mass; Mindlin's k_t grows with the "
        "contact, and so does the dashpot); null = the normal law's ratio beta / omega0 = -ln e_n / sqrt(pi^2 + "
        "ln^2 e_n) (0.0335 for e_n = 0.9); tangential_damping, a constant gamma_s, replaces it"
    )
    slip_rule: Literal["spring", "spring_and_dashpot"] | None = Field(
        None, description="what tangential: spring keeps of its spring when the contact slips: spring = the spring "
        "alone carries the Coulomb cap (xi = -F_cap / k_t); spring_and_dashpot = spring and dashpot together do "
        "(xi = -(F_cap + gamma_s v_t) / k_t: LAMMPS's linear_history and mindlin, Luding 2008), whose spring "
        "pushes along the slip once gamma_s |v_t| exceeds the cap; null = spring"
    )
    wall_friction_static: float | None = Field(
        None, ge=0, description="static particle-wall friction mu_w,static of tangential: spring; null = "
        "wall_friction; must be >= wall_friction"
    )
    friction_static: float | None = Field(
        None, ge=0, description="static particle-particle friction mu_static of tangential: spring; null = "
        "friction; must be >= friction"
    )
    wall_speed_at: Literal["contact", "centre"] = Field(
        "contact", description="where the wall's speed is taken: contact = at the contact point, Omega D/2 "
        "(a particle riding with the wall orbits at Omega D/(2R)); centre = at the particle centre's radius, "
        "Omega R (it orbits at Omega): what the paper's results imply (its particle sticks at dphi/dt = Omega)"
    )
    rolling_friction: float = Field(
        0.0, ge=0, description="rolling friction mu_r (dimensionless): the rolling torque is capped at "
        "mu_r r_eff f_n (r_eff = r at the wall, r/2 for a pair); 0 = off, else at least 1e-6; needs "
        "particles.rotating"
    )
    rolling_model: Literal["epsd", "constant_torque"] = Field(
        "epsd", description="rolling resistance (Ai et al. 2011): epsd = model C, a rolling spring k_r = 2.25 "
        "k_n mu_r^2 r_eff^2 plus dashpot, capped at mu_r r_eff f_n (holds a static load); constant_torque = "
        "model A, at most mu_r r_eff f_n, below it the torque that stops the relative rolling within one step "
        "(holds a static load without a spring, no creep, no chatter)"
    )
    rolling_damping: float = Field(
        0.3, ge=0, description="rolling dashpot C_r of epsd as a fraction of critical, 2 sqrt(I_r k_r) (I_r: the "
        "moment of inertia about the contact point, halved for a pair): damping while below the cap; unused by "
        "constant_torque"
    )

    @model_validator(mode="after")
    def _static_at_least_dynamic(self) -> Contact:
        for static, dynamic in (("wall_friction_static", "wall_friction"), ("friction_static", "friction")):
            value = getattr(self, static)
            if value is not None and value < getattr(self, dynamic):
                raise ValueError(f"contact.{static}: {value:g} is below {dynamic} = {getattr(self, dynamic):g}; "
                                 f"a static friction must be >= the dynamic one (or null = equal)")
        if self.tangential != "spring":
            for key in ("tangential_stiffness", "wall_friction_static", "friction_static", "tangential_damping_ratio",
                        "slip_rule"):
                if getattr(self, key) is not None:
                    raise ValueError(f"contact.{key}: only used by tangential: spring; set tangential: spring "
                                     f"or remove {key}")
        if self.tangential_damping is not None and self.tangential_damping_ratio is not None:
            raise ValueError("contact.tangential_damping: give tangential_damping (a constant gamma_s) or "
                             "tangential_damping_ratio, not both (remove one)")
        self._check_material()
        return self

    def _check_material(self) -> None:
        """E and nu come together, under the Hertz law, instead of k_h; Mindlin's spring and dashpot then
        follow from them and the contact."""
        material = [key for key in ("youngs_modulus", "poisson_ratio") if getattr(self, key) is not None]
        if not material:
            return
        if len(material) == 1:
            other = "poisson_ratio" if material[0] == "youngs_modulus" else "youngs_modulus"
            raise ValueError(f"contact.{material[0]}: needs contact.{other} too (E and nu give k_h per contact); "
                             f"set {other} or remove {material[0]}")
        if self.normal != "hertz":
            raise ValueError("contact.youngs_modulus: only used by normal: hertz; set normal: hertz or remove "
                             "youngs_modulus and poisson_ratio")
        if self.hertz_stiffness is not None:
            raise ValueError("contact.hertz_stiffness: give hertz_stiffness (one k_h for every contact) or "
                             "youngs_modulus and poisson_ratio (k_h per contact), not both; remove one")
        if self.tangential == "spring":
            for key, why in (("tangential_stiffness", "Mindlin's k_t = 8 G* sqrt(R_eff h) follows from E and nu"),
                             ("tangential_damping", "Mindlin's dashpot grows with its k_t; set "
                                                    "tangential_damping_ratio instead")):
                if getattr(self, key) is not None:
                    raise ValueError(f"contact.{key}: not used with youngs_modulus ({why}); remove {key}")


class Time(_Model):
    end: float = Field(10.0, gt=0, description="simulated time after the drum starts [s]")
    steps_per_contact: float = Field(50.0, gt=0, le=1.0e6,
                                     description="dt = t_c / steps_per_contact for the stiffest contact")
    dt: float | None = Field(None, ge=1.0e-15, description="explicit time step [s]; overrides steps_per_contact")
    sample_interval: float = Field(1.0e-3, gt=0,
                                   description="observation interval [s]: outcomes and trajectory samples")
    settle_time: float | None = Field(
        None, ge=0, le=1.0e6,
        description="for N > 1: settling under gravity with the drum at rest before t = 0, at most [s]; it ends "
                    "once the pile is at rest; null: 0.5 s, or 2 s under the tangential spring law, whose pile "
                    "settles until its static friction holds it (at rest to 1e-9 m/s)")


#: Config keys renamed since (dotted, under the scene) -> their new name: the one table of
#: renames.  A config given to a command with an old key is refused naming the new one
#: (``Initial``); a stored one (sweep.yaml) is read through ``with_renamed_keys``; a run file's
#: resolved scene through ``renamed_fields``.
RENAMED_KEYS = {"initial.angular_velocity": "initial.orbital_rate"}


def renamed_fields() -> dict[str, str]:
    """``RENAMED_KEYS`` as the resolved scene's fields: new field -> the field run files written
    before the rename carry (a key ``group.name`` resolves to the field ``group_name``)."""
    return {new.replace(".", "_"): old.replace(".", "_") for old, new in RENAMED_KEYS.items()}


def with_renamed_keys(scene: dict[str, Any]) -> dict[str, Any]:
    """A copy of a stored, config-shaped scene mapping with its renamed keys under their new names."""
    out = {group: dict(values) if isinstance(values, dict) else values for group, values in scene.items()}
    for old, new in RENAMED_KEYS.items():
        (group, key), (_, new_key) = old.split("."), new.split(".")
        section = out.get(group)
        if isinstance(section, dict) and key in section:
            section[new_key] = section.pop(key)
    return out


class Initial(_Model):
    angle: float = Field(0.0, ge=-1.0e6, le=1.0e6,
                         description="one particle: start angle phi from the downward vertical [rad]")
    orbital_rate: float = Field(0.0, ge=-1.0e6, le=1.0e6,
                                description="one particle: start orbital rate dphi/dt [rad/s] (not its spin)")

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data: Any) -> Any:
        for old, new in RENAMED_KEYS.items():
            group, key = old.split(".")
            if group == "initial" and isinstance(data, dict) and key in data:
                raise ValueError(f"{key}: renamed {new.split('.')[1]} (the start dphi/dt; the run file's "
                                 "angular_velocity is the spin)")
        return data


class Outcome(_Model):
    window_revolutions: float = Field(
        2.0, gt=0, description="centrifugal state must hold over this many drum revolutions"
    )
    min_orbit_rate: float = Field(
        0.5,
        gt=0,
        description="centrifugal: every particle's orbital advance over the window >= this fraction of the drum's. "
        "0.5 (the ring criterion): every particle stays on the wall and makes full overturns with the drum; a "
        "ring of rotating particles that forms rolling along the wall (orbit rate 0.6-0.85) counts, and its N_c "
        "converges with the run length (docs/thresholds.md).  0.9 asks for riding with the wall (co-rotation; a stuck "
        "particle orbits at (D/2)/R = 1.11, a rigidly co-rotating ring at 1.0), which a rolling ring reaches only "
        "as its spin decays, over tens of seconds",
    )
    wall_gap_tolerance: float = Field(
        1.0e-4, ge=0, description="a particle counts as on the wall while its gap to the wall is <= this [m]"
    )
    free_flight_gap: float = Field(
        1.0e-3, gt=0, description="free flight: gap to the wall > this [m] with no contact at all"
    )
    hold_revolutions: float = Field(
        4.0, gt=0, description="the centrifugal state counts once it has held this many drum revolutions beyond "
        "its first window; a state that changed less than this ago is undecided"
    )
    drift_tolerance: float = Field(
        0.02, gt=0, description="a run failing only on the orbit rate, every particle on the wall, whose mean "
        "orbit rate / Omega rose by more than this over the last hold_revolutions is still changing (undecided)"
    )
    max_end_factor: float = Field(
        3.0, ge=1, description="a run undecided at time.end goes on until decided, at most to this multiple of "
        "time.end (1 = never; stop_reason says extended or cap)"
    )
    early_stop: bool = Field(True, description="stop once the outcome is decided (held centrifugal, or periodic)")
    periodic_cycles: int = Field(
        3, ge=1, le=1_000_000,
        description="periodic stop: this many successive cycles with equal extrema, all below 90 deg"
    )
    periodic_tolerance_deg: float = Field(0.01, gt=0, description="periodic stop: extrema agree within this [deg]")
    power: bool | None = Field(
        None, description="measure the shell's torque and power draw and the energy and torque balances over the "
        "observation window, in the kernel at every step (shell_torque_n_m, power_w, energy_balance_error, "
        "torque_balance_error); null = for beds and drums with lifters")
    power_from: float | None = Field(
        None, ge=0, description="the time the observation window of outcome.power opens [s] (it ends with the run); "
        "null = half of time.end, or the end of the drum's ramps if later")


class Scene(_Model):
    drum: Drum = Field(Drum(), description="the drum: diameter, speed Omega and its ramps")
    particles: Particles = Field(Particles(), description="the particles: count or fill, size, density, spin, shape")
    contact: Contact = Field(Contact(), description="the contact laws and their coefficients (wall and pair contacts)")
    time: Time = Field(Time(), description="simulated time, time step and sampling")
    initial: Initial = Field(Initial(), description="the start state of one particle (N = 1 only)")
    outcome: Outcome = Field(Outcome(), description="the rules that decide a run's state and when it stops early")
    gravity: float = Field(9.81, ge=0, le=1.0e6, description="gravitational acceleration g along -y [m/s^2]")
    seed: int = Field(1, ge=0, le=2**63 - 1, description="random seed for placing N > 1 particles")

    @model_validator(mode="after")
    def _particles_fit(self) -> Scene:
        if self.particles.diameter >= self.drum.diameter:
            raise ValueError(
                f"particles.diameter ({self.particles.diameter}) must be smaller than drum.diameter "
                f"({self.drum.diameter})"
            )
        self._samples_fit()
        if self.drum.fraction_of_critical is not None and self.gravity <= 0:
            raise ValueError("drum.fraction_of_critical: the critical speed sqrt(g / R) needs gravity > 0; give "
                             "drum.omega instead")
        if (self.particles.is_bed or self.particles.count > 1) and self.initial != Initial():
            raise ValueError(
                "initial: sets the start of one particle only; with particles.count > 1 (or a fill) the particles are "
                "placed from the seed and settled, so remove the initial block"
            )
        return self


    @property
    def drum_omega(self) -> float:
        """The drum's Omega [rad/s]: drum.omega, or drum.fraction_of_critical x sqrt(g / R), R = (D - d) / 2
        (d the particles' diameter, the centre of a size distribution)."""
        if self.drum.omega is not None:
            return self.drum.omega
        return self.drum.fraction_of_critical * math.sqrt(
            self.gravity / (0.5 * (self.drum.diameter - self.particles.diameter)))

    def _samples_fit(self) -> None:
        """Refuse a run whose samples (to the cap, or of the settling) are too many to keep
        ``BYTES_PER_SAMPLE`` of each; the sample count alone overflows nothing, the bytes do."""
        t = self.time
        samples = max(self.outcome.max_end_factor * t.end, t.settle_time or 0.0) / t.sample_interval
        needed = samples * BYTES_PER_SAMPLE
        if needed > MAX_SAMPLE_BYTES:
            raise ValueError(
                f"time.end: time.end / time.sample_interval gives {samples:.3g} samples "
                f"(x {self.outcome.max_end_factor:g} outcome.max_end_factor, or time.settle_time), "
                f"{needed / 1e9:.3g} GB kept to the run's end (at most {MAX_SAMPLE_BYTES / 1e9:g} GB); "
                "shorten time.end or lengthen time.sample_interval"
            )


# --------------------------------------------------------------------------- sweeps
class Range(_Model):
    start: float = Field(description="first value")
    stop: float = Field(description="last value (inclusive)")
    num: int = Field(ge=1, le=MAX_SWEEP_RUNS, description="number of evenly spaced values from start to stop "
                     "(1: start alone)")

    def values(self) -> list[float]:
        return linspace(self.start, self.stop, self.num)


Values = list[float] | Range


def value_list(values: Values) -> list[float]:
    """A sweep axis as a list: lists stay, {start, stop, num} ranges are expanded (inclusive)."""
    return list(values) if isinstance(values, list) else values.values()


class _OmegaInterval(_Model):
    """An Omega interval of a sweep: its subclasses give ``min`` and ``max``, min below max."""

    @model_validator(mode="after")
    def _ordered(self) -> _OmegaInterval:
        if self.min >= self.max:
            raise ValueError(f"omega.min ({self.min}) must be below omega.max ({self.max})")
        return self


class OmegaSearch(_OmegaInterval):
    min: float = Field(5.0, ge=0, le=1.0e6, description="lowest Omega searched [rad/s]")
    max: float = Field(80.0, gt=0, le=1.0e6, description="highest Omega searched (Omega_max) [rad/s]")
    # at least 1e-9: the midpoints are rounded to 12 decimals, so a finer bracket never closes
    tolerance: float = Field(0.25, ge=1.0e-9, description="bisection stops when the bracket is narrower [rad/s]")
    coarse_points: int = Field(16, ge=2, le=MAX_SWEEP_RUNS, description="points of the coarse scan over [min, max]")


class CountSearch(_Model):
    min: int = Field(2, ge=1, le=10_000_000, description="smallest N searched")
    max: int | None = Field(None, ge=1, le=10_000_000,
                            description="largest N searched; null = the ring capacity (28 for D/d = 10)")


class GridSweep(BaseModel):
    """``kind: grid`` plus one entry per dotted scene key, e.g. ``contact.wall_friction: [0.3, 0.5]``."""

    model_config = ConfigDict(extra="allow", frozen=True, allow_inf_nan=False)
    kind: Literal["grid"] = Field(description="grid: the cartesian product of the values of the dotted scene keys")

    def axes(self) -> dict[str, list]:
        return {key: _axis_values(key, raw) for key, raw in (self.model_extra or {}).items()}


#: The drive protocols a critical sweep knows by name.
PROTOCOL_KINDS = ("impulsive", "spin_up", "spin_down", "quasi_static")


class Protocol(_Model):
    """How each run's drum is driven to the run's Omega (``sweep.protocols``)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, populate_by_name=True)
    kind: Literal["impulsive", "spin_up", "spin_down", "quasi_static"] = Field(
        description="impulsive: the drum turns at Omega from t = 0; spin_up: from rest, Omega rises at rate to the "
        "run's Omega, then time.end of observation; spin_down: the drum first turns at from_omega for form_time "
        "(the centrifugal state must form there, or the run is undecided), then Omega falls at rate to the run's "
        "Omega, then time.end of observation; quasi_static: spin_up at rate, then at half of it, and so on until "
        "the threshold stops moving (the same point estimate and overlapping intervals at two successive rates), "
        "at most max_halvings times")
    rate: float | None = Field(
        None, gt=0, le=1.0e9, description="ramp rate |dOmega/dt| [rad/s^2]; null = 10 (spin_up, spin_down), the "
        "first rate of quasi_static: 20")
    from_omega: float | None = Field(
        None, validation_alias=AliasChoices("from", "from_omega"), gt=0, le=1.0e6,
        description="spin_down (key from or from_omega): Omega the state forms at first [rad/s]; null = the top of "
        "the sweep's omega range (critical_omega), 1.5 x the scene's Omega (critical_n)")
    form_time: float | None = Field(
        None, gt=0, le=1.0e9, description="spin_down: how long the drum turns at from_omega before the ramp [s]; "
        "null = time.end")
    max_halvings: int | None = Field(
        None, ge=1, le=20, description="quasi_static: the rate is halved at most this many times; null = 5 (from "
        "20 rad/s^2 down to 0.625)")

    @model_validator(mode="after")
    def _keys_of_the_kind(self) -> Protocol:
        used = {"impulsive": (), "spin_up": ("rate",), "spin_down": ("rate", "from_omega", "form_time"),
                "quasi_static": ("rate", "max_halvings")}[self.kind]
        for key in ("rate", "from_omega", "form_time", "max_halvings"):
            if key not in used and getattr(self, key) is not None:
                shown = "from" if key == "from_omega" else key
                raise ValueError(f"{shown}: not used by kind {self.kind}; remove it")
        return self


def _protocols(value: Any) -> Any:
    """``sweep.protocols``: a list of built-in names, or a mapping name -> protocol definition."""
    if value is None:
        return {"impulsive": Protocol(kind="impulsive")}
    if isinstance(value, str):
        value = [value]
    if isinstance(value, (list, tuple)):
        out = {}
        for name in value:
            if name not in PROTOCOL_KINDS:
                raise ValueError(f"{name!r} is not a protocol name: use {', '.join(PROTOCOL_KINDS)}, or a mapping "
                                 "name -> {kind, rate, ...} for protocols of your own")
            out[name] = Protocol(kind=name)
        if not out:
            raise ValueError("give at least one protocol, e.g. [impulsive]")
        return out
    if isinstance(value, dict):
        if not value:
            raise ValueError("give at least one protocol, e.g. [impulsive]")
        out = {}
        for name, spec in value.items():
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
                raise ValueError(f"{name!r}: a protocol's name is letters, digits, _ . - (it goes into the tables)")
            if isinstance(spec, Protocol):
                out[name] = spec
                continue
            if not isinstance(spec, dict):
                raise ValueError(f"{name}: give {{kind, ...}}, e.g. {{kind: spin_up, rate: 2.0}}")
            try:
                out[name] = Protocol.model_validate(spec)
            except ValidationError as err:
                problem = err.errors()[0]
                where = printed_loc(problem["loc"])
                message = problem["msg"].removeprefix("Value error, ")
                if problem["type"] == "extra_forbidden":
                    message = "unknown key: give kind and the keys of that kind (rate, from, form_time, max_halvings)"
                raise ValueError(f"{name}{'.' + where if where else ''}: {message}") from None
        return out
    raise ValueError("give a list of protocol names, e.g. [impulsive, quasi_static], or a mapping name -> {kind, ...}")


ProtocolsField = Field(
    None, validate_default=True,
    description="drive protocols: a list of names (impulsive, spin_up, spin_down, quasi_static) or a mapping "
    "name -> {kind, rate, from, form_time, max_halvings}; one curve per protocol in summary.csv (column protocol); "
    "null = [impulsive] (the drum at Omega from t = 0)")


class CriticalOmegaSweep(_Model):
    kind: Literal["critical_omega"] = Field(
        description="critical_omega: per wall friction (and fill), the lowest Omega at which a run ends centrifugal")
    wall_friction: Values = Field(description="mu_w values, list or {start, stop, num}")
    fill: Values | None = Field(
        None, description="beds: filling degrees (particles.fill), list or {start, stop, num}; the runs keep the "
        "scene's particles and centrifugal means the whole bed; null = one non-rotating particle"
    )
    omega: OmegaSearch = Field(OmegaSearch(), description="the Omega interval searched and the bisection's tolerance")
    lifter_height: Values | None = Field(
        None, description="lifter heights [m], list or {start, stop, num}: one curve per height, each run with the "
        "scene's drum.lifters at that height (0 = a smooth shell); needs drum.lifters in the scene; null = the "
        "scene's shell"
    )
    min_centrifuged_fraction: float | None = Field(
        None, gt=0, le=1, description="beds: a run counts as centrifugal when at least this fraction of the bed "
        "rides with the wall (its centrifuged_fraction); null = the form of motion's threshold for centrifuging "
        "(0.95); 1 = every particle"
    )
    protocols: dict[str, Protocol] = ProtocolsField

    _protocol_forms = field_validator("protocols", mode="before")(_protocols)

    @model_validator(mode="after")
    def _fraction_needs_beds(self) -> CriticalOmegaSweep:
        if self.min_centrifuged_fraction is not None and self.fill is None:
            raise ValueError("min_centrifuged_fraction applies to beds: give a fill axis, or drop the key")
        return self


class SeedPlan(_Model):
    """Adaptive seeds of a critical_n sweep: seeds 1..start at every N evaluated, then more,
    ``start`` at a time (fewer for the last batch), while the N's interval straddles
    success_fraction, up to seeds 1..max."""

    start: int = Field(ge=1, le=MAX_SWEEP_RUNS, description="seeds 1..start are run at every N evaluated")
    max: int = Field(ge=1, le=MAX_SWEEP_RUNS,
                     description="an N whose interval straddles success_fraction gets seeds up to 1..max")

    @model_validator(mode="after")
    def _ordered(self) -> SeedPlan:
        if self.max < self.start:
            raise ValueError(f"max ({self.max}) must be at least start ({self.start})")
        return self


_SEED_LIST = TypeAdapter(list[int])


class CriticalNSweep(_Model):
    kind: Literal["critical_n"] = Field(
        description="critical_n: per (friction, wall_friction), the smallest N whose seeds end centrifugal in at "
        "least success_fraction of the runs")
    wall_friction: Values = Field(description="mu_w values")
    friction: Values = Field([0.0], description="particle-particle mu values")
    count: CountSearch = Field(CountSearch(), description="the range of N searched")
    seeds: list[int] | SeedPlan = Field(
        [1, 2, 3],
        description="placement seeds: a list (every seed at every N) or {start, max} (seeds 1..start, more up to "
        "1..max only where the interval of the centrifugal fraction straddles success_fraction)",
    )
    success_fraction: float = Field(
        0.5, gt=0, le=1, description="N counts as centrifugal when at least this fraction of its seeds end centrifugal"
    )
    protocols: dict[str, Protocol] = ProtocolsField

    _protocol_forms = field_validator("protocols", mode="before")(_protocols)

    @field_validator("seeds", mode="before")
    @classmethod
    def _seed_forms(cls, value: Any) -> list[int] | SeedPlan:
        """Validate either form here: one message per problem naming the sub-key (the union
        alone would complain once per member)."""
        if isinstance(value, SeedPlan):
            return value
        if isinstance(value, dict):
            try:
                return SeedPlan.model_validate(value)
            except ValidationError as err:
                # a misspelt key explains the missing one: name it first
                problem = min(err.errors(), key=lambda p: p["type"] != "extra_forbidden")
                where = printed_loc(problem["loc"])
                if problem["type"] == "extra_forbidden":
                    raise ValueError(f"unknown key {where}: give {{start, max}}") from None
                if problem["type"] == "missing":
                    raise ValueError(f"{where} is missing: give {{start, max}}") from None
                message = problem["msg"].removeprefix("Value error, ")
                raise ValueError(f"{where}: {message}" if where else message) from None
        if isinstance(value, (list, tuple)):
            try:
                seeds = _SEED_LIST.validate_python(list(value))
            except ValidationError as err:
                problem = err.errors()[0]
                raise ValueError(f"entry {problem['loc'][0]}: {problem['msg']}") from None
            if not seeds:
                raise ValueError("give at least one seed")
            return seeds
        raise ValueError("give a list of seeds, e.g. [1, 2, 3], or {start, max}, e.g. {start: 5, max: 20}")


class HysteresisOmega(_OmegaInterval):
    min: float = Field(5.0, ge=0, le=1.0e6, description="Omega at the low end of the ramp [rad/s]")
    max: float = Field(25.0, gt=0, le=1.0e6, description="Omega at the high end of the ramp [rad/s]")
    rate: list[float] = Field([1.0], description="ramp rates |dOmega/dt| [rad/s^2], a number or a list; one run "
                              "per rate and wall friction")
    order: Literal["up_down", "down_up"] = Field(
        "up_down", description="up_down: start at min (an impulsive start from rest), ramp up to max and back; "
        "down_up: start at max, ramp down to min and back up"
    )

    @field_validator("rate", mode="before")
    @classmethod
    def _rates(cls, value: Any) -> Any:
        values = [value] if isinstance(value, (int, float)) and not isinstance(value, bool) else value
        if not isinstance(values, list) or not values:
            raise ValueError("give a rate [rad/s^2] or a list of rates")
        for rate in values:
            if isinstance(rate, bool) or not isinstance(rate, (int, float)):
                raise ValueError(f"{rate!r} is not a number [rad/s^2]")
            if not 0 < rate <= 1.0e9:  # also refuses NaN and infinities
                raise ValueError(f"every rate must be > 0 and at most 1e9 [rad/s^2], got {rate}")
        if len(values) > MAX_SWEEP_RUNS:
            raise ValueError(f"{len(values)} rates; give at most {MAX_SWEEP_RUNS}")
        return [float(rate) for rate in values]


class HysteresisSweep(_Model):
    kind: Literal["hysteresis"] = Field(
        description="hysteresis: per wall friction and ramp rate, one run whose drum ramps up and back down (or down "
        "and back up)")
    wall_friction: Values = Field(description="mu_w values, list or {start, stop, num}")
    omega: HysteresisOmega = Field(HysteresisOmega(), description="the ramp: its ends, rates and order")


Sweep = Annotated[GridSweep | CriticalOmegaSweep | CriticalNSweep | HysteresisSweep, Field(discriminator="kind")]


# --------------------------------------------------------------------------- calibration
class ParameterRange(_Model):
    """A continuous parameter to fit: the optimiser searches [min, max]."""

    min: float = Field(description="lower bound (in the key's unit)")
    max: float = Field(description="upper bound (in the key's unit)")

    @model_validator(mode="after")
    def _ordered(self) -> ParameterRange:
        if not (math.isfinite(self.min) and math.isfinite(self.max)):
            raise ValueError(f"min ({self.min}) and max ({self.max}) must be finite numbers")
        if self.min >= self.max:
            raise ValueError(f"min ({self.min}) must be below max ({self.max})")
        return self


class ParameterChoices(_Model):
    """A categorical parameter to fit: every choice is fitted, the best one kept."""

    choices: list[Any] = Field(min_length=1, description="the values to try, e.g. [viscous, spring]")


class Calibrate(_Model):
    """``calibrate:``: fit scene parameters so that runs reproduce a table of target values.

    The loss is sum_i w_i (simulated_i - observed_i)^2 over the target's rows: w_i = 1 /
    sigma_i^2 with the ``uncertainty`` column as sigma, or that column itself if it is named
    ``weight``, or 1 without one.  ``drumsweep.calibrate`` reads the target and runs the fit.
    """

    target: str = Field(description="CSV file, relative to the config file: one column per swept key "
                        "(a dotted scene key; wall_friction / friction for a critical sweep), the observe column "
                        "and optionally the uncertainty column")
    observe: str = Field(description="the fitted outcome: a results.csv column (e.g. mean_phi_deg), or omega_c / "
                         "n_c together with a critical_omega / critical_n sweep block")
    uncertainty: str | None = Field(
        None, description="optional target column: a standard deviation sigma (weight 1/sigma^2), or, if it is "
        "named weight, the weight itself; none = every point weighs 1")
    parameters: dict[str, ParameterRange | ParameterChoices] = Field(
        description="dotted scene key -> {min, max} (continuous) or {choices: [...]} (each choice fitted, the "
        "best kept)")
    max_evaluations: int = Field(40, ge=1, description="evaluations of the search, per combination of choices "
                                 "(the uncertainty estimate adds 2 per continuous parameter)")
    seed: int = Field(1, ge=0, description="seed of the randomised method (differential_evolution); the others "
                      "are deterministic")
    method: Literal["auto", "bounded", "nelder-mead", "powell", "differential_evolution",
                    "differential_evolution+nelder-mead"] = Field(
        "auto", description="auto: bounded (Brent) for one continuous parameter; for several, differential "
        "evolution for half the budget, then Nelder-Mead from its best point")
    tolerance: float = Field(1.0e-3, gt=0, lt=1, description="the search stops when the candidates agree within "
                             "this fraction of each parameter's range")
    step: float = Field(0.01, gt=0, le=0.25, description="finite-difference step of the uncertainty estimate, "
                        "as a fraction of each parameter's range")
    missing_residual: float | None = Field(
        None, gt=0, description="residual of a target point whose run failed, was undecided or has no value "
        "(in the observed unit); null = 10 x the standard deviation of the observed values (1 if they are all "
        "equal)")

    @field_validator("parameters", mode="before")
    @classmethod
    def _parameter_forms(cls, value: Any) -> Any:
        """One message per parameter naming it (the union alone would complain once per member)."""
        if not isinstance(value, dict) or not value:
            raise ValueError("give at least one dotted scene key, e.g. contact.wall_friction: {min: 0.3, max: 0.7}")
        out = {}
        for key, spec in value.items():
            if isinstance(spec, (ParameterRange, ParameterChoices)):
                out[key] = spec
                continue
            if not isinstance(spec, dict):
                raise ValueError(f"{printed_key(str(key))}: give {{min, max}} or {{choices: [...]}}")
            model = ParameterChoices if "choices" in spec else ParameterRange
            try:
                out[key] = model.model_validate(spec)
            except ValidationError as err:
                problem = err.errors()[0]
                where = printed_loc(problem["loc"])
                message = problem["msg"].removeprefix("Value error, ")
                if problem["type"] == "extra_forbidden":
                    message = "unknown key: give {min, max} or {choices: [...]}"
                raise ValueError(f"{printed_key(str(key))}{'.' + where if where else ''}: {message}") from None
        return out


class Output(_Model):
    trajectory: bool = Field(True, description="store sampled trajectories in runs/<id>.h5 (false: outcomes only)")
    trajectory_interval: float | None = Field(
        None,
        gt=0,
        description="interval of stored trajectory frames [s]; null = every sample for one run, 0.05 s in sweeps",
    )


class Config(_Model):
    name: str = Field("drumsweep", description="name of the study, used in file metadata")
    scene: Scene = Field(Scene(), description="the physics of one run")
    sweep: Sweep | None = Field(None, description="how the scene becomes many runs, by kind; null = drumsweep run "
                                "runs the one scene")
    output: Output = Field(Output(), description="what the run files store (it does not change a run's id)")
    calibrate: Calibrate | None = Field(None, description="scene parameters to fit to a target table (drumsweep "
                                        "calibrate); null = none")

    @field_validator("sweep", mode="before")
    @classmethod
    def _kind_given(cls, value: Any) -> Any:
        if isinstance(value, dict) and "kind" not in value:
            raise ValueError("sweep.kind is missing: use grid, critical_omega, critical_n or hysteresis")
        return value

    @model_validator(mode="after")
    def _grid_keys_exist(self) -> Config:
        if isinstance(self.sweep, GridSweep):
            axes = self.sweep.axes()
            if not axes:
                raise ValueError("sweep: a grid sweep needs at least one dotted scene key, e.g. drum.omega: [10, 20]")
            points = math.prod(len(values) for values in axes.values())
            if points > MAX_SWEEP_RUNS:
                shape = " x ".join(f"{len(values)} {printed_key(key)}" for key, values in axes.items())
                raise ValueError(f"sweep: the grid has {shape} = {points} points; give at most {MAX_SWEEP_RUNS}")
            for key, values in axes.items():  # every value, alone in the scene: a bad one names its key
                for value in dict.fromkeys(values) if all(_hashable(v) for v in values) else values:
                    try:
                        scene_with(self.scene, {key: value})
                    except ValueError as err:
                        reason = str(err).removeprefix(f"scene.{printed_key(key)}: ")
                        raise ValueError(f"sweep.{printed_key(key)}: value {value!r}: {reason}") from None
        elif self.sweep is not None:
            if isinstance(self.sweep, HysteresisSweep) and self.scene.gravity <= 0:
                raise ValueError("scene.gravity: a hysteresis sweep needs gravity > 0 (its bound omega_down_bound is "
                                 "where the wall carries a particle over the top against g)")
            runs, what = _first_round_runs(self.sweep)
            if runs > MAX_SWEEP_RUNS:
                raise ValueError(f"sweep: {what} = {runs} runs in one round; give at most {MAX_SWEEP_RUNS}")
        return self


def _hashable(value: Any) -> bool:
    return isinstance(value, (int, float, str, bool, type(None)))


def _first_round_runs(sweep: CriticalOmegaSweep | CriticalNSweep | HysteresisSweep) -> tuple[int, str]:
    """How many runs the first round of a search asks for (an upper bound), and how."""
    walls = len(value_list(sweep.wall_friction))
    if isinstance(sweep, CriticalOmegaSweep):
        return walls * sweep.omega.coarse_points, f"{walls} wall_friction x {sweep.omega.coarse_points} coarse_points"
    if isinstance(sweep, CriticalNSweep):
        frictions = len(value_list(sweep.friction))
        seeds = len(sweep.seeds) if isinstance(sweep.seeds, list) else sweep.seeds.start
        return walls * frictions * seeds, f"{walls} wall_friction x {frictions} friction x {seeds} seeds"
    return walls * len(sweep.omega.rate), f"{walls} wall_friction x {len(sweep.omega.rate)} rates"


# --------------------------------------------------------------------------- helpers
def _axis_values(key: str, raw: Any) -> list:
    if isinstance(raw, dict):
        try:
            return Range.model_validate(raw).values()
        except ValidationError as err:
            problem = err.errors()[0]
            where = printed_loc(problem["loc"])
            raise ValueError(f"sweep.{printed_key(key)}{'.' + where if where else ''}: a range needs start, stop "
                             f"and num ({problem['msg']})") from None
    if isinstance(raw, list) and raw:
        return list(raw)
    if isinstance(raw, (int, float, bool)):
        return [raw]
    raise ValueError(f"sweep.{printed_key(key)}: give a list of values or {{start, stop, num}}")


def linspace(start: float, stop: float, num: int) -> list[float]:
    """``num`` evenly spaced values from ``start`` to ``stop`` inclusive, rounded to 12 decimals
    (so that a value reads the same however it was reached); one value: ``[start]``."""
    if num == 1:
        return [start]
    step = (stop - start) / (num - 1)
    return [round(start + i * step, 12) for i in range(num - 1)] + [round(stop, 12)]


def dotted_get(node: Any, dotted: str, default: Any = None) -> Any:
    """The value at a dotted key (``"contact.wall_friction"``) of a scene, a model or nested
    mappings; ``default`` where the key does not exist."""
    for part in dotted.split("."):
        if isinstance(node, Mapping):
            node = node.get(part, _ABSENT)
        elif isinstance(node, BaseModel):
            node = getattr(node, part, _ABSENT)
        else:
            return default
        if node is _ABSENT:
            return default
    return node


def dotted_set(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Replace the value at an existing dotted key of nested dicts (a scene's ``model_dump()``);
    ``KeyError`` if there is no such key, or it names a whole group."""
    node = data
    *groups, key = dotted.split(".")
    for part in groups:
        if not isinstance(node.get(part), dict):
            raise KeyError(dotted)
        node = node[part]
    if key not in node or isinstance(node[key], dict):
        raise KeyError(dotted)
    node[key] = value




#: Scene keys that give the same thing two ways: setting one (``scene_with``) drops the other.
ALTERNATIVE_KEYS = {"particles.count": "particles.fill", "particles.fill": "particles.count",
                    "drum.omega": "drum.fraction_of_critical", "drum.fraction_of_critical": "drum.omega"}


def scene_with(scene: Scene, changes: dict[str, Any]) -> Scene:
    """A copy of ``scene`` with dotted keys replaced (``{"contact.wall_friction": 0.5}``), validated."""
    data = scene.model_dump()
    for dotted, value in changes.items():
        # count and fill, omega and fraction_of_critical are alternatives: setting one (to a value) drops the other
        alternative = ALTERNATIVE_KEYS.get(dotted)
        if alternative is not None and value is not None:
            group, key = alternative.split(".")
            data[group][key] = None
        try:
            dotted_set(data, dotted, value)
        except KeyError:
            raise ValueError(f"sweep.{printed_key(dotted)}: no such scene key (scene.{printed_key(dotted)})") from None
    try:
        return Scene.model_validate(data)
    except ValidationError as err:
        raise ValueError("; ".join(_error_lines(err, prefix="scene"))) from None


def _error_lines(err: ValidationError, prefix: str = "") -> list[str]:
    lines: dict[str, str] = {}
    for problem in err.errors():
        loc = [key_part(part) for part in problem["loc"] if not _is_union_tag(part)]
        key = ".".join(([prefix] if prefix else []) + loc)
        message = problem["msg"]
        if problem["type"] == "extra_forbidden":
            message = "unknown key (check the spelling; `drumsweep check --help` lists the keys)"
        elif message.startswith("Value error, "):
            message = message[len("Value error, "):]
            named = _LEADING_KEY.match(message)
            if named and key:  # a model's check names a key below it: one dotted key says it
                key, message = _joined_key(key, named.group(1)), message[named.end():]
        if key in lines:  # the members of a union each complain: one line says it better
            message = "expected a list of numbers or {start, stop, num}"
        lines[key] = message
    return [f"{key}: {message}" if key else message for key, message in lines.items()]


def _joined_key(outer: str, inner: str) -> str:
    """``scene`` + ``time.end`` -> ``scene.time.end``; ``scene.drum`` + ``drum.omega`` -> ``scene.drum.omega``."""
    first, second = outer.split("."), inner.split(".")
    overlap = next((k for k in range(min(len(first), len(second)), 0, -1) if first[-k:] == second[:k]), 0)
    return ".".join(first + second[overlap:])


def printed_key(dotted: str) -> str:
    """A dotted key as messages print it (``key_part`` of each part): a key holding a line
    break or another odd character still prints on one line."""
    return ".".join(key_part(part) for part in dotted.split("."))


def printed_loc(loc: Sequence[Any]) -> str:
    """A pydantic error's location as messages print it (``key_part`` of each part)."""
    return ".".join(key_part(part) for part in loc)


def key_part(part: Any) -> str:
    """One part of a dotted key as messages print it: a plain name as it is, anything else
    (an empty or spaced key, a number, a list index) quoted, so that the line still names it."""
    text = str(part)
    return text if re.fullmatch(r"[A-Za-z0-9_]+", text) and not isinstance(part, int) else repr(part)


_LEADING_KEY = re.compile(r"([a-z_]+(?:\.[a-z_]+)+): ")


def _is_union_tag(part: Any) -> bool:
    return isinstance(part, str) and part in {"grid", "critical_omega", "critical_n", "hysteresis", "list[float]",
                                              "Range"}


def parse_config(data: Any, source: str = "config") -> Config:
    """Validate a config mapping; ``ConfigError`` with one line per problem on failure."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: the top level must be a mapping with keys name, scene, sweep, output")
    try:
        return Config.model_validate(data)
    except ValidationError as err:
        raise ConfigError("\n".join(f"{source}: {line}" for line in _error_lines(err))) from None


def load_config(path: str | Path) -> Config:
    """Read and validate a YAML config file (safe loading)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: no such config file")
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (a YAML config is UTF-8 text)") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read: {err.strerror or err}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = " ".join(str(getattr(err, "problem", None) or err).split())
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
    except (ValueError, RecursionError) as err:  # a bad date (2001-13-01), nesting too deep for the parser
        raise ConfigError(f"{path}: not valid YAML: {' '.join(str(err).split()) or type(err).__name__}") from None
    if data is None:
        raise ConfigError(f"{path}: the file is empty; give at least a scene, e.g. scene: {{drum: {{omega: 20.0}}}}")
    return parse_config(data, source=str(path))
