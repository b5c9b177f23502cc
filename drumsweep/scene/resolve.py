"""``resolve``: a validated ``config.Scene`` into a ``ResolvedScene``, refusing what cannot run.

Time step: dt = t_c / steps_per_contact of the stiffest contact present (pair if N > 1),
shrunk so that the sample interval is a whole number of steps.  A dt beyond a stability
limit (``stability``), a sample interval too long to follow the angle, too many steps or
samples are refused with a ``SceneError`` naming the key.
"""
from __future__ import annotations

import math
from dataclasses import fields, replace
from typing import NamedTuple

from ..config import Contact, Scene
from ..lifters import LifterShape, fit_problem
from .contact import (
    contact_time,
    damping_ratio,
    default_tangential_damping,
    hertz_contact,
    hertz_damping_factor,
    hertz_stiffnesses,
    mindlin_damping_scale,
    mindlin_ratio,
    normal_damping,
    rolling_constants,
    spring_damping,
    tangential_mass,
)
from .resolved import LAW_FIELDS, ResolvedScene, SceneError
from .sizes import (
    bed_count,
    hexagonal_site_count,
    particle_mass_inertia,
    placement_capacity,
    size_bounds,
    size_mean_square,
)
from .stability import (
    constant_torque_damping,
    contact_assumption,
    contact_modes,
    mode_limit,
    rolling_modes,
    stability_limit,
)

#: Most steps of one run (or of its settling): the kernel counts steps in int64, and a run this
#: long takes minutes per particle already.
MAX_STEPS = 2_000_000_000

#: The largest impact speed assumed is at least this [m/s] (a drum at rest without gravity has none).
IMPACT_SPEED_FLOOR = 0.1


#: The smallest rolling friction mu_r > 0 a scene takes: below it the rolling spring's stiffness
#: (proportional to mu_r^2) is no longer a number the kernels can divide by.
MIN_ROLLING_FRICTION = 1.0e-6

def _without_unused_laws(scene: ResolvedScene) -> ResolvedScene:
    """``scene`` with the constants of the laws it does not use at their field defaults: a
    resolved scene carries only what its run uses, and ``from_dict(to_dict())`` gives it back."""
    kept = scene.law_constants()
    defaults = {f.name: f.default for f in fields(ResolvedScene)}
    return replace(scene, **{name: defaults[name] for key, name in LAW_FIELDS.items() if key not in kept})


#: The longest settling of N particles before t = 0 when time.settle_time is null [s]; it ends
#: once the pile is at rest.  Under the tangential spring law "at rest" is 1e-9 m/s (its static
#: friction holds the pile, and the run starts from the settled contacts' springs), which takes
#: longer: tests/test_contact_laws.py checks that the default lets a pile start in balance.
SETTLE_TIME = 0.5
SETTLE_TIME_HELD = 2.0


def settle_time(scene: Scene) -> float:
    """time.settle_time, or its default for the scene's tangential law [s]."""
    if scene.time.settle_time is not None:
        return scene.time.settle_time
    return SETTLE_TIME_HELD if scene.contact.tangential == "spring" else SETTLE_TIME


