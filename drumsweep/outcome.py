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
* **ramp thresholds** of a run whose drum ramps up and back down (spin_up_time and
  spin_down_time > 0): ``omega_up_rad_s`` and ``omega_down_rad_s`` of
  ``hysteresis.ramp_thresholds`` (passes over the top on the wall, on the rising and the
  falling branch of Omega(t)); NaN for every other run.
"""
from __future__ import annotations

import math

import numpy as np

from . import kernels as k
from .hysteresis import ramp_omega, ramp_thresholds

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


def oscillation(time: np.ndarray, mean_angle: np.ndarray, since: float | None = None) -> tuple[float, float, float]:
    """(mean angle, amplitude, angular frequency) of <phi> from ``since`` on; nan if it does not oscillate.

    ``since`` defaults to half the simulated time.  The mean is taken over whole cycles
    (between the first and last extreme of the kind that occurs more often), the period
    from successive extremes of the same kind.
    """
    since = time[-1] / 2.0 if since is None else since
    keep = time >= since - 1e-12
    t, a = time[keep], mean_angle[keep]
    if t.size < 3:
        return float("nan"), float("nan"), float("nan")
    times, values, kinds = turning_points(t, a)
    max_times, min_times = times[kinds == 1], times[kinds == -1]
    if max(max_times.size, min_times.size) < 2 or min(max_times.size, min_times.size) < 1:
        return float(a.mean()), float("nan"), float("nan")
    cycle_times = max_times if max_times.size >= min_times.size else min_times
    whole = (t >= cycle_times[0]) & (t <= cycle_times[-1])
    mean = float(np.trapezoid(a[whole], t[whole]) / (t[whole][-1] - t[whole][0]))
    amplitude = 0.5 * (float(values[kinds == 1].mean()) - float(values[kinds == -1].mean()))
    omega = 2.0 * math.pi * (cycle_times.size - 1) / (cycle_times[-1] - cycle_times[0])
    return mean, amplitude, omega


def first_turning_point(time: np.ndarray, mean_angle: np.ndarray) -> float:
    """The first maximum of <phi> [rad]; nan if it never turns."""
    times, values, kinds = turning_points(time, mean_angle)
    maxima = values[kinds == 1]
    return float(maxima[0]) if maxima.size else float("nan")


def run_outcome(scene, summary: np.ndarray, time: np.ndarray, phi: np.ndarray, spin: np.ndarray,
                drum: np.ndarray, wall_time: float, on_wall: np.ndarray | None = None) -> dict:
    """The outcome row of one run (see ``result.OUTCOME_COLUMNS``).

    ``time`` (S,), ``phi`` (S, N) unwrapped, ``spin`` (S, N), ``drum`` (S,) the drum angle
    and ``on_wall`` (S, N) bool (wall contact bit) are the samples the kernel filled;
    ``summary`` its summary slots.  Without ``on_wall`` the ramp thresholds are NaN.
    """
    status_code = int(summary[k.S_STATUS])
    stop_code = int(summary[k.S_STOP])
    steps = int(summary[k.S_STEPS])
    simulated = steps * scene.dt
    failed = status_code != k.STATUS_OK
    state = "failed" if failed else k.STATE_NAMES[int(summary[k.S_STATE])]
    centrifugal = state == "centrifugal"
    t_centrifugal = float(summary[k.S_T_CENTRIFUGAL]) if centrifugal else float("nan")
    revolutions = float("nan")
    regime = ""
    if not failed:
        if centrifugal:
            onset = int(round(t_centrifugal / scene.sample_interval))
            revolutions = abs(float(drum[onset] - drum[0])) / (2.0 * math.pi)
            regime = "III" if revolutions <= 1.0 + 1e-9 else "II"
        elif state == "not_centrifugal":
            regime = "I"

    mean_angle = phi.mean(axis=1)
    mean_deg = amplitude_deg = omega_osc = float("nan")
    if not centrifugal and time.size >= 3:
        since = None
        if stop_code == k.STOPPED_PERIODIC:  # the last cycles are periodic: analyse exactly those
            times, _, kinds = turning_points(time, mean_angle)
            maxima = times[kinds == 1]
            if maxima.size > scene.periodic_cycles:
                since = float(maxima[-(scene.periodic_cycles + 1)])
        mean, amplitude, omega_osc = oscillation(time, mean_angle, since)
        mean_deg, amplitude_deg = math.degrees(mean), math.degrees(amplitude)

    # rates over the last window of the run: the final state
    start = max(int(summary[k.S_WINDOW_START]), 0)
    orbit_rate = spin_rate = float("nan")
    turned = float(drum[-1] - drum[start]) if time.size else 0.0
    if time.size - start >= 2 and turned != 0 and scene.omega != 0:
        orbit_rate = float((phi[-1] - phi[start]).mean() / turned)
        spin_rate = float(spin[start:].mean() / scene.omega)

    omega_up = omega_down = float("nan")
    if not failed and on_wall is not None and scene.spin_up_time > 0 and scene.spin_down_time > 0:
        omega_t = ramp_omega(time, scene.omega_start, scene.omega, scene.spin_up_time, scene.spin_down_time)
        found = ramp_thresholds(time, phi, drum, on_wall, omega_t)
        omega_up, omega_down = found["omega_up"], found["omega_down"]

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
        "phi_max_deg": math.degrees(float(phi.max())),
        "phi_min_deg": math.degrees(float(phi.min())),
        "mean_phi_deg": mean_deg,
        "amplitude_deg": amplitude_deg,
        "oscillation_omega_rad_s": omega_osc,
        "orbit_rate": orbit_rate,
        "spin_rate": spin_rate if scene.rotating else 0.0,
        "omega_up_rad_s": omega_up,
        "omega_down_rad_s": omega_down,
        "steps": steps,
        "simulated_time_s": simulated,
        "wall_time_s": wall_time,
        "stopped_early": stop_code in (k.STOPPED_CENTRIFUGAL, k.STOPPED_PERIODIC),
        "stop_reason": k.STOP_NAMES[stop_code],
        "skipped_time_s": max(0.0, scene.end_time - simulated) if stop_code != k.STOPPED_FAILED else 0.0,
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
