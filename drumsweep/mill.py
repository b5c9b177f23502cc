"""Mills: what it costs to turn the drum, and where its charge sits (docs/mills.md).

The shell's meter (``outcome.power``; on by default for beds and drums with lifters) is summed
in the kernel at every step of the **observation window**: from the first sample at or after
``ResolvedScene.observation_start`` (``outcome.power_from``, else half of time.end, but not
before the drum's ramps end) to the run's end (``kernels.Metered``, ``close_meter``).  No
history is kept: the kernel adds each step to a handful of sums, and this module reads them,
with the charge's energy at the window's two ends (``MeterRecorder``, from the samples as the
run hands them over).  The outcome columns (``result.OUTCOME_COLUMNS``):

* ``shell_torque_n_m``: the mean over the window of the torque about the axis of every force
  (and rolling couple) the shell and its lifters exert on the particles [N m], T = sum over the
  shell's contacts of R_drum F_s + M_r (the normal force is radial), and over the lifters' of
  c x F + M_r (c the contact point on the lifter's surface).  Positive along Omega > 0.
* ``power_w``: Omega x that torque [W] (per the simulated layer: spheres in one layer, or disks
  per metre of length).
* ``energy_balance_error``: (W - (D + Delta E)) / W: W the work the shell did, the sum over
  steps of its forces times its surface's velocity at each contact and its couples times Omega
  (the integral of Omega T dt, unless ``contact.wall_speed_at: centre``, whose wall moves at
  Omega R at the contact); D what every contact dissipated (``kernels.contact_dissipation``:
  the dashpots', the friction's and the rolling resistance's power on the relative motion,
  less what the contact's springs store of it); Delta E the change of the charge's kinetic
  (translation and spin) and potential energy from the window's first sample to its last.  The
  energy the normal springs hold at the two ends is left out (m g / k_n overlaps: ~1e-6 of W).
* ``torque_balance_error``: (T - M g x_c) / |M g x_c|: T the mean shell torque, M g x_c the
  mean over the window's steps of sum_i m_i g x_i (the charge's weight times the horizontal
  offset of its centre of mass).  In a steady state the shell's torque balances gravity's on
  average, the angular momentum's change over the window being small.

A bed's **toe and shoulder** (``ChargeRecorder``, over the same window; beds only): the time
averaged occupancy of the particles in the shell's first layer (centre within one radius of
touching the shell, and touching something: not in flight) in 1-degree bins of phi (from the
downward vertical, positive in the drum's turning direction), smoothed over
``SMOOTHING_DEG``.  From its fullest bin, the occupancy falls below half that bin's
(``EDGE_LEVEL``) going with the rotation at the **shoulder** (``shoulder_angle_deg``: where the
charge leaves the shell) and against it at the **toe** (``toe_angle_deg``: where the charge
meets it), each interpolated between bins; phi in (-180, 180].  NaN if the occupancy does
not fall below the level both ways (a centrifuging or an empty shell).  In Morrell's
convention (counter-clockwise from 3 o'clock, for a drum turning counter-clockwise) an angle
is phi - 90 deg, modulo 360 (``morrell_angle``).
"""
from __future__ import annotations

import math

import numpy as np

from . import kernels as k

#: The mill columns of a run that measures nothing (or failed).
EMPTY = {"shell_torque_n_m": math.nan, "power_w": math.nan, "energy_balance_error": math.nan,
         "torque_balance_error": math.nan, "toe_angle_deg": math.nan, "shoulder_angle_deg": math.nan}
#: Bins of the toe and shoulder's occupancy profile per degree.
BINS_PER_DEGREE = 1
#: The occupancy profile is smoothed over this many degrees (a circular moving average).
SMOOTHING_DEG = 5
#: The toe and the shoulder are where the profile falls below this fraction of its fullest bin.
EDGE_LEVEL = 0.5
#: A published empirical fit of the centrifuging speed of a 1-m model mill (docs/mills.md), as a
#: fraction of critical: a - b J - c H, J the fill [%], H the lifter height in D / 1000.
EMPIRICAL_CRITICAL_FIT = (1.489, 0.005, 0.00914)


def window_step(scene, n_steps: int | None = None) -> int:
    """The step at which the observation window opens: the first sample at or after
    ``scene.observation_start`` (-1: it would open after ``n_steps``, by default time.end's)."""
    step = scene.steps_per_sample * math.ceil(scene.observation_start / scene.sample_interval - 1e-9)
    return step if step <= (scene.n_steps if n_steps is None else n_steps) else -1


def meter_from_step(scene, n_steps: int | None = None) -> int:
    """``window_step`` of a metered scene, -1 for one that is not metered."""
    return window_step(scene, n_steps) if scene.metered else -1