def resolve(scene: Scene) -> ResolvedScene:
    """Compute masses, damping, t_c, dt and limits; raise ``SceneError`` naming the key."""
    p, c = scene.particles, scene.contact
    radius = 0.5 * p.diameter
    drum_radius = 0.5 * scene.drum.diameter
    mass, inertia = particle_mass_inertia(p.shape, radius, p.density)
    sizes = p.size_distribution
    kind, spread = (sizes.kind, sizes.spread) if sizes is not None else (None, 0.0)
    smallest, largest = (radius * bound for bound in size_bounds(kind, spread))
    _check_law_choices(scene)
    count = _particle_count(scene, radius, largest, kind, spread)
    # dt and the stability limits are the smallest particle's: its contacts are the shortest
    # and its modes the fastest (the reference particle's, the centre of the distribution, if
    # monodisperse)
    reference = (mass, inertia, radius)
    if sizes is not None:
        mass, inertia = particle_mass_inertia(p.shape, smallest, p.density)
        radius = smallest
    omega = scene.drum_omega
    fastest_wall = max(abs(omega), abs(scene.drum.omega_start)) * drum_radius
    # the fastest impact expected: the wall's speed plus a fall across the drum
    impact_speed = max(fastest_wall + math.sqrt(2.0 * scene.gravity * 2 * drum_radius), IMPACT_SPEED_FLOOR)
    times = _contact_times(c, mass, impact_speed, *hertz_stiffnesses(c, radius, drum_radius))
    # the shortest contact: a pair's, unless a stiffer wall (k_h from E and nu, D/d <= 2) beats it
    t_c_min = min(times.pair, times.wall) if count > 1 else times.wall
    tangential_wall = tangential_mass(mass, inertia, radius, p.rotating)
    shear = _shear_constants(scene, reference, times)
    rolling = rolling_constants(c, mass, inertia, radius, p.rotating)
    limits = _limits(scene, count, mass, inertia, radius, times, shear, rolling)
    limits["sample_interval_max"] = 0.5 * math.pi * (drum_radius - largest) / (
        fastest_wall + math.sqrt(2.0 * scene.gravity * 2 * drum_radius) + 1e-12)
    limits["contact_time_min"] = t_c_min
    _check_time_step(scene, count, mass, limits, shear.limit_damping, rolling)
    steps = _time_steps(scene, count, limits)

    mass, inertia, radius = reference
    if c.rolling_friction > 0 and c.rolling_model == "constant_torque":  # its dashpot stops w_rel in a step
        rolling.update(constant_torque_damping(count, inertia, steps["dt"]))
    hertz_wall, _ = hertz_stiffnesses(c, radius, drum_radius)  # the reference particle's (the parameters')
    return _without_unused_laws(ResolvedScene(
        count=count, radius=radius, mass=mass, inertia=inertia, rotating=p.rotating, shape=p.shape,
        drum_radius=drum_radius, omega=omega, spin_up_time=scene.drum.spin_up_time,
        omega_start=scene.drum.omega_start, spin_down_time=scene.drum.spin_down_time,
        gravity=scene.gravity, centre_radius=drum_radius - radius,
        stiffness=c.stiffness, restitution=c.restitution, wall_friction=c.wall_friction, friction=c.friction,
        clamp_normal_force=c.clamp_normal_force,
        damping_wall=normal_damping(c.stiffness, mass, c.restitution),  # the reference's: see particle_sizes
        damping_pair=normal_damping(c.stiffness, 0.5 * mass, c.restitution),
        tangential_damping=shear.damping_wall, tangential_mass_wall=tangential_wall,
        tangential_mass_pair=0.5 * tangential_wall,
        contact_time_wall=times.wall, contact_time_pair=times.pair,
        **steps, settle_time=settle_time(scene) if count > 1 else 0.0,
        initial_angle=scene.initial.angle, initial_orbital_rate=scene.initial.orbital_rate, seed=scene.seed,
        window_revolutions=scene.outcome.window_revolutions, min_orbit_rate=scene.outcome.min_orbit_rate,
        hold_revolutions=scene.outcome.hold_revolutions, drift_tolerance=scene.outcome.drift_tolerance,
        max_end_factor=scene.outcome.max_end_factor,
        wall_gap_tolerance=scene.outcome.wall_gap_tolerance, free_flight_gap=scene.outcome.free_flight_gap,
        early_stop=scene.outcome.early_stop, periodic_cycles=scene.outcome.periodic_cycles,
        periodic_tolerance=math.radians(scene.outcome.periodic_tolerance_deg),
        normal_law=c.normal, tangential_law=c.tangential, rolling_model=c.rolling_model,
        wall_speed_at=c.wall_speed_at, hertz_stiffness=hertz_wall, hertz_damping_factor=times.hertz_factor,
        youngs_modulus=c.youngs_modulus or 0.0, poisson_ratio=c.poisson_ratio or 0.0,
        impact_speed_max=impact_speed, tangential_stiffness=shear.stiffness,
        tangential_damping_pair=shear.damping_pair, tangential_damping_ratio=shear.ratio,
        slip_rule=c.slip_rule or "spring", friction_cap=_friction_cap(c),
        wall_friction_static=c.wall_friction_static if c.wall_friction_static is not None else c.wall_friction,
        friction_static=c.friction_static if c.friction_static is not None else c.friction,
        rolling_friction=c.rolling_friction, rolling_damping=c.rolling_damping, **rolling,
        limits=limits, fill=p.fill, size_distribution=kind, size_spread=spread,
        size_seed=p.size_distribution.seed if p.size_distribution is not None else 0,
        hold_time=scene.drum.hold_time, **_lifters(scene, largest),
        power=scene.outcome.power, power_from=scene.outcome.power_from,
    ))


