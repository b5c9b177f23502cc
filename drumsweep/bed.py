"""Outcomes of a bed: the form of motion of many particles in a drum, from the sample arrays.

A run with ``BED_MIN_COUNT`` particles or more, or given by a filling degree, is a bed.  Every
measure is taken over the **window**: the samples of the second half of the simulated time
(the first half is the transient from the settled bed at rest).  Angles are measured like
phi: from the downward vertical, positive in the drum's turning direction (Omega > 0 turns
counter-clockwise and drags the bed up on the +x side).

Measures (each an outcome column, see ``result.OUTCOME_COLUMNS``):

* ``centrifuged_fraction``: the fraction of particles riding with the wall over the window:
  their unwrapped angle phi advanced by at least ``outcome.min_orbit_rate`` times the drum's
  turn (the ring criterion's threshold, 0.5 by default: a ring rolling along the wall counts,
  as it does for the centrifugal state of a few particles), and by at least one whole
  revolution, so that they went round the drum (over a shorter span a bed turning rigidly
  with the wall would count too), and whose distance from the drum's axis stayed within
  ``RIDING_RADIAL_SPREAD`` diameters (they kept their layer: a particle circulating in a bed
  that covers the axis goes round it too, but from the wall to the free surface and back).
  0 if the drum turned less than that.
* ``flight_fraction``: the fraction of particle-samples in the window at which the particle
  is in a long free flight: no contact (wall or particle) and farther than
  ``outcome.free_flight_gap`` from the wall at that sample and at every sample of the
  ``FLIGHT_TIME`` before it (a throw: 0.1 s of free fall covers 1.2 cm, while the free
  paths in a dense flowing layer are far shorter).
* ``wall_speed_ratio``: over the particle-samples on the wall (gap <= the gap tolerance), the
  median of the speed of the particle's surface at its wall contact, v.t + w r (the speed
  the contact law compares with the wall's), divided by the wall's speed Omega D/2.  1 where
  the wall carries the particles it touches, rolling or not; near 0 for a bed sliding on it.
* flowing particles: at each sample the rigid motion (v_0 + omega z x (x - x_c)) that fits
  the velocities of the particles touching something best (least squares) is taken as the
  bed's own; a particle flows if its velocity differs from it by more than
  ``FLOW_SPEED_FACTOR`` sqrt(g d).  ``flowing_fraction`` is the median over the window of the
  fraction of those particles that flow (the size of the flowing layer);
  ``resting_fraction`` the fraction of the window's samples at which less than
  ``RESTING_FLOW`` of them flow (the bed moves as one block: between avalanches).
* ``dynamic_angle_deg``: the mean over the window of the bed angle, the angle of the centre
  of mass of all particles seen from the drum centre, atan2(x_c, -y_c).  For a flat free
  surface the centre of mass lies on the chord's perpendicular bisector, so this is the
  surface's inclination exactly; a curved surface (material raised along the rising wall)
  gives its mean.  NaN for a centrifuging bed.

Form of motion (Mellmann 2001's names), the first that applies:

    centrifuging   centrifuged_fraction >= CENTRIFUGED_FRACTION
    cataracting    flight_fraction >= CATARACT_FLIGHT_FRACTION
    slipping       wall_speed_ratio < SLIP_SPEED_RATIO
    slumping       resting_fraction >= SLUMP_RESTING_FRACTION  (the flow stops between avalanches)
    cascading      flowing_fraction >= CASCADE_FLOWING_FRACTION (a thick flowing layer)
    rolling        otherwise (a thin layer that never stops)

``FORMS`` lists them in the order they follow as Omega rises at a fixed fill.  The numbers
behind the thresholds, and the forms against Mellmann's Froude ranges: docs/beds.md.
"""
from __future__ import annotations

import math

import numpy as np

