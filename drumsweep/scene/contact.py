"""Contact constants of the resolved scene: damping, contact times, the Hertz impact, shear and rolling.

Contact model (paper eqs. fn and fs).  For a contact of effective mass m_eff (m for the
wall, m/2 for a pair of equal particles):

    omega0 = sqrt(k_n / m_eff),  beta = -ln(e_n) omega0 / sqrt(pi^2 + ln^2 e_n),
    gamma_n = 2 m_eff beta,      t_c = pi / sqrt(omega0^2 - beta^2).

The tangential mass of a contact is m_t = 1 / (1/m + r^2/I) for a rotating particle (2m/7
for a sphere) and m for a non-rotating one; a pair has half of it.  The default shear
coefficient of the paper's viscous law is gamma_s = 5 m_t,wall / t_c,wall: its creep speed at
a tangential load m g, g t_c / 5 ~ 2 mm/s, is small against any wall speed of interest, so
sticking is Coulomb-limited, and gamma_s dt / m_t stays ~0.2 at the default dt.  Under the
Hertz law t_c is that of an impact at ``HERTZ_REFERENCE_SPEED``, so gamma_s does not change
with the drum's speed.  The spring law's dashpot is 2 zeta_t sqrt(m_t k_t) per contact instead,
zeta_t = beta / omega0 of the normal law by default (``damping_ratio``).

The Hertz law from a material (Young's modulus E, Poisson's ratio nu, the wall of the same
material; Johnson 1985, Di Renzo & Di Maio 2004):

    E* = E / (2 (1 - nu^2)),   G = E / (2 (1 + nu)),   G* = G / (2 (2 - nu)),
    k_h = 4/3 E* sqrt(R_eff),  R_eff = r R_drum / (R_drum - r) (wall, concave), r_i r_j / (r_i + r_j) (pair),
    Mindlin:  k_t = 8 G* a,    a = sqrt(R_eff h),  so  k_t / (k_h sqrt h) = 6 G* / E* = 3 (1 - nu) / (2 - nu).
"""
from __future__ import annotations

import functools
import math

from ..config import Contact


def damping_rate(stiffness: float, effective_mass: float, restitution: float) -> float:
    """beta [1/s] of a linear spring-dashpot that gives restitution e_n."""
    omega0 = math.sqrt(stiffness / effective_mass)
    log_e = math.log(restitution)
    return -log_e * omega0 / math.sqrt(math.pi**2 + log_e**2)


def normal_damping(stiffness: float, effective_mass: float, restitution: float) -> float:
    """gamma_n = 2 m_eff beta [N s/m]."""
    return 2.0 * effective_mass * damping_rate(stiffness, effective_mass, restitution)


def damping_ratio(restitution: float) -> float:
    """beta / omega0 = -ln(e_n) / sqrt(pi^2 + ln^2 e_n) of the linear spring-dashpot of restitution e_n."""
    log_e = math.log(restitution)
    return -log_e / math.sqrt(math.pi**2 + log_e**2)


def contact_time(stiffness: float, effective_mass: float, restitution: float) -> float:
    """t_c = pi / sqrt(omega0^2 - beta^2) [s]."""
    omega0_sq = stiffness / effective_mass
    beta = damping_rate(stiffness, effective_mass, restitution)
    return math.pi / math.sqrt(omega0_sq - beta**2)


def clamped_restitution(restitution: float) -> float:
    """e_n of the linear spring-dashpot of restitution ``restitution`` with f_n clamped at 0.

    Clamped, the contact ends when k h + gamma_n h' = 0, i.e. h'' = 0: for h = (v/w_d) e^(-beta t)
    sin(w_d t) at w_d t* = pi - atan(2 beta w_d / (w_d^2 - beta^2)), where the rebound is fastest,
    so e_n = e^(-beta t*) |w_d cos(w_d t*) - beta sin(w_d t*)| / w_d, above the unclamped e_n
    (which ends at w_d t = pi, having lost the dashpot's pull).  A function of e_n alone.
    """
    zeta = damping_ratio(restitution)
    ratio = zeta / math.sqrt(1.0 - zeta**2)  # beta / w_d
    phase = math.pi - math.atan(2.0 * ratio / (1.0 - ratio**2))
    return math.exp(-ratio * phase) * abs(math.cos(phase) - ratio * math.sin(phase))