def _lifters(scene: Scene, largest: float) -> dict[str, float | int]:
    """The lifter fields of the resolved scene (none for a smooth shell, or lifters of height 0); refused if
    they do not fit the drum or one particle would start inside one (``largest`` the largest radius)."""
    lifters = scene.drum.lifters
    if lifters is None or lifters.height == 0:
        return {}
    shape = LifterShape(lifters.count, lifters.height, lifters.width, math.radians(lifters.face_angle_deg),
                        0.5 * scene.drum.diameter)
    if problem := fit_problem(shape, 2.0 * largest):
        raise SceneError(problem)
    if scene.particles.count == 1:
        angle = scene.initial.angle
        centre = 0.5 * (scene.drum.diameter - scene.particles.diameter)
        if shape.clearance(centre * math.sin(angle), -centre * math.cos(angle)) < largest:
            raise SceneError(f"scene.initial.angle: one particle at {math.degrees(angle):.4g} deg on the wall "
                             "overlaps a lifter (lifter k stands at (k + 1/2) 360/count deg at t = 0); start it "
                             "between two lifters")
    return {"lifter_count": shape.count, "lifter_height": shape.height, "lifter_width": shape.width,
            "lifter_face_angle": shape.face_angle}


def _friction_cap(c: Contact) -> str:
    """contact.friction_cap, or its default: absolute under the paper's laws, compressive under any other."""
    if c.friction_cap is not None:
        return c.friction_cap
    paper = c.normal == "linear" and c.tangential == "viscous" and c.rolling_friction == 0
    return "absolute" if paper else "compressive"


def _check_law_choices(scene: Scene) -> None:
    """Refuse the law options the particles cannot have."""
    p, c = scene.particles, scene.contact
    if (c.youngs_modulus is not None and c.tangential == "spring" and c.restitution == 1.0
            and c.tangential_damping_ratio):
        raise SceneError("scene.contact.tangential_damping_ratio: Mindlin's dashpot is a multiple of the Hertz "
                         "law's, which e_n = 1 removes; set restitution < 1 or tangential_damping_ratio: 0")
    if p.size_distribution is not None and c.rolling_friction > 0:
        raise SceneError("scene.particles.size_distribution: rolling resistance is not available for unequal "
                         "particles yet; remove the size_distribution or set contact.rolling_friction: 0")
    if 0 < c.rolling_friction < MIN_ROLLING_FRICTION:
        raise SceneError(f"scene.contact.rolling_friction: {c.rolling_friction:g} is too small for the rolling "
                         f"spring (k_r = 2.25 k_n mu_r^2 r_eff^2 underflows); use 0 (off) or at least "
                         f"{MIN_ROLLING_FRICTION:g}")
    if c.rolling_friction > 0 and not p.rotating:
        raise SceneError("scene.contact.rolling_friction: rolling resistance acts on the spin, and these particles "
                         "do not turn; set particles.rotating: true or rolling_friction: 0")


def _particle_count(scene: Scene, radius: float, largest: float, kind: str | None, spread: float) -> int:
    """N: the count, or the one a fill gives; refused if they cannot be placed (``largest`` the
    largest particle's radius, which spaces them)."""
    p = scene.particles
    drum_radius = 0.5 * scene.drum.diameter
    if p.fill is not None:
        count = bed_count(p.fill, drum_radius, radius, size_mean_square(kind, spread))
        if count < 2:
            raise SceneError(f"scene.particles.fill: {p.fill:g} of a drum of D = {scene.drum.diameter} m holds "
                             f"{count} particles of d = {p.diameter} m; raise the fill or lower the diameter")
        sites = hexagonal_site_count(drum_radius, largest)
        if count > sites:
            raise SceneError(f"scene.particles.fill: the start lattice, spaced for the largest particle "
                             f"(d = {2 * largest:.3g} m), holds {sites} of the {count} particles; use a fill of "
                             f"at most {p.fill * sites / count:.2f} or a narrower size_distribution")
        return count
    count = p.count
    if count > 1 and count > placement_capacity(drum_radius, largest):
        raise SceneError(
            f"scene.particles.count: {count} particles of d = {2 * largest:.3g} m do not fit in a drum of "
            f"D = {scene.drum.diameter} m (at most {placement_capacity(drum_radius, largest)}; "
            "particles.fill places up to a fill of 0.7)"
        )
    if count == 1 and p.size_distribution is not None:
        raise SceneError("scene.particles.size_distribution: one particle has one size; remove the "
                         "size_distribution or place more particles")
    return count