def charge_energy(scene, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray) -> float:
    """The charge's kinetic (translation and spin) and potential energy m g y [J] at one sample:
    ``pos``, ``vel`` (N, 2), ``spin`` (N,)."""
    masses = np.asarray(scene.particle_masses)
    kinetic = 0.5 * float(np.sum(masses * (vel[:, 0] ** 2 + vel[:, 1] ** 2)))
    if scene.rotating:
        kinetic += 0.5 * float(np.sum(scene.particle_inertias * spin**2))
    return kinetic + scene.gravity * float(np.sum(masses * pos[:, 1]))


class MeterRecorder:
    """The charge's energy at the first and the last sample of the observation window, from the
    samples as the run hands them over (``add``: a ``kernels.Chunk``)."""

    def __init__(self, scene):
        self.scene = scene
        self.from_step = meter_from_step(scene)
        self.start = math.nan  # the energy at the window's first sample [J]
        self.end = math.nan  # ... at the last sample so far, once the window has opened

    def add(self, chunk) -> None:
        if self.from_step < 0:
            return
        first = np.nonzero(chunk.step == self.from_step)[0]
        if first.size:
            row = int(first[0])
            self.start = charge_energy(self.scene, chunk.pos[row], chunk.vel[row], chunk.spin[row])
        if chunk.step[-1] >= self.from_step:
            self.end = charge_energy(self.scene, chunk.pos[-1], chunk.vel[-1], chunk.spin[-1])


class ChargeRecorder:
    """A bed's toe and shoulder (module docstring): the occupancy of the shell's first layer per bin of
    phi, summed over the observation window's samples as the run hands them over (``add``)."""

    def __init__(self, scene):
        self.scene = scene
        self.from_step = window_step(scene)
        self.direction = 1.0 if scene.omega >= 0 else -1.0
        self.radius = np.asarray(scene.particle_radii)
        self.counts = np.zeros(360 * BINS_PER_DEGREE)
        self.samples = 0

    def add(self, chunk) -> None:
        if self.from_step < 0:
            return
        rows = np.nonzero(chunk.step >= self.from_step)[0]
        if not rows.size:
            return
        pos = chunk.pos[rows]
        distance = np.hypot(pos[..., 0], pos[..., 1])
        layer = (distance >= self.scene.drum_radius - 2.0 * self.radius) & ((chunk.contacts[rows] >> 1) > 0)
        phi = np.degrees(np.arctan2(pos[..., 0], -pos[..., 1])) * self.direction
        bins = np.floor(np.mod(phi[layer], 360.0) * BINS_PER_DEGREE).astype(int) % self.counts.size
        self.counts += np.bincount(bins, minlength=self.counts.size)
        self.samples += rows.size

    def profile(self) -> np.ndarray:
        """The smoothed occupancy per bin (particles per sample), bin b at phi = (b + 1/2) / BINS_PER_DEGREE deg."""
        if not self.samples:
            return np.full(self.counts.size, np.nan)
        width = SMOOTHING_DEG * BINS_PER_DEGREE
        kernel = np.ones(width) / width
        wrapped = np.concatenate([self.counts[-width:], self.counts, self.counts[:width]]) / self.samples
        return np.convolve(wrapped, kernel, mode="same")[width:-width]

    def edges(self) -> tuple[float, float]:
        """(toe, shoulder) [deg] (module docstring)."""
        return charge_edges(self.profile())


def charge_edges(profile: np.ndarray, level: float = EDGE_LEVEL) -> tuple[float, float]:
    """(toe, shoulder) [deg in (-180, 180]] of an occupancy ``profile`` over bins of phi: from its fullest
    bin, where it first falls below ``level`` times that bin's going against and with the rotation
    (increasing phi), interpolated between bin centres; nan where it does not."""
    size = profile.size
    if not np.isfinite(profile).all() or profile.max() <= 0:
        return math.nan, math.nan
    top = int(np.argmax(profile))
    threshold = level * float(profile[top])
    per_bin = 360.0 / size

    def crossing(step: int) -> float:
        for offset in range(1, size):
            here, before = profile[(top + step * offset) % size], profile[(top + step * (offset - 1)) % size]
            if here < threshold:
                fraction = (before - threshold) / (before - here)
                return (top + step * (offset - 1 + fraction) + 0.5) * per_bin
        return math.nan

    toe, shoulder = crossing(-1), crossing(1)
    return wrap_degrees(toe), wrap_degrees(shoulder)


def wrap_degrees(angle: float) -> float:
    """An angle [deg] in (-180, 180] (nan stays nan)."""
    if math.isnan(angle):
        return angle
    wrapped = math.fmod(angle, 360.0)
    if wrapped > 180.0:
        wrapped -= 360.0
    elif wrapped <= -180.0:
        wrapped += 360.0
    return wrapped