#: A run with this many particles or more (or given by ``particles.fill``) is a bed.
BED_MIN_COUNT = 50
#: The version of the criteria below, part of a bed's run id (``ResolvedScene.to_dict``), so that
#: a sweep never reuses a bed run measured by older criteria.  2: riding with the wall keeps the layer;
#: 3: the window is the second half of time.end (a bed runs at least that long: no early stop before).
BED_CRITERIA_VERSION = 3
#: Forms of motion in the order they follow as Omega rises at a fixed fill.
FORMS = ("slipping", "slumping", "rolling", "cascading", "cataracting", "centrifuging")
#: The whole bed is centrifuged when at least this fraction of it rides with the wall.
CENTRIFUGED_FRACTION = 0.95
#: A particle riding with the wall keeps its layer: its distance from the drum's axis varies by
#: at most this many diameters over the window.  A particle that circulates in a bed covering
#: the axis (fill above 0.5) also goes round it, but between the wall and the free surface.
RIDING_RADIAL_SPREAD = 1.0
#: A free flight counts from this long without any contact [s].
FLIGHT_TIME = 0.1
#: Cataracting: at least this fraction of the particle-samples in long free flights.
CATARACT_FLIGHT_FRACTION = 0.05
#: Slipping: the particles' surfaces at the wall move at less than this fraction of the wall's speed.
SLIP_SPEED_RATIO = 0.5
#: A particle flows if its speed relative to the bed's rigid motion exceeds this times sqrt(g d).
FLOW_SPEED_FACTOR = 0.25
#: The bed rests (moves as one block) at a sample where less than this fraction of it flows.
RESTING_FLOW = 0.02
#: Slumping: the bed rests at least this fraction of the window.
SLUMP_RESTING_FRACTION = 0.2
#: Cascading: at least this fraction of the bed flows (median over the window).
CASCADE_FLOWING_FRACTION = 0.3
#: Bed columns of a run that is no bed (or failed).
EMPTY = {"form_of_motion": "", "dynamic_angle_deg": math.nan, "centrifuged_fraction": math.nan,
         "flight_fraction": math.nan, "wall_speed_ratio": math.nan, "flowing_fraction": math.nan,
         "resting_fraction": math.nan}


def is_bed(scene) -> bool:
    """Whether a resolved scene is a bed (given by a fill, or ``BED_MIN_COUNT`` particles or more)."""
    return scene.fill is not None or scene.count >= BED_MIN_COUNT


def window_start(time: np.ndarray) -> int:
    """First sample of the window: the second half of the simulated time."""
    return int(np.searchsorted(time, 0.5 * float(time[-1]) - 1e-12))


def riding(advance: np.ndarray, turn: float, radial_range: np.ndarray, min_rate: float,
           radius: float | np.ndarray) -> np.ndarray:
    """Which particles rode with the wall over a span: their angle advanced (``advance`` [rad],
    counted in the drum's direction) by >= max(min_rate x |drum turn|, 2 pi), and their distance
    from the drum's axis varied (``radial_range`` [m]) by at most ``RIDING_RADIAL_SPREAD``
    diameters (``radius`` [m]: one for all or one per particle)."""
    need = max(min_rate * abs(turn), 2.0 * math.pi)
    return (advance >= need) & (radial_range <= RIDING_RADIAL_SPREAD * 2.0 * np.asarray(radius))


def centrifuged_fraction(phi: np.ndarray, drum: np.ndarray, start: int, min_rate: float,
                         pos: np.ndarray, radius: float | np.ndarray) -> float:
    """Fraction of particles riding with the wall (``riding``) from sample ``start`` to the last:
    ``phi`` (S, N) unwrapped, ``drum`` (S,), ``pos`` (S, N, 2)."""
    turn = float(drum[-1] - drum[start])
    direction = 1.0 if turn >= 0 else -1.0
    distance = np.hypot(pos[start:, :, 0], pos[start:, :, 1])
    return float(np.mean(riding(direction * (phi[-1] - phi[start]), turn,
                                distance.max(axis=0) - distance.min(axis=0), min_rate, radius)))


def airborne(pos: np.ndarray, contacts: np.ndarray, drum_radius: float, radius: float | np.ndarray,
             free_flight_gap: float) -> np.ndarray:
    """(S, N) bool: no contact at all and farther than ``free_flight_gap`` from the wall."""
    gap = drum_radius - radius - np.hypot(pos[..., 0], pos[..., 1])
    return ((contacts >> 1) == 0) & (gap > free_flight_gap)


def count_flights(run: np.ndarray, flying: np.ndarray, start: int, samples: int) -> tuple[np.ndarray, int]:
    """Advance the per-particle flight lengths ``run`` (N,) over ``flying`` (S, N) (``airborne``);
    returns the new lengths and the particle-samples from sample ``start`` on in a flight of
    ``samples`` samples so far."""
    counted = 0
    for sample in range(flying.shape[0]):
        run = np.where(flying[sample], run + 1, 0)
        if sample >= start:
            counted += int(np.count_nonzero(run >= samples))
    return run, counted


def flight_fraction(pos: np.ndarray, contacts: np.ndarray, start: int, drum_radius: float, radius: float | np.ndarray,
                    free_flight_gap: float, samples: int) -> float:
    """Fraction of particle-samples from ``start`` in a contactless flight of ``samples`` samples so far
    (``radius`` [m]: one for all, or one per particle)."""
    flying = airborne(pos, contacts, drum_radius, radius, free_flight_gap)
    _, counted = count_flights(np.zeros(flying.shape[1], dtype=np.int64), flying, start, samples)
    total = (flying.shape[0] - start) * flying.shape[1]
    return counted / total if total else math.nan


