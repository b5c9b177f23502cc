"""Closed-form results of Ristow (1998), "Transition to Centrifugal Particle Motion in
Rotating Drums", sections 2, 4 and 5 of the paper, plus a few elementary thresholds.

All functions are pure, take and return SI units (m, s, rad, rad/s); an angle is in radians
unless the function's name ends in ``_deg``.  The paper writes angular velocities in "Hz" but
means rad/s; drumsweep uses rad/s throughout.

φ is the angle of the particle centre from the *downward* vertical, positive in the drum's
rotation direction.  ``radius`` (R) is always the distance drum centre -> particle centre,
R = (D - d)/2 (see :func:`centre_radius`); ``wall_radius`` is the radius of the drum wall
surface, D/2.

What comes from where in the paper
----------------------------------
- eq. ``one_part1``: equation of motion of one non-rotating particle in full sliding
  (|φ̇| < Ω, the wall always moves faster than the particle),
  R φ̈ = -g sin φ + μ_w (g cos φ + R φ̇²).  Reference solution: :func:`full_sliding_trajectory`,
  :func:`first_turning_point`.
- fixpoint of eq. ``one_part1``: φ0 = arctan μ_w (:func:`fixpoint_angle`).
- eq. ``focus``: small oscillations about φ0 with ω = sqrt(g / (R cos φ0)), independent of Ω
  as long as the particle slides fully (:func:`small_oscillation_omega`).
- eq. ``one_part2``: first integral φ̇²(φ) for full sliding started at φ = 0
  (:func:`sliding_rate_squared`).
- eq. ``one_part3``: turning angle Δφ of the motion started at rest at φ = 0,
  sin Δφ = (1 - 2μ_w²)/(3μ_w) (e^{2μ_w Δφ} - cos Δφ), Δφ > 0 (:func:`turning_angle`);
  no solution for μ_w >= 1/√2 (:data:`SLIDING_LIMIT_FRICTION`).
- eq. ``n_c``: minimal particle number for centrifugal motion of N frictionless (μ = 0)
  rotating particles, N_c > (D/d)(π/2 - arctan μ_w) + 1/2 (:func:`critical_count_bound`,
  :func:`critical_count`).

Not in the paper but elementary: the centrifugal thresholds for a particle riding with the
wall (:func:`omega_centrifugal_threshold`, :func:`omega_contact_over_top`,
:func:`omega_stick_all_round`) and the ring capacity of a drum (:func:`ring_capacity`).

The rigid-contact reference: :func:`rigid_centrifugal` integrates the stick-slip motion of one
non-rotating particle on a rigid wall with exact Coulomb friction (the limit k_n -> inf,
γ_s -> inf, dt -> 0 of the DEM) and :func:`rigid_critical_omega` bisects the lowest Ω at which
it rides over the top; the DEM's Ω_c converges to it.

DEM versus the one-particle theory: in the DEM the wall *surface* moves at
Ω·D/2, so a non-rotating particle stuck to the wall orbits with centre speed Ω·D/2, i.e. at the
angular rate Ω·(D/2)/R (11 % faster than Ω for D/d = 10), whereas the paper writes the sliding
condition as |φ̇| < Ω.  The functions here that involve the wall speed take ``wall_radius``
explicitly so that either convention can be evaluated.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "GRAVITY",
    "SLIDING_LIMIT_FRICTION",
    "fixpoint_angle",
    "small_oscillation_omega",
    "centre_radius",
    "sliding_rate_squared",
    "turning_angle",
    "turning_angle_deg",
    "critical_friction_for_90deg",
    "omega_centrifugal_threshold",
    "omega_contact_over_top",
    "omega_stick_all_round",
    "critical_count_bound",
    "critical_count",
    "ring_capacity",
    "full_sliding_trajectory",
    "first_turning_point",
    "rigid_centrifugal",
    "rigid_critical_omega",
]

#: Gravitational acceleration [m/s²].
GRAVITY: float = 9.81

#: μ_w = 1/√2: above it eq. one_part3 has no turning point (the prefactor 1 - 2μ_w² changes sign).
SLIDING_LIMIT_FRICTION: float = 1.0 / math.sqrt(2.0)

# Grid used to bracket the first positive root of eq. one_part3 on (0, 2π]: a logarithmic
# part resolves the tiny roots of small μ_w (Δφ ≈ 2μ_w for μ_w -> 0), a linear part the rest.
_ROOT_SCAN_GRID: NDArray[np.float64] = np.unique(
    np.concatenate([np.geomspace(1e-12, 1e-2, 400), np.linspace(1e-2, 2.0 * math.pi, 20001)])
)


def _bisect(function, lo: float, hi: float, xtol: float) -> float:
    """The root of ``function`` in [lo, hi], where its signs differ, by bisection to ``xtol`` or
    to the float spacing, whichever comes first.

    Bisection rather than scipy's brentq: the curves drawn by ``drumsweep plot`` need only
    these roots, and importing scipy.optimize would take most of a second of every plot.
    """
    f_lo = function(lo)
    while hi - lo > xtol:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        f_mid = function(mid)
        if f_mid == 0.0:
            return mid
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _check_positive(name: str, value: float) -> None:
    if not (value > 0.0) or not math.isfinite(value):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")


def fixpoint_angle(wall_friction: float) -> float:
    """Fixpoint φ0 = arctan μ_w [rad] of eq. one_part1 (φ̇ = φ̈ = 0 ⇒ tan φ = μ_w)."""
    return math.atan(float(wall_friction))


def small_oscillation_omega(
    wall_friction: float, radius: float, gravity: float = GRAVITY
) -> float:
    """Angular frequency ω = sqrt(g / (R cos φ0)) [rad/s] of small oscillations about φ0
    (eq. focus).  It does not depend on the drum speed Ω while the particle slides fully.

    ``radius`` is R, the distance drum centre -> particle centre [m].
    """
    _check_positive("radius", radius)
    _check_positive("gravity", gravity)
    return math.sqrt(gravity / (radius * math.cos(fixpoint_angle(wall_friction))))


def centre_radius(drum_diameter: float, particle_diameter: float) -> float:
    """R = (D - d)/2 [m]: distance drum centre -> centre of a particle touching the wall."""
    _check_positive("drum_diameter", drum_diameter)
    _check_positive("particle_diameter", particle_diameter)
    if particle_diameter >= drum_diameter:
        raise ValueError(
            f"particle_diameter ({particle_diameter}) must be smaller than "
            f"drum_diameter ({drum_diameter})"
        )
    return 0.5 * (drum_diameter - particle_diameter)


def sliding_rate_squared(
    phi: ArrayLike,
    wall_friction: float,
    radius: float,
    phi_rate0: float = 0.0,
    gravity: float = GRAVITY,
) -> NDArray[np.float64] | float:
    """φ̇²(φ) [rad²/s²] of eq. one_part2, full sliding started at φ = 0 with φ̇(0) = phi_rate0:

        φ̇² = 2g / (R (1 + 4μ_w²)) [3μ_w sin φ + (1 - 2μ_w²)(cos φ - e^{2μ_w φ})]
              + e^{2μ_w φ} φ̇²(0).

    It is the first integral of eq. one_part1 (with v = φ̇²/2: v' - 2μ_w v = (g/R)(μ_w cos φ
    - sin φ)), valid while the particle slides with the wall faster than it and stays in
    contact.  Vectorised over ``phi``; a negative value means that φ is not reached.
    Returns a float for scalar ``phi``, else an array of the same shape.
    """
    _check_positive("radius", radius)
    mu = float(wall_friction)
    p = np.asarray(phi, dtype=float)
    growth = np.exp(2.0 * mu * p)
    # cos φ - e^{2μφ} written as -(expm1(2μφ) + 2 sin²(φ/2)) to keep accuracy near φ = 0
    cos_minus_exp = -(np.expm1(2.0 * mu * p) + 2.0 * np.sin(0.5 * p) ** 2)
    bracket = 3.0 * mu * np.sin(p) + (1.0 - 2.0 * mu * mu) * cos_minus_exp
    out = 2.0 * gravity / (radius * (1.0 + 4.0 * mu * mu)) * bracket + growth * phi_rate0**2
    if out.ndim == 0:
        return float(out)
    return out


def _turning_residual(delta: ArrayLike, mu: float) -> NDArray[np.float64]:
    """3μ sin Δ - (1 - 2μ²)(e^{2μΔ} - cos Δ): eq. one_part3 multiplied by 3μ (> 0).

    Positive just above Δ = 0 (≈ μ(1 + 4μ²)Δ), zero at the turning point.
    """
    d = np.asarray(delta, dtype=float)
    exp_minus_cos = np.expm1(2.0 * mu * d) + 2.0 * np.sin(0.5 * d) ** 2
    return 3.0 * mu * np.sin(d) - (1.0 - 2.0 * mu * mu) * exp_minus_cos


def turning_angle(wall_friction: float) -> float:
    """Turning angle Δφ [rad] of eq. one_part3 for full sliding from rest at φ = 0:

        sin Δφ = (1 - 2μ_w²)/(3μ_w) (e^{2μ_w Δφ} - cos Δφ),  Δφ > 0,

    i.e. the first positive zero of φ̇²(φ) of eq. one_part2.  Found by scanning a fine grid
    on (0, 2π] for the first sign change of the residual and bisecting it to 1e-15 rad.

    Returns ``nan`` for μ_w <= 0 and μ_w >= 1/√2.  For 0 < μ_w < 1/√2 the first root always lies
    in (0, π) (the residual is negative at Δφ = π) and tends to π (not to infinity) as
    μ_w -> 1/√2 from below.  For μ_w slightly above 1/√2 the equation formally has roots beyond
    π (the particle would have gone over the top), which are outside the one-particle theory
    and deliberately not returned.  Values above π/2 are formal too: the particle detaches
    from the wall before it turns (paper section 4).
    """
    mu = float(wall_friction)
    if not math.isfinite(mu) or mu <= 0.0 or mu >= SLIDING_LIMIT_FRICTION:
        return math.nan
    values = _turning_residual(_ROOT_SCAN_GRID, mu)
    negative = np.nonzero(values <= 0.0)[0]
    if negative.size == 0:
        return math.nan
    j = int(negative[0])
    if values[j] == 0.0:
        return float(_ROOT_SCAN_GRID[j])
    if j == 0:  # cannot happen for μ > 0 (residual > 0 right above 0), but be explicit
        return math.nan
    lo, hi = float(_ROOT_SCAN_GRID[j - 1]), float(_ROOT_SCAN_GRID[j])
    return _bisect(lambda d: float(_turning_residual(d, mu)), lo, hi, xtol=1e-15)


def turning_angle_deg(wall_friction: float) -> float:
    """:func:`turning_angle` in degrees (eq. one_part3)."""
    return math.degrees(turning_angle(wall_friction))


def critical_friction_for_90deg() -> float:
    """μ_w at which the turning angle of eq. one_part3 is exactly 90° (≈ 0.60334).

    Above it the one-particle theory lets the particle rise past the horizontal, where it
    detaches on its way down (paper section 4).  Found by bisecting Δφ(μ_w) - π/2 to 1e-13.
    """
    return _bisect(lambda m: turning_angle(m) - 0.5 * math.pi, 0.3, 0.7, xtol=1e-13)


def omega_centrifugal_threshold(radius: float, gravity: float = GRAVITY) -> float:
    """sqrt(g/R) [rad/s]: drum speed at which a particle orbiting at angular rate Ω on the
    circle of radius R has v²/R = g at the top (the paper's "about 15 Hz"; 14.8 rad/s for
    R = 0.045 m)."""
    _check_positive("radius", radius)
    _check_positive("gravity", gravity)
    return math.sqrt(gravity / radius)


def omega_contact_over_top(
    radius: float, wall_radius: float, gravity: float = GRAVITY
) -> float:
    """Lowest Ω [rad/s] at which a particle stuck to the wall keeps contact over the top.

    A particle stuck to a wall whose surface moves at Ω·wall_radius (non-rotating particle:
    contact point velocity = centre velocity) orbits on the circle of radius R with centre
    speed v = Ω·wall_radius.  At the top the normal force per mass is v²/R - g, so contact
    needs v²/R >= g, i.e. Ω = sqrt(g R) / wall_radius (13.3 rad/s for R = 0.045 m,
    wall_radius = 0.05 m).  With wall_radius = R this is :func:`omega_centrifugal_threshold`.
    """
    _check_positive("radius", radius)
    _check_positive("wall_radius", wall_radius)
    _check_positive("gravity", gravity)
    return math.sqrt(gravity * radius) / wall_radius


def omega_stick_all_round(
    wall_friction: float, radius: float, wall_radius: float, gravity: float = GRAVITY
) -> float:
    """Lowest Ω [rad/s] at which a particle riding with the wall can stick all the way round.

    Derivation: the particle moves with the wall at constant centre speed v = Ω·wall_radius
    on the circle of radius R.  Its tangential acceleration is zero, so the friction force
    per mass must balance gravity's tangential part, |F_t|/m = g|sin φ|; the normal force per
    mass is F_n/m = v²/R + g cos φ (centripetal acceleration plus the radial part of gravity).
    Coulomb sticking needs |F_t| <= μ_w F_n for every φ:

        g |sin φ| <= μ_w (v²/R + g cos φ)   ⇔   v²/(gR) >= |sin φ|/μ_w - cos φ.

    The right side has its maximum sqrt(1 + 1/μ_w²) (at tan φ = -1/μ_w, φ in (π/2, π)), hence

        v²/R >= g sqrt(1 + 1/μ_w²),   Ω = sqrt(g R sqrt(1 + 1/μ_w²)) / wall_radius.

    (F_n >= 0 everywhere follows.)  For μ_w = 0.9, R = 0.045 m, wall_radius = 0.05 m this
    gives 16.25 rad/s; for μ_w -> ∞ it reduces to :func:`omega_contact_over_top`.
    Returns ``inf`` for μ_w <= 0.
    """
    _check_positive("radius", radius)
    _check_positive("wall_radius", wall_radius)
    _check_positive("gravity", gravity)
    mu = float(wall_friction)
    if not mu > 0.0:
        return math.inf
    return math.sqrt(gravity * radius * math.sqrt(1.0 + 1.0 / (mu * mu))) / wall_radius


def critical_count_bound(
    wall_friction: float, drum_diameter: float, particle_diameter: float
) -> float:
    """Right side of eq. n_c: (D/d)(π/2 - arctan μ_w) + 1/2.

    N frictionless (μ = 0) particles form one touching ring centred at ⟨φ⟩ = arctan μ_w; the
    top-most centre sits at arctan μ_w + (d/D)(N - 1/2), and overturns need it above π/2.
    The paper's small-angle estimate d/D per particle is kept as written.
    """
    _check_positive("drum_diameter", drum_diameter)
    _check_positive("particle_diameter", particle_diameter)
    return (drum_diameter / particle_diameter) * (
        0.5 * math.pi - fixpoint_angle(wall_friction)
    ) + 0.5


def critical_count(
    wall_friction: float, drum_diameter: float, particle_diameter: float
) -> int:
    """N_c of eq. n_c: the smallest integer strictly greater than :func:`critical_count_bound`
    (12 for μ_w = 0.5 and 11 for μ_w = 0.6 at D/d = 10)."""
    return int(math.floor(critical_count_bound(wall_friction, drum_diameter, particle_diameter))) + 1


def ring_capacity(drum_diameter: float, particle_diameter: float) -> int:
    """Most particles that fit in one ring touching the wall: floor(π / arcsin(d/(D - d))).

    Each particle centre lies on the circle of radius R = (D - d)/2 and touching neighbours
    are d apart, so one particle takes the angle 2 arcsin(d/(2R)) = 2 arcsin(d/(D - d)).
    28 for D/d = 10.  A tiny tolerance lets an exactly closing ring count as fitting.
    """
    r = centre_radius(drum_diameter, particle_diameter)
    ratio = particle_diameter / (2.0 * r)
    if ratio > 1.0:  # d > R: at most one particle fits (D < 3d)
        return 1
    return int(math.floor(math.pi / math.asin(ratio) + 1e-9))


def _full_sliding_rhs(mu: float, radius: float, gravity: float):
    def rhs(_t: float, y: NDArray[np.float64]) -> tuple[float, float]:
        phi, rate = y
        acc = (-gravity * math.sin(phi) + mu * (gravity * math.cos(phi) + radius * rate * rate)) / radius
        return rate, acc

    return rhs


def full_sliding_trajectory(
    wall_friction: float,
    radius: float,
    t_end: float,
    phi0: float = 0.0,
    phi_rate0: float = 0.0,
    gravity: float = GRAVITY,
    max_step: float = 1e-4,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Reference solution of eq. one_part1 in full sliding:

        R φ̈ = -g sin φ + μ_w (g cos φ + R φ̇²).

    The friction term always points in +φ: this assumes that the wall moves faster than the
    particle during the whole run (φ̇ < Ω, full sliding; in the DEM the wall surface speed is
    Ω·D/2, see the module docstring), so Ω itself does not enter.  The equation also assumes
    wall contact (normal force per mass g cos φ + R φ̇² >= 0), which is not checked: beyond
    that the result is formal.

    Integrated with scipy's DOP853 (rtol 1e-10, atol 1e-12, step <= ``max_step`` [s]) from
    t = 0 with φ(0) = phi0 [rad], φ̇(0) = phi_rate0 [rad/s].  Returns the solver's points
    (t [s], φ [rad], φ̇ [rad/s]) as arrays.
    """
    from scipy.integrate import solve_ivp

    _check_positive("radius", radius)
    _check_positive("t_end", t_end)
    _check_positive("max_step", max_step)
    sol = solve_ivp(
        _full_sliding_rhs(float(wall_friction), radius, gravity),
        (0.0, float(t_end)),
        [float(phi0), float(phi_rate0)],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        max_step=max_step,
    )
    if not sol.success:
        raise RuntimeError(f"full_sliding_trajectory: integration failed: {sol.message}")
    return sol.t, sol.y[0], sol.y[1]