class _ContactTimes(NamedTuple):
    """Contact times of a wall and a pair contact [s]; under the Hertz law those of the fastest
    impact, its dashpot factor alpha, its largest overlaps [m] and the normal law linearised at
    them (k wall, gamma wall, k pair, gamma pair; None for the linear law)."""

    wall: float
    pair: float
    hertz_factor: float = 0.0
    overlap_wall: float = 0.0
    overlap_pair: float = 0.0
    linearised: tuple[float, float, float, float] | None = None


def _contact_times(c: Contact, mass: float, impact_speed: float, hertz_wall: float,
                   hertz_pair: float) -> _ContactTimes:
    """The contact times of particles of ``mass`` (the smallest), at ``impact_speed`` under the Hertz law
    (``hertz_wall``, ``hertz_pair``: their k_h at the wall and in a pair)."""
    m_wall, m_pair = mass, 0.5 * mass
    if c.normal != "hertz":
        return _ContactTimes(contact_time(c.stiffness, m_wall, c.restitution),
                             contact_time(c.stiffness, m_pair, c.restitution))
    # the shortest contact is the fastest impact's, and its largest overlap the stiffest
    alpha = hertz_damping_factor(c.restitution)
    t_c_wall, overlap_wall = hertz_contact(hertz_wall, m_wall, alpha, impact_speed)
    t_c_pair, overlap_pair = hertz_contact(hertz_pair, m_pair, alpha, impact_speed)
    # linearised at the largest overlap: stiffness d f_n / dh = 1.5 k_h h^0.5, dashpot gamma(h)
    linearised = tuple(value for m_eff, k_h, h in ((m_wall, hertz_wall, overlap_wall),
                                                   (m_pair, hertz_pair, overlap_pair))
                       for value in (1.5 * k_h * math.sqrt(h), alpha * math.sqrt(m_eff * k_h) * h**0.25))
    return _ContactTimes(t_c_wall, t_c_pair, alpha, overlap_wall, overlap_pair, linearised)


class _Shear(NamedTuple):
    """The tangential law's resolved constants: gamma_s of a wall and of a pair contact [N s/m] (Mindlin:
    the largest, at the largest overlap of the fastest impact), the spring's damping ratio zeta_t (0 when
    gamma_s is given), k_t [N/m] (0 under Mindlin, whose k_t is per contact), and the largest dashpot and
    spring of any contact present, which the stability limits take [N s/m, N/m]."""

    damping_wall: float
    damping_pair: float
    ratio: float = 0.0
    stiffness: float = 0.0
    limit_damping: float = 0.0
    limit_stiffness: float = 0.0