def wall_surface_speeds(pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, contacts: np.ndarray,
                        radius: float | np.ndarray) -> np.ndarray:
    """(v.t + w r) [m/s] of every particle-sample on the wall, in sample order: over the window,
    their median / (Omega D/2) is ``wall_speed_ratio``."""
    x, y = pos[..., 0], pos[..., 1]
    rho = np.hypot(x, y)
    on_wall = (contacts & 1).astype(bool) & (rho > 0)
    along = (x * vel[..., 1] - y * vel[..., 0]) / np.where(rho > 0, rho, 1.0)  # t = z x n
    return (along + spin * radius)[on_wall]


def flowing_fractions(pos: np.ndarray, vel: np.ndarray, contacts: np.ndarray, flow_speed: float) -> np.ndarray:
    """Per sample: the fraction of the particles touching something whose velocity differs from
    the best-fitting rigid motion of those particles by more than ``flow_speed`` (nan if none touch)."""
    out = np.full(pos.shape[0], np.nan)
    for sample in range(pos.shape[0]):
        keep = (contacts[sample] >> 1) > 0
        if np.count_nonzero(keep) < 3:
            continue
        p, v = pos[sample, keep], vel[sample, keep]
        q = p - p.mean(axis=0)
        dv = v - v.mean(axis=0)
        spread = float(np.sum(q * q))
        rate = float(np.sum(q[:, 0] * dv[:, 1] - q[:, 1] * dv[:, 0])) / spread if spread > 0 else 0.0
        rx = dv[:, 0] + rate * q[:, 1]
        ry = dv[:, 1] - rate * q[:, 0]
        out[sample] = float(np.mean(rx * rx + ry * ry > flow_speed * flow_speed))
    return out


def bed_angles(pos: np.ndarray) -> np.ndarray:
    """The bed angle [rad] per sample: the angle of the centre of mass of all particles, atan2(x_c, -y_c)."""
    centre = pos.mean(axis=1)
    return np.arctan2(centre[:, 0], -centre[:, 1])


def classify(centrifuged: float, flight: float, wall_ratio: float, resting: float, flowing: float) -> str:
    """The form of motion from the measures (the first criterion that applies; see the module docstring)."""
    if centrifuged >= CENTRIFUGED_FRACTION:
        return "centrifuging"
    if flight >= CATARACT_FLIGHT_FRACTION:
        return "cataracting"
    if wall_ratio < SLIP_SPEED_RATIO:
        return "slipping"
    if resting >= SLUMP_RESTING_FRACTION:
        return "slumping"
    if flowing >= CASCADE_FLOWING_FRACTION:
        return "cascading"
    return "rolling"