def morrell_angle(phi_deg: float) -> float:
    """An angle of drumsweep's convention (from the downward vertical, positive in the turning direction)
    in Morrell's: counter-clockwise from 3 o'clock for a drum turning counter-clockwise, in [0, 360) [deg]."""
    return math.fmod(phi_deg - 90.0 + 720.0, 360.0)


#: ``RunResult.extra`` key of a metered run's sums (``meter_sums``).
METER_KEY = "meter"


def meter_sums(summary: np.ndarray, meter: MeterRecorder) -> dict[str, float]:
    """The balances' terms of a metered run: the window's length [s], the shell's work, what the wall
    (shell and lifter) contacts and the pair contacts dissipated, the change of the charge's energy [J],
    the mean shell torque and the mean gravity moment M g x_c [N m]."""
    time = float(summary[k.S_METER_TIME])
    return {"window_s": time, "work_j": float(summary[k.S_SHELL_WORK]),
            "dissipated_wall_j": float(summary[k.S_WALL_DISSIPATION]),
            "dissipated_pair_j": float(summary[k.S_PAIR_DISSIPATION]), "energy_change_j": meter.end - meter.start,
            "torque_n_m": float(summary[k.S_SHELL_TORQUE]) / time if time > 0 else math.nan,
            "gravity_moment_n_m": float(summary[k.S_GRAVITY_MOMENT]) / time if time > 0 else math.nan}


def outcomes(scene, summary: np.ndarray, meter: MeterRecorder | None, charge: ChargeRecorder | None) -> dict:
    """The mill columns (``EMPTY`` keys) of a finished run from the kernel's ``summary`` and the recorders."""
    out = dict(EMPTY)
    time = float(summary[k.S_METER_TIME])
    if meter is not None and time > 0:
        torque = float(summary[k.S_SHELL_TORQUE]) / time
        work = float(summary[k.S_SHELL_WORK])
        dissipated = float(summary[k.S_WALL_DISSIPATION] + summary[k.S_PAIR_DISSIPATION])
        gravity = float(summary[k.S_GRAVITY_MOMENT]) / time
        out["shell_torque_n_m"] = torque
        out["power_w"] = scene.omega * torque
        out["energy_balance_error"] = (work - dissipated - (meter.end - meter.start)) / work if work else math.nan
        out["torque_balance_error"] = (torque - gravity) / abs(gravity) if gravity else math.nan
    if charge is not None:
        out["toe_angle_deg"], out["shoulder_angle_deg"] = charge.edges()
    return out


# --------------------------------------------------------------------------- estimates to compare with
def segment_angle(fill: float) -> float:
    """The central angle theta [rad] of the circular segment that holds the fraction ``fill`` of a
    circle's area: theta - sin theta = 2 pi fill (bisection)."""
    low, high = 0.0, 2.0 * math.pi
    for _ in range(100):
        theta = 0.5 * (low + high)
        if theta - math.sin(theta) < 2.0 * math.pi * fill:
            low = theta
        else:
            high = theta
    return 0.5 * (low + high)


def flat_bed_arm(fill: float, drum_radius: float) -> float:
    """The distance of a flat-topped charge's centre of mass from the axis [m]: the centroid of the
    circular segment of ``fill``, 4 R sin^3(theta/2) / (3 (theta - sin theta))."""
    theta = segment_angle(fill)
    return 4.0 * drum_radius * math.sin(0.5 * theta) ** 3 / (3.0 * (theta - math.sin(theta)))


def flat_bed_torque(fill: float, drum_radius: float, mass: float, gravity: float, angle: float) -> float:
    """The rigid flat-bed torque-arm estimate of the shell's torque [N m]: a charge of ``mass`` [kg] held as
    a rigid circular segment of ``fill`` whose flat surface is inclined at ``angle`` [rad] (its dynamic angle
    of repose), M g x_c with x_c = ``flat_bed_arm`` sin(angle); times Omega, its power."""
    return mass * gravity * flat_bed_arm(fill, drum_radius) * math.sin(angle)


def empirical_critical_fraction(fill: float, lifter_height: float, drum_diameter: float) -> float:
    """The centrifuging speed as a fraction of critical by the published empirical fit for a 1-m model mill
    (docs/mills.md; ``EMPIRICAL_CRITICAL_FIT``: 1.489 - 0.005 J - 0.00914 H, J the fill in %, H the lifter height
    in units of D / 1000): 1.34 for a smooth shell at J 30 %, 1.06 with lifters 3 % of D high, 0.88 at 5 %."""
    a, b, c = EMPIRICAL_CRITICAL_FIT
    return a - b * 100.0 * fill - c * 1000.0 * lifter_height / drum_diameter
