"""Outcomes of a bed: the form of motion of many particles in a drum, from the sample arrays.

A run with ``BED_MIN_COUNT`` particles or more, or given by a filling degree, is a bed.  Every
measure is taken over the **window**: the samples of the second half of the simulated time
(the first half is the transient from the settled bed at rest).  Angles are measured like
phi: from the downward vertical, positive in the drum's turning direction (Omega > 0 turns
counter-clockwise and drags the bed up on the +x side).  Omega below is the plateau's.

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
* a **free flight** (``ballistic``): a particle is in flight over the interval between two
  samples if it touches nothing (wall or particle) and is farther than
  ``outcome.free_flight_gap`` from the wall at both, and its velocity changed by gravity's
  g dt alone (to ``BALLISTIC_TOLERANCE`` of it): no contact in between.  A **throw** is a
  flight of at least ``flight_time`` = ``FLIGHT_TIME_FACTOR`` sqrt(D/g), a fall across a
  fraction of the drum (so it scales with the drum; a particle that merely touches nothing
  at the samples is mostly one resting or rolling on others between them).
* ``thrown_fraction``: the fraction of particles thrown at least once in the window;
  ``flight_fraction``: the fraction of the window's particle-samples at which a particle is
  in a flight that has lasted ``flight_time`` so far.
* ``wall_speed_ratio``: over the particle-samples on the wall (gap <= the gap tolerance), the
  median of the speed of the particle's surface at its wall contact, v.t + w r (the speed
  the contact law compares with the wall's), divided by the wall's speed Omega D/2.  1 where
  the wall carries the particles it touches, rolling or not; near 0 for a bed sliding on it.
* the bed's own motion: at each sample the rigid motion (v_0 + omega_b z x (x - x_c)) that
  fits the velocities of the particles touching something best (least squares) is taken as
  the bed's own; a particle flows if its velocity differs from it by more than
  ``FLOW_SPEED_FACTOR`` sqrt(g d).  ``bulk_rotation_ratio`` is the median over the window of
  omega_b / Omega (1 for a bed turning with the drum; a bed whose passive part rises with the
  wall and whose layer flows down the surface turns the same way, 0.22-0.93 at Fr 0.001-1 in
  the beds of docs/beds.md; 0 for a bed that stays where it is); ``flowing_fraction`` the median of the
  fraction of those particles that flow; ``flowing_layer_d`` the median thickness of the
  flowing layer in particle diameters: the flowing particles' area at the settled packing
  (their pi r^2 / ``scene.BED_PACKING_FRACTION``) over the free surface's chord (that of the
  bed's fill, ``surface_chord``), divided by d; ``resting_fraction`` the fraction of the
  window's samples at which less than ``RESTING_FLOW`` of them flow (the bed moves as one block).
* ``dynamic_angle_deg``: the mean over the window of the bed angle, the angle of the centre
  of mass of all particles seen from the drum centre, atan2(x_c, -y_c).  For a flat free
  surface the centre of mass lies on the chord's perpendicular bisector, so this is the
  surface's inclination exactly; a curved surface (material raised along the rising wall)
  gives its mean.  NaN for a centrifuging bed.

Form of motion (Mellmann 2001's names), the first that applies:

    centrifuging   centrifuged_fraction >= CENTRIFUGED_FRACTION
    cataracting    thrown_fraction >= CATARACT_THROWN_FRACTION
    slipping       wall_speed_ratio < SLIP_SPEED_RATIO (the bed slides on the wall), or
                   bulk_rotation_ratio < SLIP_ROTATION_RATIO while resting_fraction >=
                   SLIP_RESTING_FRACTION (the bed stays where it is and does not flow: its wall
                   layer may roll in place)
    slumping       resting_fraction >= SLUMP_RESTING_FRACTION (the bed turns with the drum as a
                   block between flow episodes; a resting bed that does not turn is slipping)
    cascading      flowing_layer_d >= CASCADE_LAYER_DIAMETERS (a thick flowing layer)
    rolling        otherwise (a thin layer that never stops)

``FORMS`` lists them in the order they follow as Omega rises at a fixed fill.  The numbers
behind the thresholds, measured on beds of four D/d and fills (``scripts/bed_forms.py``), and
the forms against Mellmann's Froude ranges: docs/beds.md.

**Riding on a ramp** (``RidingRecorder``; a bed whose drum ramps, spin_up_time or
spin_down_time > 0): every ``RIDING_INTERVAL`` of drum turn (a quarter revolution) the
fraction of particles riding with the wall (``riding``) over the trailing window of the last
``outcome.window_revolutions`` drum revolutions, and the innermost riding particle's distance
from the axis, against Omega at the window's middle (half the window's turn before its end).
A particle that joins the wall without leaving its layer counts once the drum has turned one
revolution since (the advance ``riding`` asks for), one that falls counts no more once it has
moved radially by a diameter: Omega at the window's middle reads both to within about half a
window.  ``riding_thresholds`` reads the ramp's thresholds from the series: the onset (the
riding fraction first reaching ``CENTRIFUGED_FRACTION`` while Omega rises) and the loss (first
falling below it while Omega falls).
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np

#: A run with this many particles or more (or given by ``particles.fill``) is a bed.
BED_MIN_COUNT = 50
#: The version of the criteria below, part of a bed's run id (``ResolvedScene.to_dict``), so that
#: a sweep never reuses a bed run measured by older criteria.  2: riding with the wall keeps the layer;
#: 3: the window is the second half of time.end (a bed runs at least that long: no early stop before);
#: 4: flights are ballistic and scale with sqrt(D/g), cataracting counts thrown particles, slipping
#: includes a bed that neither turns nor flows, cascading asks for a flowing layer in diameters, and a
#: ramping bed records its riding series (the onset and loss columns).
BED_CRITERIA_VERSION = 4
#: Forms of motion in the order they follow as Omega rises at a fixed fill.
FORMS = ("slipping", "slumping", "rolling", "cascading", "cataracting", "centrifuging")
#: The whole bed is centrifuged when at least this fraction of it rides with the wall.
CENTRIFUGED_FRACTION = 0.95
#: A particle riding with the wall keeps its layer: its distance from the drum's axis varies by
#: at most this many diameters over the window.  A particle that circulates in a bed covering
#: the axis (fill above 0.5) also goes round it, but between the wall and the free surface.
RIDING_RADIAL_SPREAD = 1.0
#: A throw is a free flight of at least this many sqrt(D/g) (``flight_time``).
FLIGHT_TIME_FACTOR = 0.5
#: In flight between two samples: the velocity changed by g dt to within this fraction of g dt.
BALLISTIC_TOLERANCE = 1.0e-3
#: Cataracting: at least this fraction of the particles thrown in the window.
CATARACT_THROWN_FRACTION = 0.01
#: Slipping: the particles' surfaces at the wall move at less than this fraction of the wall's speed.
SLIP_SPEED_RATIO = 0.5
#: Slipping: the bed turns at less than this fraction of Omega (``bulk_rotation_ratio``) ...
SLIP_ROTATION_RATIO = 0.1
#: ... and rests (less than ``RESTING_FLOW`` of it flows) at least this fraction of the window.
SLIP_RESTING_FRACTION = 0.95
#: A particle flows if its speed relative to the bed's rigid motion exceeds this times sqrt(g d).
FLOW_SPEED_FACTOR = 0.25
#: The bed rests (moves as one block) at a sample where less than this fraction of it flows.
RESTING_FLOW = 0.02
#: Slumping: the bed rests at least this fraction of the window.
SLUMP_RESTING_FRACTION = 0.2
#: Cascading: a flowing layer at least this many particle diameters thick (median over the window).
CASCADE_LAYER_DIAMETERS = 2.0
#: The riding series of a ramp is sampled every this much drum turn [rad]: a quarter revolution.
RIDING_INTERVAL = 0.5 * math.pi
#: ``RunResult.extra`` key of a ramping bed's riding series (``RidingRecorder.series``).
RIDING_SERIES_KEY = "riding_series"
#: Bed columns of a run that is no bed (or failed).
EMPTY = {"form_of_motion": "", "dynamic_angle_deg": math.nan, "centrifuged_fraction": math.nan,
         "flight_fraction": math.nan, "wall_speed_ratio": math.nan, "flowing_fraction": math.nan,
         "resting_fraction": math.nan, "thrown_fraction": math.nan, "bulk_rotation_ratio": math.nan,
         "flowing_layer_d": math.nan, "omega_riding_up_rad_s": math.nan, "omega_riding_down_rad_s": math.nan}


def is_bed(scene) -> bool:
    """Whether a resolved scene is a bed (given by a fill, or ``BED_MIN_COUNT`` particles or more)."""
    return scene.fill is not None or scene.count >= BED_MIN_COUNT


def ramps(scene) -> bool:
    """Whether a scene's drum ramps (spin_up_time or spin_down_time > 0): a bed then records its riding series."""
    return scene.spin_up_time > 0 or scene.spin_down_time > 0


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


