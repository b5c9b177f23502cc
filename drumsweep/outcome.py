"""Outcomes of one run (SPEC section 3), from the kernel's summary and the sampled angles.

Definitions (documented in the README too):

* **centrifugal state**: over a window of ``window_revolutions`` drum revolutions, every
  particle stays within ``wall_gap_tolerance`` of the wall at every sample, and advances
  by at least ``min_orbit_rate`` times the angle the drum turned.  ``t_centrifugal_s`` is
  the start of the first such window (the kernel checks it at every sample).
* **regime of a run**: III if centrifugal with the window starting within the first drum
  revolution (t_centrifugal <= 2 pi / Omega), II if centrifugal later, I if not centrifugal.
* **turning points** of the mean angle <phi>(t): sign changes of its slope, with a
  hysteresis of ``TURNING_HYSTERESIS`` so that contact jitter is not counted, refined by a
  parabola through the three samples around each extreme.
* **after the transient**: the second half of the simulated time, or, for a run stopped as
  periodic, its last ``periodic_cycles`` cycles; cut to whole cycles.
"""
from __future__ import annotations

import math

import numpy as np

from . import kernels as k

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
                wall_time: float) -> dict:
    """The outcome row of SPEC section 3 (see ``result.OUTCOME_COLUMNS``)."""
    status_code = int(summary[k.S_STATUS])
    stop_code = int(summary[k.S_STOP])
    steps = int(summary[k.S_STEPS])
    simulated = steps * scene.dt
    centrifugal = not math.isnan(summary[k.S_T_CENTRIFUGAL])
    t_centrifugal = float(summary[k.S_T_CENTRIFUGAL])
    omega = scene.omega
    period = 2.0 * math.pi / abs(omega) if omega != 0 else float("inf")
    revolutions = t_centrifugal / period if centrifugal else float("nan")
    if centrifugal:
        regime = "III" if t_centrifugal <= period + 1e-12 else "II"
    else:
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

    # rates over the last window (centrifugal) or the last window-length of the run
    window = scene.window_revolutions * period if omega != 0 else time[-1]
    tail = time >= (t_centrifugal + window if centrifugal else time[-1]) - window - 1e-12
    if centrifugal:
        tail &= time <= t_centrifugal + window + 1e-12
    orbit_rate = spin_rate = float("nan")
    if omega != 0 and tail.sum() >= 2:
        span = time[tail][-1] - time[tail][0]
        turned = _drum_angle(time[tail][-1], scene) - _drum_angle(time[tail][0], scene)
        if span > 0 and turned != 0:
            orbit_rate = float((phi[tail][-1] - phi[tail][0]).mean() / turned)
            spin_rate = float(spin[tail].mean() / omega)

    failed = status_code != k.STATUS_OK
    return {
        "status": "failed" if failed else "ok",
        "failure_reason": _failure_text(status_code, summary, scene) if failed else "",
        "centrifugal": bool(centrifugal and not failed),
        "state": "failed" if failed else ("centrifugal" if centrifugal else "not_centrifugal"),
        "t_centrifugal_s": t_centrifugal,
        "revolutions_to_centrifugal": revolutions,
        "regime": regime if not failed else "",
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
        "steps": steps,
        "simulated_time_s": simulated,
        "wall_time_s": wall_time,
        "stopped_early": stop_code in (k.STOPPED_CENTRIFUGAL, k.STOPPED_PERIODIC),
        "stop_reason": k.STOP_NAMES[stop_code],
        "skipped_time_s": max(0.0, scene.end_time - simulated) if stop_code != k.STOPPED_FAILED else 0.0,
    }


def _drum_angle(t: float, scene) -> float:
    return float(k.drum_angle(t, scene.omega, scene.spin_up_time))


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