def first_turning_point(
    wall_friction: float, radius: float, phi0: float = 0.0, phi_rate0: float = 0.0
) -> tuple[float, float]:
    """First maximum of φ(t) of eq. one_part1 (full sliding, see
    :func:`full_sliding_trajectory`): the first time φ̇ crosses zero going down.

    Returns (t_turn [s], φ_turn [rad]).  Started at rest at φ0 = 0 it reproduces
    :func:`turning_angle` (eq. one_part3).  Started with φ̇ < 0 the first minimum is passed and
    the maximum after it is returned.  Detachment (φ above π/2 at a turning point) is not
    modelled, just as in eq. one_part3.  Uses g = :data:`GRAVITY`.
    A start exactly at a maximum (φ̇ = 0, φ̈ < 0) does not count; the next maximum is returned.
    Raises RuntimeError if no turning point occurs within 20 small-oscillation periods.
    """
    from scipy.integrate import solve_ivp

    _check_positive("radius", radius)
    mu = float(wall_friction)
    gravity = GRAVITY

    def rate_zero(_t: float, y: NDArray[np.float64]) -> float:
        return y[1]

    # not terminal: an event at t = 0 (start at a maximum, φ̇ = 0, φ̈ < 0) must be skipped
    rate_zero.terminal = False  # type: ignore[attr-defined]
    rate_zero.direction = -1  # type: ignore[attr-defined]

    period = 2.0 * math.pi / small_oscillation_omega(mu, radius, gravity)
    sol = solve_ivp(
        _full_sliding_rhs(mu, radius, gravity),
        (0.0, 20.0 * period),
        [float(phi0), float(phi_rate0)],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        events=rate_zero,
    )
    if not sol.success:
        raise RuntimeError(f"first_turning_point: integration failed: {sol.message}")
    times = sol.t_events[0]
    for k, t_turn in enumerate(times):
        if t_turn > 1e-9 * period:
            return float(t_turn), float(sol.y_events[0][k][0])
    raise RuntimeError("first_turning_point: no turning point within 20 oscillation periods")