@functools.lru_cache(maxsize=64)
def hertz_impact(damping_factor: float, step: float = 1e-3, clamp: bool = False) -> tuple[float, float, float]:
    """(e_n, contact time, largest overlap) of x'' = -x^1.5 - alpha x^0.25 x', x(0) = 0, x'(0) = 1
    (with ``clamp`` the force is max(x^1.5 + alpha x^0.25 x', 0), and the contact ends when it is 0).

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
        force = x * root + damping_factor * math.sqrt(root) * rate
        return -max(force, 0.0) if clamp else -force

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


#: The impact speed whose Hertz contact time sets the Hertz law's default gamma_s [m/s] (dt and the
#: stability limits take the largest expected impact instead).
HERTZ_REFERENCE_SPEED = 1.0

#: k_h of the Hertz law when neither contact.hertz_stiffness nor E and nu are given [N/m^1.5].
DEFAULT_HERTZ_STIFFNESS = 5.7e5


def tangential_mass(mass: float, inertia: float, radius: float, rotating: bool) -> float:
    """m_t = 1 / (1/m + r^2/I) of a wall contact (m without rotation) [kg]; a pair of equal particles has half."""
    return 1.0 / (1.0 / mass + radius**2 / inertia) if rotating else mass


def default_tangential_damping(c: Contact, mass: float, inertia: float, radius: float, rotating: bool,
                               wall_stiffness: float) -> float:
    """gamma_s = 5 m_t / t_c of a wall contact of a particle of this mass, inertia and radius
    (m_t its tangential mass, ``wall_stiffness`` its k_n or k_h): sticking is Coulomb-limited, far
    below the stability limit.  Under the Hertz law t_c is that of an impact at
    ``HERTZ_REFERENCE_SPEED``.  (Cheap to repeat: the Hertz impact it scales is cached, ``hertz_impact``.)"""
    if c.normal == "hertz":
        t_c = hertz_contact(wall_stiffness, mass, hertz_damping_factor(c.restitution), HERTZ_REFERENCE_SPEED)[0]
    else:
        t_c = contact_time(c.stiffness, mass, c.restitution)
    return 5.0 * tangential_mass(mass, inertia, radius, rotating) / t_c


def spring_damping(ratio: float, tangential: float, stiffness: float) -> float:
    """gamma_s = 2 zeta_t sqrt(m_t k_t) [N s/m] of a tangential spring-dashpot of damping ratio ``ratio``."""
    return 2.0 * ratio * math.sqrt(tangential * stiffness)


def effective_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """E* = E / (2 (1 - nu^2)) of two bodies of the same material [Pa]."""
    return youngs_modulus / (2.0 * (1.0 - poisson_ratio**2))


def effective_shear_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """G* = G / (2 (2 - nu)), G = E / (2 (1 + nu)), of two bodies of the same material [Pa]."""
    return youngs_modulus / (2.0 * (1.0 + poisson_ratio)) / (2.0 * (2.0 - poisson_ratio))


def mindlin_ratio(poisson_ratio: float) -> float:
    """k_t / (k_h sqrt h) = 8 G* / (4/3 E*) = 3 (1 - nu) / (2 - nu) of Mindlin's spring on a Hertz contact."""
    return 3.0 * (1.0 - poisson_ratio) / (2.0 - poisson_ratio)


def wall_radius(radius: float, drum_radius: float) -> float:
    """R_eff = r R_drum / (R_drum - r) of a particle inside the drum's (concave) wall [m]."""
    return radius * drum_radius / (drum_radius - radius)


def hertz_stiffnesses(c: Contact, radius: float, drum_radius: float) -> tuple[float, float]:
    """(k_h of a wall contact, of a pair of two particles) of radius ``radius`` [N/m^1.5]: 4/3 E*
    sqrt(R_eff) from E and nu, else contact.hertz_stiffness (or its default) for both."""
    if c.youngs_modulus is None:
        k_h = c.hertz_stiffness if c.hertz_stiffness is not None else DEFAULT_HERTZ_STIFFNESS
        return k_h, k_h
    modulus = 4.0 / 3.0 * effective_modulus(c.youngs_modulus, c.poisson_ratio)
    return modulus * math.sqrt(wall_radius(radius, drum_radius)), modulus * math.sqrt(0.5 * radius)


def mindlin_damping_scale(ratio: float, alpha: float, tangential_share: float, poisson_ratio: float) -> float:
    """x = gamma_t / (alpha sqrt(m_eff k_h) h^0.25) of Mindlin's dashpot: 2 zeta_t sqrt(kappa rho) / alpha,
    kappa = m_t / m_eff (``tangential_share``), rho = ``mindlin_ratio``; then every contact's tangential
    damping ratio gamma_t / (2 sqrt(m_t k_t)) is ``ratio``, at every overlap (0 if ``ratio`` is 0)."""
    if ratio == 0.0:
        return 0.0
    return 2.0 * ratio * math.sqrt(tangential_share * mindlin_ratio(poisson_ratio)) / alpha


def rolling_constants(c: Contact, mass: float, inertia: float, radius: float, rotating: bool) -> dict[str, float]:
    """k_r and C_r of a wall and of a pair contact (Ai et al. 2011): k_r = 2.25 k_n mu_r^2 r_eff^2
    (their 3D rolling stiffness; r_eff = r at the wall, r/2 for a pair of equal particles) and
    C_r = rolling_damping x 2 sqrt(I_r k_r), I_r the moment of inertia about the contact point,
    I + m r^2 at the wall and half of it for a pair.  Zeros without rolling friction.  (constant_torque's
    C_r depends on dt: ``stability.constant_torque_damping``.)
    """
    out = {}
    for kind, r_eff, inertia_r in (("wall", radius, inertia + mass * radius**2),
                                   ("pair", 0.5 * radius, 0.5 * (inertia + mass * radius**2))):
        k_r = 2.25 * c.stiffness * c.rolling_friction**2 * r_eff**2 if rotating else 0.0
        out[f"rolling_stiffness_{kind}"] = k_r
        out[f"rolling_damping_{kind}"] = c.rolling_damping * 2.0 * math.sqrt(inertia_r * k_r)
    return out