def flight_time(drum_diameter: float, gravity: float) -> float:
    """The shortest free flight that counts as a throw [s]: ``FLIGHT_TIME_FACTOR`` sqrt(D/g)."""
    return FLIGHT_TIME_FACTOR * math.sqrt(drum_diameter / gravity) if gravity > 0 else math.inf


def flight_intervals(drum_diameter: float, gravity: float, sample_interval: float) -> int:
    """Sample intervals a throw spans at least (``flight_time``), at least two."""
    return max(2, math.ceil(flight_time(drum_diameter, gravity) / sample_interval - 1e-9))


def airborne(pos: np.ndarray, contacts: np.ndarray, drum_radius: float, radius: float | np.ndarray,
             free_flight_gap: float) -> np.ndarray:
    """(S, N) bool: no contact at all and farther than ``free_flight_gap`` from the wall."""
    gap = drum_radius - radius - np.hypot(pos[..., 0], pos[..., 1])
    return ((contacts >> 1) == 0) & (gap > free_flight_gap)


def ballistic(flying: np.ndarray, vel: np.ndarray, dt: np.ndarray, gravity: float,
              before: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """(S, N) bool: in free flight over the interval that ends at each sample: airborne
    (``flying``, (S, N)) at both of its samples and the velocity (``vel``, (S, N, 2)) changed by
    (0, -g dt) alone, to ``BALLISTIC_TOLERANCE`` g dt (``dt`` (S,): each interval's length [s]).
    ``before`` is (flying, vel) of the sample before the first; without, the first is false."""
    flew = np.empty_like(flying)
    if before is None:
        flew[0] = False
        pairs = slice(1, None)
        previous_flying, previous_vel = flying[:-1], vel[:-1]
    else:
        pairs = slice(None)
        previous_flying = np.concatenate([before[0][None], flying[:-1]])
        previous_vel = np.concatenate([before[1][None], vel[:-1]])
    fall = gravity * dt[pairs]
    kick_x = vel[pairs, :, 0] - previous_vel[..., 0]
    kick_y = vel[pairs, :, 1] - previous_vel[..., 1] + fall[:, None]
    free = np.hypot(kick_x, kick_y) <= BALLISTIC_TOLERANCE * fall[:, None]
    flew[pairs] = flying[pairs] & previous_flying & free
    return flew


def count_flights(run: np.ndarray, flying: np.ndarray, start: int, samples: int
                  ) -> tuple[np.ndarray, int, np.ndarray]:
    """Advance the per-particle flight lengths ``run`` (N,) over ``flying`` (S, N) (``ballistic``:
    intervals in flight); returns the new lengths, the particle-samples from sample ``start`` on
    in a flight of ``samples`` intervals so far, and which particles were in one there (N,)."""
    counted = 0
    reached = np.zeros(flying.shape[1], dtype=bool)
    for sample in range(flying.shape[0]):
        run = np.where(flying[sample], run + 1, 0)
        if sample >= start:
            long = run >= samples
            counted += int(np.count_nonzero(long))
            reached |= long
    return run, counted, reached


def flight_fraction(pos: np.ndarray, vel: np.ndarray, contacts: np.ndarray, time: np.ndarray, start: int,
                    drum_radius: float, radius: float | np.ndarray, free_flight_gap: float, gravity: float,
                    intervals: int) -> tuple[float, float]:
    """(fraction of particle-samples from ``start`` in a free flight of ``intervals`` sample
    intervals so far, fraction of particles in one there: thrown); ``radius`` [m] one for all
    or one per particle."""
    flying = ballistic(airborne(pos, contacts, drum_radius, radius, free_flight_gap), vel,
                       np.diff(time, prepend=time[0]), gravity)
    _, counted, thrown = count_flights(np.zeros(flying.shape[1], dtype=np.int64), flying, start, intervals)
    total = (flying.shape[0] - start) * flying.shape[1]
    return (counted / total if total else math.nan), float(np.mean(thrown))


def wall_surface_speeds(pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, contacts: np.ndarray,
                        radius: float | np.ndarray) -> np.ndarray:
    """(v.t + w r) [m/s] of every particle-sample on the wall, in sample order: over the window,
    their median / (Omega D/2) is ``wall_speed_ratio``."""
    x, y = pos[..., 0], pos[..., 1]
    rho = np.hypot(x, y)
    on_wall = (contacts & 1).astype(bool) & (rho > 0)
    along = (x * vel[..., 1] - y * vel[..., 0]) / np.where(rho > 0, rho, 1.0)  # t = z x n
    return (along + spin * radius)[on_wall]


def bed_motion(pos: np.ndarray, vel: np.ndarray, contacts: np.ndarray, flow_speed: float,
               area: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per sample, of the particles touching something: the fraction whose velocity differs from
    their best-fitting rigid motion by more than ``flow_speed``, the rigid motion's rotation rate
    [rad/s] (the bed's bulk rotation), and the summed ``area`` (N,) of those flowing (0 without);
    nan where fewer than three touch."""
    fractions = np.full(pos.shape[0], np.nan)
    rates = np.full(pos.shape[0], np.nan)
    areas = np.full(pos.shape[0], np.nan)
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
        flows = rx * rx + ry * ry > flow_speed * flow_speed
        fractions[sample] = float(np.mean(flows))
        rates[sample] = rate
        areas[sample] = float(np.sum(area[keep][flows])) if area is not None else 0.0
    return fractions, rates, areas


def flowing_fractions(pos: np.ndarray, vel: np.ndarray, contacts: np.ndarray, flow_speed: float) -> np.ndarray:
    """Per sample: the fraction of the particles touching something whose velocity differs from
    the best-fitting rigid motion of those particles by more than ``flow_speed`` (nan if none touch)."""
    return bed_motion(pos, vel, contacts, flow_speed)[0]


def surface_chord(fill: float) -> float:
    """The chord of a circle of radius 1 that cuts off the fraction ``fill`` of its area below it:
    2 sin(theta / 2), theta - sin theta = 2 pi fill (bisection, to 1e-12)."""
    fill = min(max(fill, 0.0), 1.0)
    low, high = 0.0, 2.0 * math.pi
    while high - low > 1e-12:
        theta = 0.5 * (low + high)
        if theta - math.sin(theta) < 2.0 * math.pi * fill:
            low = theta
        else:
            high = theta
    return 2.0 * math.sin(0.25 * (low + high))


def bed_fill(scene) -> float:
    """A bed's filling degree: ``particles.fill``, or for a counted bed its particles' area at the
    settled packing (sum pi r_i^2 / ``scene.BED_PACKING_FRACTION``) over pi R_drum^2."""
    if scene.fill is not None:
        return float(scene.fill)
    from .scene.sizes import BED_PACKING_FRACTION

    radii = np.asarray(scene.particle_radii)
    return float(np.sum(radii * radii)) / (BED_PACKING_FRACTION * scene.drum_radius**2)


def bed_angles(pos: np.ndarray) -> np.ndarray:
    """The bed angle [rad] per sample: the angle of the centre of mass of all particles, atan2(x_c, -y_c)."""
    centre = pos.mean(axis=1)
    return np.arctan2(centre[:, 0], -centre[:, 1])


def classify(centrifuged: float, thrown: float, wall_ratio: float, resting: float, layer: float,
             rotation: float) -> str:
    """The form of motion from the measures (the first criterion that applies; see the module
    docstring): centrifuged and thrown fractions, wall speed ratio, resting fraction, flowing
    layer [d] and bulk rotation ratio."""
    if centrifuged >= CENTRIFUGED_FRACTION:
        return "centrifuging"
    if thrown >= CATARACT_THROWN_FRACTION:
        return "cataracting"
    if wall_ratio < SLIP_SPEED_RATIO or (rotation < SLIP_ROTATION_RATIO and resting >= SLIP_RESTING_FRACTION):
        return "slipping"
    if resting >= SLUMP_RESTING_FRACTION:
        return "slumping"
    if layer >= CASCADE_LAYER_DIAMETERS:
        return "cascading"
    return "rolling"


def _median(parts: list[np.ndarray]) -> float:
    values = np.concatenate(parts) if parts else np.empty(0)
    return float(np.nanmedian(values)) if np.isfinite(values).any() else math.nan


class BedRecorder:
    """The bed's measures of one run, gathered sample by sample as the run goes (``add``), so
    that no sample is kept but what a median needs: per sample of the window the flowing
    fraction, the bulk rotation, the flowing area and the bed angle, and the surface speeds of
    the particles on the wall.

    The window starts at the first sample at or after ``window_time`` [s] (the engine: half of
    time.end; ``bed_outcomes``: half of the last sample's time).  Per particle it keeps the
    angle at the window's start and the range of its distance from the axis since, the length
    of its current free flight (counted from the run's start), whether it was thrown in the
    window, and the last sample's velocity and contacts.  A ramping bed (``ramps``) also feeds
    a ``RidingRecorder`` (``add``'s ``omega``), whose thresholds are two of the columns.
    """

    def __init__(self, scene, window_time: float, sample_interval: float):
        self.scene = scene
        self.window_time = window_time
        self.flight_intervals = flight_intervals(scene.drum_diameter, scene.gravity, sample_interval)
        self.flow_speed = FLOW_SPEED_FACTOR * math.sqrt(scene.gravity * 2.0 * scene.radius)
        self.radius = np.asarray(scene.particle_radii)
        self.area = math.pi * self.radius**2 * np.ones(self.radius.size)
        self.rides = RidingRecorder(scene) if ramps(scene) else None
        self.run = np.zeros(self.radius.size, dtype=np.int64)  # intervals of the current free flight, per particle
        self.thrown = np.zeros(self.radius.size, dtype=bool)  # thrown in the window, per particle
        self.last: tuple[np.ndarray, np.ndarray, float] | None = None  # (airborne, velocity, time) of the last sample
        self.samples = 0  # samples seen
        self.start: int | None = None  # the window's first sample
        self.phi_start = self.drum_start = self.phi_last = None
        self.drum_last = math.nan
        self.distance_min = self.distance_max = None
        self.flying = 0  # particle-samples of the window in a throw
        self.flows: list[np.ndarray] = []  # per window sample: the flowing fraction
        self.rates: list[np.ndarray] = []  # per window sample: the bulk rotation rate [rad/s]
        self.flowing_area: list[np.ndarray] = []  # per window sample: the flowing particles' area [m^2]
        self.angles: list[np.ndarray] = []  # per window sample: the bed angle
        self.surface: list[np.ndarray] = []  # surface speeds of the particles on the wall, per window sample

    def add(self, time: np.ndarray, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, phi: np.ndarray,
            contacts: np.ndarray, drum: np.ndarray, omega: np.ndarray | None = None,
            step: np.ndarray | None = None) -> None:
        """Take the next samples: ``time`` (S,), ``pos`` and ``vel`` (S, N, 2), ``spin`` and ``phi``
        (S, N) (phi unwrapped), ``contacts`` (S, N) int (bit 0: on the wall; above: the number of
        contacts), ``drum`` (S,) the drum angle; a ramping bed also ``omega`` (S,), Omega at each
        sample [rad/s], and ``step`` (S,), the samples' steps."""
        scene = self.scene
        if self.rides is not None:
            if omega is None:
                raise ValueError("a ramping bed's samples need omega, Omega at each sample")
            self.rides.add(time, pos, phi, drum, omega, step)
        first = self.samples
        self.samples += time.size
        flying = airborne(pos, contacts, scene.drum_radius, self.radius, scene.free_flight_gap)
        if self.last is None:
            flights = ballistic(flying, vel, np.diff(time, prepend=time[0]), scene.gravity)
        else:
            flights = ballistic(flying, vel, np.diff(time, prepend=self.last[2]), scene.gravity, self.last[:2])
        self.last = (flying[-1].copy(), vel[-1].copy(), float(time[-1]))
        inside = np.nonzero(time >= self.window_time - 1e-12)[0]
        begin = int(inside[0]) if inside.size else time.size
        self.run, counted, thrown = count_flights(self.run, flights, begin, self.flight_intervals)
        self.flying += counted
        self.thrown |= thrown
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
        flows, rates, areas = bed_motion(pos[window], vel[window], contacts[window], self.flow_speed, self.area)
        self.flows.append(flows)
        self.rates.append(rates)
        self.flowing_area.append(areas)
        self.angles.append(bed_angles(pos[window]))
        self.surface.append(wall_surface_speeds(pos[window], vel[window], spin[window], contacts[window], self.radius))

    def measures(self) -> dict:
        """The measures behind the form (module docstring), NaN where there is nothing to measure."""
        scene = self.scene
        turn = self.drum_last - self.drum_start
        direction = 1.0 if turn >= 0 else -1.0
        centrifuged = float(np.mean(riding(direction * (self.phi_last - self.phi_start), turn,
                                           self.distance_max - self.distance_min, scene.min_orbit_rate, self.radius)))
        total = (self.samples - self.start) * self.radius.size
        surface = np.concatenate(self.surface)
        flows = np.concatenate(self.flows)
        finite = np.isfinite(flows)
        from .scene.sizes import BED_PACKING_FRACTION

        chord = surface_chord(bed_fill(scene)) * scene.drum_radius
        layer = _median(self.flowing_area) / BED_PACKING_FRACTION / (chord * 2.0 * scene.radius)
        return {
            "centrifuged_fraction": centrifuged,
            "flight_fraction": self.flying / total if total else math.nan,
            "wall_speed_ratio": (float(np.median(surface) / (scene.omega * scene.drum_radius))
                                 if scene.omega != 0 and surface.size else math.nan),
            "flowing_fraction": float(np.nanmedian(flows)) if finite.any() else math.nan,
            "resting_fraction": float(np.mean(flows[finite] < RESTING_FLOW)) if finite.any() else math.nan,
            "thrown_fraction": float(np.mean(self.thrown)),
            "bulk_rotation_ratio": _median(self.rates) / scene.omega if scene.omega != 0 else math.nan,
            "flowing_layer_d": layer,
        }

    def outcomes(self) -> dict:
        """The bed columns of the run (``EMPTY`` keys); ``EMPTY`` with fewer than three samples."""
        if self.samples < 3 or self.start is None:
            return dict(EMPTY)
        m = self.measures()

        def known(value: float, otherwise: float) -> float:
            return otherwise if math.isnan(value) else value

        form = classify(m["centrifuged_fraction"], known(m["thrown_fraction"], 0.0), known(m["wall_speed_ratio"], 1.0),
                        known(m["resting_fraction"], 0.0), known(m["flowing_layer_d"], 0.0),
                        known(m["bulk_rotation_ratio"], 1.0))
        angle = math.degrees(float(np.mean(np.concatenate(self.angles))))
        up = down = math.nan
        if self.rides is not None:
            up, down = riding_thresholds(self.rides.series())
        return {
            "form_of_motion": form,
            "dynamic_angle_deg": math.nan if form == "centrifuging" else angle,
            **m,
            "omega_riding_up_rad_s": up,
            "omega_riding_down_rad_s": down,
        }


def bed_outcomes(scene, time: np.ndarray, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, phi: np.ndarray,
                 contacts: np.ndarray, drum: np.ndarray, omega: np.ndarray | None = None) -> dict:
    """The bed columns (``EMPTY`` keys) of recorded samples, measured over the second half of
    ``time``: a ``BedRecorder`` fed all of them at once.

    ``time`` (S,), ``pos`` and ``vel`` (S, N, 2), ``spin`` and ``phi`` (S, N) (phi unwrapped),
    ``contacts`` (S, N) int (bit 0: on the wall; above: the number of contacts), ``drum`` (S,)
    the drum angle; ``omega`` (S,) Omega at each sample, for a ramping bed.
    """
    if time.size < 3:
        return dict(EMPTY)
    recorder = BedRecorder(scene, 0.5 * float(time[-1]), float(time[1] - time[0]))
    recorder.add(time, pos, vel, spin, phi, contacts, drum, omega)
    return recorder.outcomes()


# --------------------------------------------------------------------------- riding on a ramp
#: The fields of a riding series (``RidingRecorder.series``): each an array, one entry per point.
RIDING_FIELDS = {
    "step": "the step of the window's last sample",
    "time": "the time of the window's last sample [s]",
    "window_start_time": "the time of the window's first sample [s]",
    "omega": "Omega at the window's middle, half its drum turn before its end [rad/s]",
    "omega_change": "Omega at the window's end minus at its start [rad/s]: > 0 rising, < 0 falling",
    "fraction": "the fraction of particles riding with the wall over the window (bed.riding)",
    "innermost_radius": "the smallest distance from the axis of a riding particle at the window's end [m] "
                        "(nan if none rides)",
    "innermost_depth": "the same as the depth of its centre below the wall, (R_drum - r) / d (0.5: the wall layer)",
}


class RidingRecorder:
    """The riding series of a ramping bed (module docstring), gathered as the run goes (``add``).

    Its marks are the samples at which the drum's turn (in its turning direction) first reaches
    a multiple of ``RIDING_INTERVAL``; the window of a point spans the last ``blocks`` intervals
    between marks (``outcome.window_revolutions`` of drum turn, rounded up to whole intervals).
    It keeps, bounded whatever the run's length, the ``blocks`` + 1 last marks (time, step, drum
    angle, Omega, every particle's angle) and each of the last ``blocks`` intervals' range of
    every particle's distance from the axis; per point only its scalars (``RIDING_FIELDS``).
    """

    def __init__(self, scene, direction: float | None = None):
        self.scene = scene
        if direction is None:
            direction = 1.0 if scene.omega + scene.omega_start >= 0 else -1.0
        self.direction = direction
        self.blocks = max(2, math.ceil(2.0 * math.pi * scene.window_revolutions / RIDING_INTERVAL - 1e-9))
        self.radius = np.asarray(scene.particle_radii)
        self.marks: deque = deque(maxlen=self.blocks + 1)  # (time, step, drum, omega, phi (N,)) per mark
        self.ranges: deque = deque(maxlen=self.blocks)  # (min (N,), max (N,)) distance per closed interval
        self.low = self.high = None  # the open interval's distance range, from its first mark on
        self.next_turn = 0.0  # the drum turn of the next mark [rad]
        self.points: dict[str, list] = {name: [] for name in RIDING_FIELDS}

    def add(self, time: np.ndarray, pos: np.ndarray, phi: np.ndarray, drum: np.ndarray, omega: np.ndarray,
            step: np.ndarray | None = None) -> None:
        """Take the next samples: ``time`` (S,), ``pos`` (S, N, 2), ``phi`` (S, N) unwrapped,
        ``drum`` (S,) the drum angle, ``omega`` (S,) Omega [rad/s], ``step`` (S,) (default: -1)."""
        turned = self.direction * np.asarray(drum, dtype=float)
        distance = np.hypot(pos[..., 0], pos[..., 1])
        begin = 0
        while begin < time.size:
            hits = np.nonzero(turned[begin:] >= self.next_turn - 1e-12)[0]
            end = begin + int(hits[0]) if hits.size else time.size - 1
            if self.low is not None:
                self.low = np.minimum(self.low, distance[begin:end + 1].min(axis=0))
                self.high = np.maximum(self.high, distance[begin:end + 1].max(axis=0))
            if not hits.size:
                return
            self._mark(end, time, pos, phi, drum, omega, step, distance)
            self.next_turn = (math.floor(turned[end] / RIDING_INTERVAL + 1e-9) + 1) * RIDING_INTERVAL
            begin = end + 1

    def _mark(self, sample: int, time, pos, phi, drum, omega, step, distance) -> None:
        """A mark at ``sample``: close the open interval, open the next, and add a point once a window is complete."""
        if self.low is not None:
            self.ranges.append((self.low, self.high))
        self.low, self.high = distance[sample].copy(), distance[sample].copy()
        self.marks.append((float(time[sample]), -1 if step is None else int(step[sample]), float(drum[sample]),
                           float(omega[sample]), phi[sample].copy()))
        if len(self.marks) < self.blocks + 1:
            return
        first, middle, last = self.marks[0], self.marks[self.blocks // 2], self.marks[-1]
        low = np.min(np.stack([r[0] for r in self.ranges]), axis=0)
        high = np.max(np.stack([r[1] for r in self.ranges]), axis=0)
        rode = riding(self.direction * (last[4] - first[4]), last[2] - first[2], high - low,
                      self.scene.min_orbit_rate, self.radius)
        innermost = float(distance[sample][rode].min()) if rode.any() else math.nan
        point = {"step": last[1], "time": last[0], "window_start_time": first[0], "omega": middle[3],
                 "omega_change": last[3] - first[3], "fraction": float(np.mean(rode)),
                 "innermost_radius": innermost,
                 "innermost_depth": (self.scene.drum_radius - innermost) / (2.0 * self.scene.radius)}
        for name, value in point.items():
            self.points[name].append(value)

    def series(self) -> dict[str, np.ndarray]:
        """The points so far, one array per ``RIDING_FIELDS`` entry (step int64, the rest float64)."""
        return {name: np.asarray(values, dtype=np.int64 if name == "step" else np.float64).reshape(-1)
                for name, values in self.points.items()}


def riding_threshold_points(series, level: float = CENTRIFUGED_FRACTION) -> tuple[int | None, int | None]:
    """The indices of the onset and the loss points of a riding series (``riding_thresholds``), None where none."""
    change = np.asarray(series["omega_change"], dtype=float)
    fraction = np.asarray(series["fraction"], dtype=float)
    up = down = None
    for i in range(1, fraction.size):
        if up is None and change[i] > 0 and fraction[i] >= level > fraction[i - 1]:
            up = i
        if down is None and change[i] < 0 and fraction[i - 1] >= level > fraction[i]:
            down = i
    return up, down


def riding_thresholds(series, level: float = CENTRIFUGED_FRACTION) -> tuple[float, float]:
    """(onset, loss) [rad/s] of a riding series (``RIDING_FIELDS``: ``omega``, ``omega_change``,
    ``fraction``): the onset is the ``omega`` of the first point on a rising branch (Omega rose
    over its window) whose fraction reached ``level`` from below the point before; the loss that
    of the first point on a falling branch whose fraction fell below ``level`` from at or above
    it the point before.  NaN where there is none."""
    omega = np.asarray(series["omega"], dtype=float)
    up, down = riding_threshold_points(series, level)
    return (math.nan if up is None else float(omega[up])), (math.nan if down is None else float(omega[down]))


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
