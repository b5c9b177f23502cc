"""Outcomes of one run, from the kernel's summary and the sampled angles.

Definitions (documented in the README too):

* **state** at the end of the run (``kernels.observe_state``, evaluated at every sample):
  ``centrifugal`` if over the last window of ``window_revolutions`` drum revolutions every
  particle stayed within ``wall_gap_tolerance`` of the wall and advanced by at least
  ``min_orbit_rate`` times the angle the drum turned, and every window since the onset has
  too, for at least ``hold_revolutions`` beyond the first; ``undecided`` if the state is
  still changing (held less than that, lost less than that ago, or a ring on the wall whose
  orbit rate still rises by more than ``drift_tolerance`` per hold); ``not_centrifugal``
  otherwise.  ``t_centrifugal_s`` is the onset of the held state: the start of the first
  window of the streak that lasts to the end.  Revolutions are counted as drum angle.
* **regime of a run**: III if centrifugal with the onset within the first drum revolution,
  II if centrifugal later, I if not centrifugal, empty if undecided or failed.
* **turning points** of the mean angle <phi>(t): sign changes of its slope, with a
  hysteresis of ``TURNING_HYSTERESIS`` so that contact jitter is not counted, refined by a
  parabola through the three samples around each extreme.
* **after the transient**: the second half of the simulated time, or, for a run stopped as
  periodic, its last ``periodic_cycles`` cycles; cut to whole cycles.
* **oscillation** of <phi> after the transient (``mean_phi_deg``, ``amplitude_deg``,
  ``oscillation_omega_rad_s``; :func:`oscillation`, the one definition that figures and
  comparisons use too, there with other windows): whole cycles run from the first to the
  last extreme of the kind that occurs more often; the mean is the time average over them,
  the amplitude half the difference of the mean maximum and the mean minimum, the angular
  frequency 2 pi / period of successive extremes of that kind.  Empty (NaN) for a
  centrifugal run; amplitude and frequency NaN without a whole cycle.
* **beds** (``drumsweep.bed``; a run given by ``particles.fill`` or with ``bed.BED_MIN_COUNT``
  particles or more): the form of motion, the dynamic angle of repose, the centrifuged
  fraction and the measures behind them, over the second half of the run; empty for other
  runs.  ``froude`` = Omega^2 (D/2) / g and ``count`` = N are given for every run.
* **ramp thresholds** of a run whose drum ramps up and back down (spin_up_time and
  spin_down_time > 0): ``omega_up_rad_s`` and ``omega_down_rad_s`` of
  ``hysteresis.ramp_thresholds`` (passes over the top on the wall, on the rising and the
  falling branch of Omega(t)); NaN for every other run.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import bed, hysteresis, mill
from . import kernels as k

#: The co-rotation reading of the centrifugal state (``state_co_rotating``): every particle on
#: the wall advancing at least this fraction of the drum's turn (a solid body turning with it;
#: the ring reading asks for ``outcome.min_orbit_rate``, 0.5 by default).
CO_ROTATION_RATE = 0.9

#: Smallest swing of <phi> [rad] between a maximum and a minimum that counts as a turn.
TURNING_HYSTERESIS = math.radians(0.05)


def turning_points(time: np.ndarray, angle: np.ndarray, hysteresis: float = TURNING_HYSTERESIS):
    """Extrema of a sampled angle: (times, values, kinds), kind +1 for a maximum, -1 a minimum.

    The extremes are found by ``kernels.extreme_indices`` (peak detection with a threshold,
    boundary samples excluded) and refined by the parabola through each extreme and its two
    neighbouring samples.
    """
    angle = np.ascontiguousarray(angle, dtype=np.float64)
    index, kinds = k.extreme_indices(angle, hysteresis)
    times, values = k.refine_extremes(np.ascontiguousarray(time, dtype=np.float64), angle, index)
    return times, values, kinds.astype(int)


class Oscillation(NamedTuple):
    """The oscillation of a sampled angle in a window (see :func:`oscillation`); angles in rad."""

    mean: float  #: time average over whole cycles [rad]
    amplitude: float  #: half the mean peak-to-peak: (mean of the maxima - mean of the minima) / 2 [rad]
    omega: float  #: angular frequency 2 pi / period [rad/s], from successive extremes of one kind
    maximum: float  #: mean of the maxima [rad]
    minimum: float  #: mean of the minima [rad]

    def degrees(self) -> dict[str, float]:
        """The same in degrees: ``mean_deg``, ``amplitude_deg``, ``max_deg``, ``min_deg`` and ``omega_rad_s``."""
        return {"mean_deg": math.degrees(self.mean), "amplitude_deg": math.degrees(self.amplitude),
                "max_deg": math.degrees(self.maximum), "min_deg": math.degrees(self.minimum),
                "omega_rad_s": self.omega}


def oscillation(time: np.ndarray, angle: np.ndarray, since: float | None = None, until: float | None = None,
                last_cycles: int | None = None, hysteresis: float = TURNING_HYSTERESIS) -> Oscillation:
    """Mean, amplitude, angular frequency and mean extremes of ``angle``(``time``) in a window.

    The one definition behind the outcome columns ``mean_phi_deg``, ``amplitude_deg`` and
    ``oscillation_omega_rad_s`` (``time`` the samples, ``angle`` <phi>, defaults for the
    rest) and behind every figure or comparison that quotes the oscillation of an angle.

    Window: the samples with ``since`` <= t <= ``until``.  ``until`` defaults to the last
    sample; ``since`` to half of ``until`` (the second half of a run that starts at t = 0).
    With ``last_cycles`` = c, the window starts instead at the (c+1)-th last maximum of the
    samples up to ``until`` -- the last c cycles -- if there are more than c maxima.

    In the window the turning points (:func:`turning_points`, with ``hysteresis``) are
    found; the kind of extreme that occurs more often (maxima on a tie) delimits whole
    cycles.  ``mean`` is the time average (trapezoidal) from the first to the last extreme
    of that kind, ``omega`` is 2 pi (number of such extremes - 1) / the time between the
    first and last of them, ``amplitude`` half the difference of the mean maximum and the
    mean minimum.  With fewer than two extremes of that kind or no extreme of the other
    kind there are no whole cycles: ``mean`` is the plain average of the window's samples,
    ``amplitude`` and ``omega`` are nan; ``maximum`` and ``minimum`` are nan only when there
    is no maximum or minimum at all.  All nan with fewer than three samples in the window.
    """
    time = np.asarray(time, dtype=np.float64)
    angle = np.asarray(angle, dtype=np.float64)
    nan = float("nan")
    if time.size == 0:
        return Oscillation(nan, nan, nan, nan, nan)
    until = float(time[-1]) if until is None else until
    if last_cycles is not None:
        upto = np.searchsorted(time, until + 1e-12, side="right")
        times, _, kinds = turning_points(time[:upto], angle[:upto], hysteresis)
        maxima = times[kinds == 1]
        if maxima.size > last_cycles:
            since = float(maxima[-(last_cycles + 1)])
    since = min(until, float(time[-1])) / 2.0 if since is None else since
    # the samples are in time order: the window is a slice (a view), not a copy
    first, end = np.searchsorted(time, since - 1e-12, side="left"), np.searchsorted(time, until + 1e-12, side="right")
    t, a = time[first:end], angle[first:end]
    if t.size < 3:
        return Oscillation(nan, nan, nan, nan, nan)
    times, values, kinds = turning_points(t, a, hysteresis)
    max_times, min_times = times[kinds == 1], times[kinds == -1]
    max_values, min_values = values[kinds == 1], values[kinds == -1]
    maximum = float(max_values.mean()) if max_values.size else nan
    minimum = float(min_values.mean()) if min_values.size else nan
    if max(max_times.size, min_times.size) < 2 or min(max_times.size, min_times.size) < 1:
        return Oscillation(float(a.mean()), nan, nan, maximum, minimum)
    cycle_times = max_times if max_times.size >= min_times.size else min_times
    lo, hi = np.searchsorted(t, cycle_times[0], side="left"), np.searchsorted(t, cycle_times[-1], side="right")
    mean = trapezoid_mean(t[lo:hi], a[lo:hi])
    amplitude = 0.5 * (maximum - minimum)
    span = float(cycle_times[-1] - cycle_times[0])
    omega = 2.0 * math.pi * (cycle_times.size - 1) / span if span > 0 else nan
    return Oscillation(mean, amplitude, omega, maximum, minimum)


#: Samples per block of ``trapezoid_mean`` (bounds its temporary arrays).
TRAPEZOID_BLOCK = 65536


def trapezoid_mean(t: np.ndarray, a: np.ndarray) -> float:
    """The time average of ``a``(``t``) by the trapezoidal rule, over blocks of ``TRAPEZOID_BLOCK``
    samples so that its temporaries stay small however long the series; the plain mean of a
    series that spans no time (one sample, or refined extremes within one sample interval)."""
    if t.size < 2 or t[-1] <= t[0]:
        return float(a.mean()) if a.size else float("nan")
    total = 0.0
    for start in range(0, t.size - 1, TRAPEZOID_BLOCK):
        stop = min(start + TRAPEZOID_BLOCK + 1, t.size)
        total += float(np.trapezoid(a[start:stop], t[start:stop]))
    return total / float(t[-1] - t[0])


def first_turning_point(time: np.ndarray, mean_angle: np.ndarray) -> float:
    """The first maximum of <phi> [rad]; nan if it never turns."""
    times, values, kinds = turning_points(time, mean_angle)
    maxima = values[kinds == 1]
    return float(maxima[0]) if maxima.size else float("nan")


class OutcomeRecorder:
    """What the outcome of one run reads of its samples, gathered chunk by chunk as the run goes
    (``add``), so that its memory does not grow with the run's length but by the mean angle
    <phi> of each sample (8 bytes a sample, whatever N): the samples' times and <phi>, the
    ramp thresholds' passes (``hysteresis.RampRecorder``, drums that ramp up and back down) and
    a bed's measures (``bed.BedRecorder``; a bed whose drum ramps also its riding series, which
    ``extra`` hands to the run's result).  The last window's samples come from the kernel's
    ring at the end (``outcome``).
    """

    def __init__(self, scene):
        self.scene = scene
        # room for every sample to the cap: memory pages are only taken as the samples come
        samples = math.ceil(scene.n_steps_cap / scene.steps_per_sample) + 1
        self.times = np.empty(samples)
        self.mean_phi = np.empty(samples)
        self.samples = 0
        self.ramp = None
        if scene.spin_up_time > 0 and scene.spin_down_time > 0:
            self.ramp = hysteresis.RampRecorder(scene.count, 1.0 if scene.omega + scene.omega_start >= 0 else -1.0)
        self.bed = bed.BedRecorder(scene, 0.5 * scene.end_time, scene.steps_per_sample * scene.dt) if bed.is_bed(
            scene) else None
        self.meter = mill.MeterRecorder(scene) if scene.metered else None
        self.summary = None  # the kernel's, once the outcome is taken
        self.charge = mill.ChargeRecorder(scene) if bed.is_bed(scene) else None

    def add(self, chunk) -> None:
        """Take the samples of a ``kernels.Chunk`` (its arrays cut to the samples it holds)."""
        time = chunk.step * self.scene.dt
        count = time.size
        self.times[self.samples:self.samples + count] = time
        self.mean_phi[self.samples:self.samples + count] = chunk.phi.mean(axis=1)
        self.samples += count
        omega = None
        if self.ramp is not None or (self.bed is not None and self.bed.rides is not None):
            omega = k.drum_omegas(time, profile(self.scene))
        if self.ramp is not None:
            self.ramp.add(time, chunk.phi, chunk.drum, (chunk.contacts & 1).astype(bool), omega)
        if self.bed is not None:
            self.bed.add(time, chunk.pos, chunk.vel, chunk.spin, chunk.phi, chunk.contacts, chunk.drum, omega,
                         chunk.step)
        for recorder in (self.meter, self.charge):
            if recorder is not None:
                recorder.add(chunk)

    def extra(self) -> dict:
        """What the run's result carries beside its outcome: a ramping bed's riding series
        (``bed.RIDING_SERIES_KEY``: ``bed.RidingRecorder.series``), a metered run's balances' terms
        once its outcome is taken (``mill.METER_KEY``: ``mill.meter_sums``); nothing for other runs."""
        out = {}
        if self.bed is not None and self.bed.rides is not None:
            out[bed.RIDING_SERIES_KEY] = self.bed.rides.series()
        if self.meter is not None and self.summary is not None:
            out[mill.METER_KEY] = mill.meter_sums(self.summary, self.meter)
        return out

    def outcome(self, summary: np.ndarray, window: FinalWindow, wall_time: float) -> dict:
        """The outcome row (``result.OUTCOME_COLUMNS``) from the kernel's ``summary``, the last
        window's samples and the run's own time [s]."""
        self.summary = summary
        return run_outcome(self.scene, summary, self.times[:self.samples], self.mean_phi[:self.samples], window,
                           wall_time, self.ramp, self.bed, self.meter, self.charge)


class FinalWindow(NamedTuple):
    """The samples of the run's last window (from its first sample, ``summary[S_WINDOW_START]``
    or the start, to the last), read from the kernel's ring: ``phi`` and ``spin`` (W, N), ``drum`` (W,)."""

    phi: np.ndarray
    spin: np.ndarray
    drum: np.ndarray