def _shear_constants(scene: Scene, reference: tuple[float, float, float], times: _ContactTimes) -> _Shear:
    """gamma_s and k_t of the tangential law: the paper's viscous gamma_s = 5 m_t / t_c, the spring's
    dashpot 2 zeta_t sqrt(m_t k_t) per contact (or a given gamma_s), Mindlin's k_t = 8 G* sqrt(R_eff h)
    and dashpot ``mindlin_damping_scale`` times the normal one.  ``reference``: (m, I, r) of the
    particle the parameters are for; ``times`` those of the smallest (the limits' particle)."""
    c, rotating = scene.contact, scene.particles.rotating
    mass, inertia, radius = reference
    k_t = c.tangential_stiffness if c.tangential_stiffness is not None else 2.0 / 7.0 * c.stiffness
    if c.tangential == "viscous":
        wall_k = hertz_stiffnesses(c, radius, 0.5 * scene.drum.diameter)[0] if c.normal == "hertz" else c.stiffness
        gamma = c.tangential_damping if c.tangential_damping is not None else default_tangential_damping(
            c, mass, inertia, radius, rotating, wall_k)  # the reference particle's (the one timed, if all are equal)
        return _Shear(gamma, gamma, stiffness=k_t, limit_damping=gamma, limit_stiffness=k_t)
    ratio = c.tangential_damping_ratio if c.tangential_damping_ratio is not None else damping_ratio(c.restitution)
    m_t = tangential_mass(mass, inertia, radius, rotating)
    if c.youngs_modulus is None:
        if c.tangential_damping is not None:
            gamma_wall = gamma_pair = c.tangential_damping
            ratio = 0.0
        else:
            gamma_wall, gamma_pair = spring_damping(ratio, m_t, k_t), spring_damping(ratio, 0.5 * m_t, k_t)
        return _Shear(gamma_wall, gamma_pair, ratio, k_t, max(gamma_wall, gamma_pair), k_t)
    # Mindlin: k_t = rho k_h sqrt(h), gamma_t = x alpha sqrt(m_eff k_h) h^0.25, largest at the largest overlap
    scale = mindlin_damping_scale(ratio, times.hertz_factor, m_t / mass, c.poisson_ratio)
    k_wall, gamma_n_wall, k_pair, gamma_n_pair = times.linearised
    rho = mindlin_ratio(c.poisson_ratio)
    gamma_wall, gamma_pair = scale * gamma_n_wall, scale * gamma_n_pair
    # k_t = rho k_h sqrt(h) = (rho / 1.5) x the linearised normal stiffness 1.5 k_h sqrt(h)
    return _Shear(gamma_wall, gamma_pair, ratio, 0.0, max(gamma_wall, gamma_pair),
                  rho / 1.5 * max(k_wall, k_pair))


def _limits(scene: Scene, count: int, mass: float, inertia: float, radius: float, times: _ContactTimes,
            shear: _Shear, rolling: dict[str, float]) -> dict[str, float]:
    """The stability limits of dt and the mode rates behind them (for ``describe``)."""
    c = scene.contact
    t_c_min = min(times.pair, times.wall) if count > 1 else times.wall
    gamma_s = shear.limit_damping
    lifted = scene.drum.lifters is not None and scene.drum.lifters.height > 0
    modes = contact_modes(count, scene.particles.rotating, mass, inertia, radius, 0.5 * scene.drum.diameter,
                          c.stiffness, c.restitution, gamma_s, c.friction, normal_contacts=times.linearised,
                          lifted=lifted)
    tangential_rate = max(rate for _, rate in modes.tangential)
    limits = {
        "dt_stability_normal": min(stability_limit(omega0_sq, damping, t_c_min / 50)
                                   for _, omega0_sq, damping in modes.normal),
        "normal_mode_omega0_sq": max(omega0_sq for _, omega0_sq, _ in modes.normal),
        "tangential_mode_rate": tangential_rate,
    }
    if c.tangential == "spring":
        # K_t = k_t sum t t^T has the dashpot's modes: omega0^2 = k_t x (the rate per unit gamma_s); the
        # largest k_t and gamma_s of any contact present bound them
        unit = contact_modes(count, scene.particles.rotating, mass, inertia, radius, 0.5 * scene.drum.diameter,
                             c.stiffness, c.restitution, 1.0, c.friction, normal_contacts=times.linearised,
                             lifted=lifted)
        omega0_sq = shear.limit_stiffness * max(rate for _, rate in unit.tangential)
        limits["dt_stability_tangential"] = mode_limit(omega0_sq, tangential_rate)
        limits["tangential_mode_omega0_sq"] = omega0_sq
    else:
        limits["dt_stability_tangential"] = stability_limit(0.0, tangential_rate, 1.0 / tangential_rate)
    if c.normal == "hertz":
        limits["hertz_overlap_wall"] = times.overlap_wall
        limits["hertz_overlap_pair"] = times.overlap_pair
    if c.rolling_friction > 0 and c.rolling_model == "epsd":  # constant_torque's C_r is set by dt (f <= 1)
        rates = rolling_modes(count, inertia, (rolling["rolling_stiffness_wall"], rolling["rolling_damping_wall"]),
                              (rolling["rolling_stiffness_pair"], rolling["rolling_damping_pair"]))
        limits["dt_stability_rolling"] = min(mode_limit(omega0_sq, damping) for _, omega0_sq, damping in rates)
        limits["rolling_mode_omega0_sq"] = max(omega0_sq for _, omega0_sq, _ in rates)
        limits["rolling_mode_rate"] = max(damping for _, _, damping in rates)
    return limits


