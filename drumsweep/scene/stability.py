"""Stability limits of the time step: the linear modes of the most-contacted particle a scene can have.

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
import math
from dataclasses import dataclass

import numpy as np

from .contact import damping_rate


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
                  normal_contacts: tuple[float, float, float, float] | None = None,
                  lifted: bool = False) -> ContactModes:
    """The normal and tangential modes whose one-step stability sets the limits (see the module docstring).

    A pure function of the resolved numbers.  Each configuration also lists the smaller ones it
    contains (the wall alone, an isolated pair), so the limits never rise with N.
    ``normal_contacts`` = (k wall, gamma wall, k pair, gamma pair) replaces the linear law's
    k_n and gamma_n by a linearised law's (the Hertz law at its largest overlap).  A ``lifted``
    shell adds a particle in the corner of the shell and a lifter's face: two wall contacts, whose
    modes are at most twice the wall's (2 k_n / m, 2 gamma_s / m_t; a ring or a bed exceeds them).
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
    if lifted:
        corner_k, corner_c = normal[0][1], normal[0][2]
        normal.append(("shell and lifter", 2.0 * corner_k, 2.0 * corner_c))
    tangential = [("wall", gamma / tangential_wall)]
    if lifted:
        tangential.append(("shell and lifter", 2.0 * gamma / tangential_wall))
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


def constant_torque_stop(count: int) -> float:
    """f: the share of the one-step stop I_eff / dt that constant_torque rolling's dashpot C_r = f I_eff / dt
    takes (I_eff = I at the wall, I/2 for a pair), 1 over the fastest rolling mode of the most-contacted
    particle (``rolling_modes`` with C_r = I_eff / dt): 1 for one particle, 1/3 for a ring
    particle, 2/9 for a packed-bed particle.  No mode then decays faster than to zero in one step, so
    none overshoots (no chatter)."""
    modes = rolling_modes(count, 1.0, (0.0, 1.0), (0.0, 0.5))
    return 1.0 / max(damping for _, _, damping in modes)


def constant_torque_damping(count: int, inertia: float, dt: float) -> dict[str, float]:
    """C_r of constant_torque rolling, wall and pair: f I_eff / dt (``constant_torque_stop``)."""
    share = constant_torque_stop(count)
    return {"rolling_damping_wall": share * inertia / dt, "rolling_damping_pair": share * 0.5 * inertia / dt}
