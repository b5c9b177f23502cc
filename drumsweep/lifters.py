"""The lifter bars of a lifted shell, in Python: their outline (to draw them), and whether they fit.

A lifter is a bar on the shell that turns with it, symmetric about its centre line: a top of
width w at H inward of the shell (its two corners at distance R_drum - H from the axis along the
centre line, w/2 either side of it) and two faces that lean out from the top's corners, at alpha
from the radial direction, down to the shell, where its base is the wider.  The L lifters are
evenly spaced; lifter k's centre line is at the drum-frame angle (k + 1/2) 2 pi / L in phi's
convention (from the downward vertical, counter-clockwise), so at t = 0 none is at the bottom.
The kernels hold the same geometry (``kernels.lifter_geometry``, ``lifter_feature``); this module
needs no compiled code, so the config check runs without numba compiling anything.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class LifterShape(NamedTuple):
    """L lifters of height H [m], top width w [m] and face angle alpha [rad] in a drum of radius R_drum [m]."""

    count: int
    height: float
    width: float
    face_angle: float
    drum_radius: float

    @property
    def spacing(self) -> float:
        """The angle between neighbouring lifters [rad]."""
        return 2.0 * math.pi / self.count

    def corner(self) -> tuple[float, float]:
        """The right top corner in the lifter's frame: (s, rho) = (w/2, R_drum - H)."""
        return 0.5 * self.width, self.drum_radius - self.height

    def face_length(self) -> float:
        """The length of a face from its top corner to the shell [m] (nan if the corner is outside the drum)."""
        s0, rho0 = self.corner()
        b = s0 * math.sin(self.face_angle) + rho0 * math.cos(self.face_angle)
        c = s0 * s0 + rho0 * rho0 - self.drum_radius**2
        return -b + math.sqrt(b * b - c) if b * b >= c else math.nan

    def base(self) -> tuple[float, float]:
        """The right face's foot on the shell, (s, rho) in the lifter's frame."""
        s0, rho0 = self.corner()
        length = self.face_length()
        return s0 + length * math.sin(self.face_angle), rho0 + length * math.cos(self.face_angle)

    def base_half_angle(self) -> float:
        """Half the angle the lifter's base spans at the axis [rad]."""
        s, rho = self.base()
        return math.atan2(s, rho)

    def gap(self) -> float:
        """The narrowest free width between two neighbouring lifters [m]: the shortest distance between
        the right face of one and the left face of the next (by symmetry, twice the distance of the right
        face from the mid-line between them)."""
        s0, rho0 = self.corner()
        s1, rho1 = self.base()
        half = 0.5 * self.spacing  # the mid-line, at half the spacing from the centre line

        def beyond(s: float, rho: float) -> float:  # the distance of (s, rho) from the mid-line, toward the lifter
            return rho * math.sin(half) - s * math.cos(half)

        return 2.0 * min(beyond(s0, rho0), beyond(s1, rho1))

    def outline(self, angle: float = 0.0, arc_points: int = 6) -> list[np.ndarray]:
        """Each lifter's outline in the lab frame, the drum turned by ``angle`` [rad]: (P, 2) arrays, the
        left foot, the two top corners, the right foot, and the shell's arc back under the base."""
        s0, rho0 = self.corner()
        s1, rho1 = self.base()
        base = math.atan2(s1, rho1)
        arc = np.linspace(base, -base, arc_points)
        local = np.array([(-s1, rho1), (-s0, rho0), (s0, rho0), (s1, rho1)]
                         + [(self.drum_radius * math.sin(a), self.drum_radius * math.cos(a)) for a in arc[1:-1]])
        shapes = []
        for k in range(self.count):
            theta = angle + (k + 0.5) * self.spacing
            radial = np.array([math.sin(theta), -math.cos(theta)])
            tangent = np.array([math.cos(theta), math.sin(theta)])
            shapes.append(local[:, :1] * tangent + local[:, 1:] * radial)
        return shapes

    def clearance(self, x: float, y: float, angle: float = 0.0) -> float:
        """The distance of the point (x, y) from the nearest lifter's surface, the drum turned by ``angle``
        [m] (< 0 inside it): from the nearest lifter by angle, its faces and top as segments."""
        phi = math.atan2(x, -y) - angle
        k = math.floor(phi / self.spacing)
        delta = phi - (k + 0.5) * self.spacing
        dist = math.hypot(x, y)
        p = np.array([abs(dist * math.sin(delta)), dist * math.cos(delta)])  # folded onto the right half
        s0, rho0 = self.corner()
        s1, rho1 = self.base()
        corner, foot, middle = np.array([s0, rho0]), np.array([s1, rho1]), np.array([0.0, rho0])
        nearest = min(_segment_distance(p, middle, corner), _segment_distance(p, corner, foot))
        inside = p[1] > rho0 and (p - corner) @ np.array([foot[1] - corner[1], corner[0] - foot[0]]) < 0
        return -nearest if inside else nearest

    def area(self) -> float:
        """The cross-section of one lifter [m^2]: the trapezoid between the top and the base's chord, and the
        shell's segment under it."""
        s0, rho0 = self.corner()
        s1, rho1 = self.base()
        trapezoid = (s0 + s1) * (rho1 - rho0)
        half = math.atan2(s1, rho1)
        segment = self.drum_radius**2 * (half - 0.5 * math.sin(2.0 * half))
        return trapezoid + segment


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The distance of the point ``p`` from the segment ``a`` - ``b``."""
    along = b - a
    t = min(max(float((p - a) @ along) / float(along @ along), 0.0), 1.0)
    return float(np.hypot(*(p - a - t * along)))


def fit_problem(shape: LifterShape, particle_diameter: float) -> str:
    """Why the lifters do not fit the drum ('' if they do): the top's corners must lie inside the
    drum and leave it room (H below the radius less a particle diameter), and neighbouring lifters
    must leave a particle diameter between them, so that a particle touches one lifter at a time."""
    key = "scene.drum.lifters"
    s0, rho0 = shape.corner()
    if shape.height >= shape.drum_radius - particle_diameter:
        return (f"{key}.height: {shape.height:g} m leaves no room for a particle of d = {particle_diameter:g} m "
                f"inside the lifters (at most R_drum - d = {shape.drum_radius - particle_diameter:.4g} m)")
    if math.hypot(s0, rho0) >= shape.drum_radius:
        return (f"{key}.width: a top {shape.width:g} m wide at {rho0:.4g} m from the axis sticks out of the "
                f"drum (D = {2 * shape.drum_radius:g} m); use a narrower top or a higher lifter")
    gap = shape.gap()
    if gap < particle_diameter:
        base = 2.0 * shape.base()[0]
        return (f"{key}.count: {shape.count} lifters with bases {base:.3g} m wide leave {max(gap, 0.0):.3g} m "
                f"between neighbours, less than a particle diameter d = {particle_diameter:g} m; use fewer or "
                "narrower lifters, or a smaller face_angle_deg")
    return ""


def describe(shape: LifterShape, particle_diameter: float) -> str:
    """The lifters in words, for ``drumsweep check``."""
    diameter = 2.0 * shape.drum_radius
    return (f"{shape.count} bars turning with the shell, H = {shape.height:g} m ({100 * shape.height / diameter:.3g} "
            f"% of D, {shape.height / particle_diameter:.3g} d), top {shape.width:g} m, faces at "
            f"{math.degrees(shape.face_angle):g} deg from the radial (base {2 * shape.base()[0]:.3g} m); "
            f"{shape.gap():.3g} m between neighbours; contacts with their faces and corners under the wall's "
            "laws (one lifter contact per particle, its own history)")