def profile(scene) -> k.DrumProfile:
    """The drum's ``kernels.DrumProfile`` of a resolved scene."""
    return k.DrumProfile(scene.omega_start, scene.omega, scene.omega_end, scene.hold_time, scene.spin_up_time,
                         scene.ramp_end)


def formed(scene, summary: np.ndarray) -> bool:
    """Whether a run with a hold (``drum.hold_time`` > 0: a spin-down from a formed state) had
    the held centrifugal state at the hold's end; true without a hold."""
    return scene.hold_time <= 0 or int(summary[k.S_STATE_AT_HOLD_END]) == k.STATE_CENTRIFUGAL


def run_outcome(scene, summary: np.ndarray, time: np.ndarray, mean_angle: np.ndarray, window: FinalWindow,
                wall_time: float, ramp: hysteresis.RampRecorder | None = None,
                beds: bed.BedRecorder | None = None, meter: mill.MeterRecorder | None = None,
                charge: mill.ChargeRecorder | None = None) -> dict:
    """The outcome row of one run (see ``result.OUTCOME_COLUMNS``).

    ``time`` (S,) and ``mean_angle`` (S,) are every sample's time [s] and <phi> [rad];
    ``summary`` the kernel's summary slots; ``window`` the last window's samples; ``ramp`` the
    passes of a drum that ramps up and back down (the ramp thresholds are NaN without); ``beds``
    a bed's measures (the bed columns are empty without); ``meter`` and ``charge`` a metered
    shell's energies and a bed's toe and shoulder (``drumsweep.mill``; the mill columns are NaN without).
    """
    status_code = int(summary[k.S_STATUS])
    stop_code = int(summary[k.S_STOP])
    steps = int(summary[k.S_STEPS])
    simulated = steps * scene.dt
    failed = status_code != k.STATUS_OK
    state = "failed" if failed else k.STATE_NAMES[int(summary[k.S_STATE])]
    if not failed and not formed(scene, summary):  # a hold's premise: the state forms during it
        state = "undecided"
    centrifugal = state == "centrifugal"
    t_centrifugal = float(summary[k.S_T_CENTRIFUGAL]) if centrifugal else float("nan")
    revolutions = float("nan")
    regime = ""
    if not failed:
        if centrifugal:
            revolutions = abs(float(summary[k.S_ONSET_DRUM] - summary[k.S_FIRST_DRUM])) / (2.0 * math.pi)
            regime = "III" if revolutions <= 1.0 + 1e-9 else "II"
        elif state == "not_centrifugal":
            regime = "I"

    mean_deg = amplitude_deg = omega_osc = float("nan")
    if not centrifugal and time.size >= 3:
        periodic = scene.periodic_cycles if stop_code == k.STOPPED_PERIODIC else None
        mean, amplitude, omega_osc, _, _ = oscillation(time, mean_angle, last_cycles=periodic)
        mean_deg, amplitude_deg = math.degrees(mean), math.degrees(amplitude)

    # rates over the last window of the run: the final state
    orbit_rate = spin_rate = float("nan")
    turned = float(window.drum[-1] - window.drum[0]) if window.drum.size else 0.0
    if window.drum.size >= 2 and turned != 0 and scene.omega != 0:
        orbit_rate = float((window.phi[-1] - window.phi[0]).mean() / turned)
        spin_rate = float(window.spin.mean() / scene.omega)

    omega_up = omega_down = float("nan")
    if not failed and ramp is not None:
        found = ramp.thresholds()
        omega_up, omega_down = found["omega_up"], found["omega_down"]

    beds_out = beds.outcomes() if beds is not None and not failed else dict(bed.EMPTY)
    state_co = "failed" if failed else k.STATE_NAMES[int(summary[k.S_STATE_CO])]
    if not failed and not formed(scene, summary):
        state_co = "undecided"

    return {
        "status": "failed" if failed else "ok",
        "failure_reason": _failure_text(status_code, summary, scene) if failed else "",
        "centrifugal": centrifugal,
        "state": state,
        "t_centrifugal_s": t_centrifugal,
        "revolutions_to_centrifugal": revolutions,
        "regime": regime,
        "free_flight": not math.isnan(summary[k.S_T_FREE_FLIGHT]),
        "t_free_flight_s": float(summary[k.S_T_FREE_FLIGHT]),
        "first_turning_point_deg": math.degrees(first_turning_point(time, mean_angle)),
        "phi_max_deg": math.degrees(float(summary[k.S_PHI_MAX])),
        "phi_min_deg": math.degrees(float(summary[k.S_PHI_MIN])),
        "mean_phi_deg": mean_deg,
        "amplitude_deg": amplitude_deg,
        "oscillation_omega_rad_s": omega_osc,
        "orbit_rate": orbit_rate,
        "spin_rate": spin_rate if scene.rotating else 0.0,
        "state_co_rotating": state_co,
        "t_co_rotating_s": float(summary[k.S_T_CO_ROTATION]) if state_co == "centrifugal" else float("nan"),
        "omega_up_rad_s": omega_up,
        "omega_down_rad_s": omega_down,
        "steps": steps,
        "simulated_time_s": simulated,
        "wall_time_s": wall_time,
        "stopped_early": stop_code in (k.STOPPED_CENTRIFUGAL, k.STOPPED_PERIODIC),
        "stop_reason": k.STOP_NAMES[stop_code],
        "skipped_time_s": max(0.0, scene.end_time - simulated) if stop_code != k.STOPPED_FAILED else 0.0,
        "count": scene.count,
        "froude": scene.froude,
        **beds_out,
        "fraction_of_critical": scene.fraction_of_critical,
        **(mill.outcomes(scene, summary, meter, charge) if not failed else dict(mill.EMPTY)),
    }


def _failure_text(status_code: int, summary: np.ndarray, scene) -> str:
    particle = int(summary[k.S_FAILED_PARTICLE])
    at = f" at t = {summary[k.S_STEPS] * scene.dt:.4g} s"
    name = k.STATUS_NAMES[status_code]
    if name == "nan":
        return f"nan: particle {particle} state became NaN{at}"
    if name == "escape":
        return f"escape: particle {particle} centre left the drum{at}"
    if name == "overlap":
        return f"overlap: contact overlap {summary[k.S_MAX_OVERLAP]:.3g} m exceeded the particle radius{at}"
    return f"speed: particle {particle} moved faster than the physical bound (energy blow-up){at}"