def _target_dt(scene: Scene, limits: dict[str, float]) -> tuple[float, str]:
    """The dt asked for and the key that asks for it."""
    t = scene.time
    if t.dt is not None:
        return t.dt, "scene.time.dt"
    return limits["contact_time_min"] / t.steps_per_contact, "scene.time.steps_per_contact"


def _check_time_step(scene: Scene, count: int, mass: float, limits: dict[str, float], gamma_s: float,
                     rolling: dict[str, float]) -> None:
    """Refuse a sample interval too long to follow the angle and a dt beyond a stability limit
    (``mass`` the smallest particle's [kg])."""
    c, t = scene.contact, scene.time
    if t.sample_interval > limits["sample_interval_max"]:
        raise SceneError(
            f"scene.time.sample_interval: {t.sample_interval:g} s is too long to follow the angle "
            f"(a particle may turn more than 90 deg between samples); use at most {limits['sample_interval_max']:.3g} s"
        )
    dt_target, key = _target_dt(scene, limits)
    assumed = contact_assumption(count, c.friction)
    t_c_min = limits["contact_time_min"]
    dt_normal, dt_tangential = limits["dt_stability_normal"], limits["dt_stability_tangential"]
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
        rate = limits["tangential_mode_rate"]
        raise SceneError(
            f"{key}: dt = {dt_target:.3g} s exceeds the stability limit {dt_tangential:.3g} s of the tangential "
            f"damping gamma_s = {gamma_s:.3g} N s/m of {assumed['tangential']} "
            f"({rate * mass / max(gamma_s, 1e-300):.3g} gamma_s/m; t_c = {t_c_min:.3g} s); use a dt below "
            f"{dt_tangential:.3g} s"
            + (f" (steps_per_contact >= {t_c_min / dt_tangential:.2f})" if t.dt is None else "")
            + f" or gamma_s below {gamma_s * dt_tangential / dt_target:.3g} N s/m"
        )
    dt_rolling = limits.get("dt_stability_rolling", math.inf)
    if dt_target > dt_rolling:
        key = key if t.dt is not None else "scene.contact.rolling_damping"
        raise SceneError(
            f"{key}: dt = {dt_target:.3g} s exceeds the stability limit {dt_rolling:.3g} s of the rolling "
            f"spring and dashpot of {assumed['normal']} "
            f"(k_r = {rolling['rolling_stiffness_pair']:.3g} N m/rad, C_r = {rolling['rolling_damping_pair']:.3g} "
            f"N m s/rad per pair); use a dt below {dt_rolling:.3g} s or a smaller rolling_damping"
        )


def _time_steps(scene: Scene, count: int, limits: dict[str, float]) -> dict[str, float | int]:
    """dt (the asked-for one shrunk to a whole number of steps per sample) and the step counts;
    refused beyond ``MAX_STEPS``."""
    t = scene.time
    dt_target, _ = _target_dt(scene, limits)
    steps_per_sample = max(1, math.ceil(t.sample_interval / dt_target - 1e-9))
    dt = t.sample_interval / steps_per_sample
    n_steps = math.ceil(t.end / dt - 1e-9)
    n_steps_cap = math.ceil(scene.outcome.max_end_factor * t.end / dt - 1e-9)
    settle_steps = math.ceil(settle_time(scene) / dt - 1e-9) if count > 1 else 0
    if max(n_steps_cap, settle_steps) > MAX_STEPS:
        key, what = ("time.end", "time.end x outcome.max_end_factor") if n_steps_cap >= settle_steps else (
            "time.settle_time", "time.settle_time")
        raise SceneError(f"scene.{key}: {what} / dt gives {max(n_steps_cap, settle_steps):.3g} steps of "
                         f"dt = {dt:.3g} s (at most {MAX_STEPS:.0e}); shorten {key} or raise dt (time.dt, "
                         "time.steps_per_contact, a softer contact.stiffness)")
    return {"dt": dt, "steps_per_sample": steps_per_sample, "sample_interval": t.sample_interval,
            "n_steps": n_steps, "n_steps_cap": n_steps_cap, "end_time": n_steps * dt}
