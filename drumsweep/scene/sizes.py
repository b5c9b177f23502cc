"""Particle sizes and counts: masses, size distributions, how many particles a drum holds, the start lattice."""
from __future__ import annotations

import functools
import math

import numpy as np

#: Area fraction of a settled monodisperse bed: N = fill x this x (D/d)^2 particles fill the
#: fraction ``fill`` of the drum's cross-section (measured by scripts/bed_packing.py).
BED_PACKING_FRACTION = 0.86
#: m ~ r^this: a sphere's mass grows with its volume, a disk's (per metre of length) with its area.
MASS_EXPONENT = {"sphere": 3, "disk": 2}
#: A lognormal size distribution is cut at this many standard deviations of ln d either side.
LOGNORMAL_CUT = 2.0


def particle_mass_inertia(shape: str, radius: float, density: float) -> tuple[float, float]:
    """Mass [kg] and moment of inertia [kg m^2]; a disk is per metre of length."""
    if shape == "sphere":
        mass = density * 4.0 / 3.0 * math.pi * radius**3
        return mass, 0.4 * mass * radius**2
    mass = density * math.pi * radius**2
    return mass, 0.5 * mass * radius**2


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