class BedRecorder:
    """The bed's measures of one run, gathered sample by sample as the run goes (``add``), so
    that no sample is kept but what a median needs: per sample of the window the flowing
    fraction and the bed angle, and the surface speeds of the particles on the wall.

    The window starts at the first sample at or after ``window_time`` [s] (the engine: half of
    time.end; ``bed_outcomes``: half of the last sample's time).  Per particle it keeps the
    angle at the window's start and the range of its distance from the axis since, and the
    length of its current contactless flight (counted from the run's start).
    """

    def __init__(self, scene, window_time: float, sample_interval: float):
        self.scene = scene
        self.window_time = window_time
        self.flight_samples = max(2, math.ceil(FLIGHT_TIME / sample_interval - 1e-9) + 1)
        self.flow_speed = FLOW_SPEED_FACTOR * math.sqrt(scene.gravity * 2.0 * scene.radius)
        self.radius = np.asarray(scene.particle_radii)
        self.run = np.zeros(self.radius.size, dtype=np.int64)  # samples of the current contactless flight, per particle
        self.samples = 0  # samples seen
        self.start: int | None = None  # the window's first sample
        self.phi_start = self.drum_start = self.phi_last = None
        self.drum_last = math.nan
        self.distance_min = self.distance_max = None
        self.flying = 0  # particle-samples of the window in a long flight
        self.flows: list[np.ndarray] = []  # per window sample: the flowing fraction
        self.angles: list[np.ndarray] = []  # per window sample: the bed angle
        self.surface: list[np.ndarray] = []  # surface speeds of the particles on the wall, per window sample

    def add(self, time: np.ndarray, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, phi: np.ndarray,
            contacts: np.ndarray, drum: np.ndarray) -> None:
        """Take the next samples: ``time`` (S,), ``pos`` and ``vel`` (S, N, 2), ``spin`` and ``phi``
        (S, N) (phi unwrapped), ``contacts`` (S, N) int (bit 0: on the wall; above: the number of
        contacts), ``drum`` (S,) the drum angle."""
        scene = self.scene
        first = self.samples
        self.samples += time.size
        flying = airborne(pos, contacts, scene.drum_radius, self.radius, scene.free_flight_gap)
        inside = np.nonzero(time >= self.window_time - 1e-12)[0]
        begin = int(inside[0]) if inside.size else time.size
        self.run, counted = count_flights(self.run, flying, begin, self.flight_samples)
        self.flying += counted
        if begin == time.size:
            return
        if self.start is None:
            self.start = first + begin
            self.phi_start, self.drum_start = phi[begin].copy(), float(drum[begin])
            distance = np.hypot(pos[begin, :, 0], pos[begin, :, 1])
            self.distance_min, self.distance_max = distance.copy(), distance.copy()
        window = slice(begin, None)
        distance = np.hypot(pos[window, :, 0], pos[window, :, 1])
        self.distance_min = np.minimum(self.distance_min, distance.min(axis=0))
        self.distance_max = np.maximum(self.distance_max, distance.max(axis=0))
        self.phi_last, self.drum_last = phi[-1].copy(), float(drum[-1])
        self.flows.append(flowing_fractions(pos[window], vel[window], contacts[window], self.flow_speed))
        self.angles.append(bed_angles(pos[window]))
        self.surface.append(wall_surface_speeds(pos[window], vel[window], spin[window], contacts[window], self.radius))

    def outcomes(self) -> dict:
        """The bed columns of the run (``EMPTY`` keys); ``EMPTY`` with fewer than three samples."""
        scene = self.scene
        if self.samples < 3 or self.start is None:
            return dict(EMPTY)
        turn = self.drum_last - self.drum_start
        direction = 1.0 if turn >= 0 else -1.0
        centrifuged = float(np.mean(riding(direction * (self.phi_last - self.phi_start), turn,
                                           self.distance_max - self.distance_min, scene.min_orbit_rate, self.radius)))
        total = (self.samples - self.start) * self.radius.size
        flight = self.flying / total if total else math.nan
        surface = np.concatenate(self.surface)
        wall_ratio = (float(np.median(surface) / (scene.omega * scene.drum_radius))
                      if scene.omega != 0 and surface.size else math.nan)
        flows = np.concatenate(self.flows)
        finite = np.isfinite(flows)
        flowing = float(np.nanmedian(flows)) if finite.any() else math.nan
        resting = float(np.mean(flows[finite] < RESTING_FLOW)) if finite.any() else math.nan
        form = classify(centrifuged, flight, 1.0 if math.isnan(wall_ratio) else wall_ratio,
                        0.0 if math.isnan(resting) else resting, 0.0 if math.isnan(flowing) else flowing)
        angle = math.degrees(float(np.mean(np.concatenate(self.angles))))
        return {
            "form_of_motion": form,
            "dynamic_angle_deg": math.nan if form == "centrifuging" else angle,
            "centrifuged_fraction": centrifuged,
            "flight_fraction": flight,
            "wall_speed_ratio": wall_ratio,
            "flowing_fraction": flowing,
            "resting_fraction": resting,
        }


def bed_outcomes(scene, time: np.ndarray, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, phi: np.ndarray,
                 contacts: np.ndarray, drum: np.ndarray) -> dict:
    """The bed columns (``EMPTY`` keys) of recorded samples, measured over the second half of
    ``time``: a ``BedRecorder`` fed all of them at once.

    ``time`` (S,), ``pos`` and ``vel`` (S, N, 2), ``spin`` and ``phi`` (S, N) (phi unwrapped),
    ``contacts`` (S, N) int (bit 0: on the wall; above: the number of contacts), ``drum`` (S,)
    the drum angle.
    """
    if time.size < 3:
        return dict(EMPTY)
    recorder = BedRecorder(scene, 0.5 * float(time[-1]), float(time[1] - time[0]))
    recorder.add(time, pos, vel, spin, phi, contacts, drum)
    return recorder.outcomes()


def settled_fill(pos: np.ndarray, radius: float, drum_radius: float) -> float:
    """The filling degree a bed at rest occupies: the area of the drum below its free surface
    over the drum's cross-section pi R^2.

    The surface level h is the median, over bins one diameter wide across the middle half of
    the bed's width, of the top of the highest particle in each bin (y + r); the area below
    the chord at height h is R^2 acos(-h/R) + h sqrt(R^2 - h^2).
    """
    x, y = pos[:, 0], pos[:, 1]
    half = 0.25 * (x.max() - x.min())
    middle = 0.5 * (x.max() + x.min())
    edges = np.arange(middle - half, middle + half + 1e-12, 2.0 * radius)
    tops = [y[(x >= a) & (x < b)].max() + radius for a, b in zip(edges[:-1], edges[1:]) if ((x >= a) & (x < b)).any()]
    level = float(np.clip(np.median(tops), -drum_radius, drum_radius))
    area = drum_radius**2 * math.acos(-level / drum_radius) + level * math.sqrt(drum_radius**2 - level**2)
    return area / (math.pi * drum_radius**2)