def rigid_centrifugal(
    omega: float,
    wall_friction: float,
    radius: float = 0.045,
    wall_radius: float = 0.05,
    gravity: float = GRAVITY,
    turns: float = 2.0,
) -> bool:
    """Does a rigid, non-rotating particle started at rest at φ = 0 ride over the top?

    The rigid-contact limit of the DEM (k_n -> inf, γ_s -> inf, dt -> 0): the particle stays
    on the circle of radius R while the normal force per mass n = R φ̇² + g cos φ is positive;
    the wall surface moves at Ω·wall_radius, so a stuck particle orbits at w = Ω·wall_radius/R.
    Phases: slipping behind the wall (friction +μ_w n, eq. one_part1), stuck (φ̇ = w while
    g |sin φ| <= μ_w n), slipping ahead (friction -μ_w n).  Returns True if it completes
    ``turns`` revolutions without n reaching 0 (detachment) and without turning back.
    The defaults are R = 0.045 m, wall_radius = 0.05 m (D = 0.1 m, d = 0.01 m).
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    mu, g, R = float(wall_friction), gravity, radius
    w = omega * wall_radius / R
    phi, rate, mode = 0.0, 0.0, -1  # -1 slower than the wall, 0 stuck, +1 faster
    goal = 2.0 * math.pi * turns
    for _ in range(200):
        if phi >= goal:
            return True
        if mode == 0:
            def excess(p):
                return g * abs(math.sin(p)) - mu * (R * w * w + g * math.cos(p))
            grid = np.linspace(phi, phi + 2.0 * math.pi, 4001)
            values = np.array([excess(p) for p in grid])
            above = np.nonzero(values[1:] > 0.0)[0]
            if above.size == 0:
                return True  # sticks all the way round
            j = int(above[0]) + 1
            phi = brentq(excess, grid[j - 1], grid[j], xtol=1e-13) if values[j - 1] <= 0 else grid[j]
            mode = -1 if math.sin(phi) > 0 else 1
            rate = w * (1.0 - 1e-12 * mode)
            continue
        sign = 1.0 if mode == -1 else -1.0

        def rhs(_t, y, sign=sign):
            return [y[1], (-g * math.sin(y[0]) + sign * mu * (g * math.cos(y[0]) + R * y[1] ** 2)) / R]

        def catch(_t, y):
            return y[1] - w

        def detach(_t, y):
            return R * y[1] ** 2 + g * math.cos(y[0])

        def turn(_t, y):
            return y[1]

        catch.terminal = detach.terminal = turn.terminal = True  # type: ignore[attr-defined]
        catch.direction = 1.0 if mode == -1 else -1.0  # type: ignore[attr-defined]
        detach.direction = turn.direction = -1.0  # type: ignore[attr-defined]
        sol = solve_ivp(rhs, (0.0, 20.0), [phi, rate], events=[catch, detach, turn], rtol=1e-11, atol=1e-12,
                        max_step=1e-3)
        if sol.t_events[1].size or sol.t_events[2].size or not sol.t_events[0].size:
            return False
        phi, rate = float(sol.y_events[0][0][0]), w
        n = R * w * w + g * math.cos(phi)
        if g * abs(math.sin(phi)) <= mu * n:
            mode = 0
        else:
            mode = 1 if -g * math.sin(phi) > mu * n else -1
            rate = w * (1.0 + 1e-12 * mode)
    return phi >= goal


def rigid_critical_omega(
    wall_friction: float = 0.9, tolerance: float = 1e-4, radius: float = 0.045, wall_radius: float = 0.05
) -> float:
    """Lowest Ω [rad/s] at which :func:`rigid_centrifugal` holds (bisection to ``tolerance``).

    Bracketed by contact over the top (:func:`omega_contact_over_top`, 13.3 rad/s) and sticking
    all the way round (:func:`omega_stick_all_round`, 16.2 rad/s at μ_w = 0.9).
    """
    low = omega_contact_over_top(radius, wall_radius)
    high = omega_stick_all_round(wall_friction, radius, wall_radius) * 1.001
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if rigid_centrifugal(mid, wall_friction, radius, wall_radius) else (mid, high)
    return 0.5 * (low + high)
