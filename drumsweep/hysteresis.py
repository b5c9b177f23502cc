"""Thresholds of a drum ramp: where the centrifugal state sets in going up and is lost going down.

Pure functions, numpy arrays in, numbers out.  ``outcome.run_outcome`` calls
:func:`ramp_thresholds` in the worker on every sample of a run whose drum ramps up and back
down (``drum.spin_up_time`` and ``drum.spin_down_time`` both > 0); the ``hysteresis`` sweep
(``sweep.HysteresisSearch``) collects the two numbers per (mu_w, rate).

Definitions (also in the README and docs/hysteresis.md):

* A **pass over the top** of a particle: its unwrapped angle phi, counted in the drum's turning
  direction, reaches the next level (2k+1) pi above every level it reached before (each level
  counts once: sliding back and crossing it again is not a new pass), and the particle is on
  the wall (gap <= ``outcome.wall_gap_tolerance``) at both samples around the crossing.  A
  particle flying across the upper half of the drum does not pass on the wall.  The pass time
  is interpolated linearly between the two samples, Omega at that time likewise.
* The **rising branch** are the sample intervals over which Omega(t) grows, the **falling
  branch** those over which it shrinks (a constant Omega belongs to neither).
* ``omega_up``: per particle, Omega at its first pass on the rising branch; over particles the
  largest (the state "every particle rides" sets in when the last one joins).  NaN if some
  particle never passes on the rising branch.
* ``omega_down``: per particle, its last pass on the falling branch counts as the **loss** if
  the drum then still turns at least ``LOSS_REVOLUTIONS`` revolutions before the falling branch
  ends (a particle riding with the wall orbits at (D/2)/R ~ 1.1 times the drum and would have
  passed again); a particle whose last falling pass is closer to the end of the branch still
  rides at its end.  Over particles the loss that comes first (the state is lost when the
  first particle drops), and Omega at it.  NaN if some particle never passes on the falling
  branch or no particle is lost.

The pass marks the ride only to within half a revolution: at 15 rad/s and a ramp rate of
1 rad/s^2 Omega changes by about 0.2 rad/s over half a revolution.
"""
from __future__ import annotations

import math

import numpy as np

#: A particle whose last pass on the falling branch is followed by at least this many drum
#: revolutions of that branch has been lost; otherwise it still rides at the branch's end.
LOSS_REVOLUTIONS = 1.0


def top_passes(time: np.ndarray, phi: np.ndarray, on_wall: np.ndarray, direction: float = 1.0) -> np.ndarray:
    """Passes over the top of one particle: (P, 2) array of (sample index j, time).

    ``time`` (S,), ``phi`` (S,) unwrapped [rad], ``on_wall`` (S,) bool.  A pass is the sample
    interval (j-1, j) in which ``direction * phi`` first reaches a level (2k+1) pi that it
    had not reached before, with the particle on the wall at j-1 and j; the time is
    interpolated linearly to the level.
    """
    a = direction * np.asarray(phi, dtype=float)
    if a.size < 2:
        return np.empty((0, 2))
    level = np.floor((a - math.pi) / (2.0 * math.pi))  # highest k with a >= (2k+1) pi
    highest = np.maximum.accumulate(level)
    new = np.nonzero(highest[1:] > highest[:-1])[0] + 1
    wall = np.asarray(on_wall, dtype=bool)
    new = new[wall[new] & wall[new - 1]]
    if new.size == 0:
        return np.empty((0, 2))
    target = (2.0 * highest[new] + 1.0) * math.pi
    before, after = a[new - 1], a[new]
    weight = np.clip((target - before) / np.where(after > before, after - before, 1.0), 0.0, 1.0)
    t = time[new - 1] + weight * (time[new] - time[new - 1])
    return np.column_stack([new.astype(float), t])


def ramp_thresholds(time: np.ndarray, phi: np.ndarray, drum: np.ndarray, on_wall: np.ndarray,
                    omega: np.ndarray) -> dict[str, float]:
    """``omega_up``, ``omega_down`` [rad/s] and their times ``t_up``, ``t_down`` [s] (module docstring).

    ``time`` (S,) [s]; ``phi`` (S, N) unwrapped angles [rad]; ``drum`` (S,) drum angle
    [rad]; ``on_wall`` (S, N) bool; ``omega`` (S,) Omega at each sample [rad/s].  NaN where a
    threshold is not found.
    """
    time = np.asarray(time, dtype=float)
    omega = np.asarray(omega, dtype=float)
    drum = np.asarray(drum, dtype=float)
    phi = np.asarray(phi, dtype=float).reshape(time.size, -1)
    on_wall = np.asarray(on_wall, dtype=bool).reshape(time.size, -1)
    out = {"omega_up": math.nan, "omega_down": math.nan, "t_up": math.nan, "t_down": math.nan}
    if time.size < 2:
        return out
    direction = 1.0 if drum[-1] >= drum[0] else -1.0
    change = np.diff(omega)  # change[j-1]: over the interval (j-1, j)
    falling_samples = np.nonzero(change < 0)[0] + 1
    fall_end = int(falling_samples[-1]) if falling_samples.size else -1
    loss_angle = 2.0 * math.pi * LOSS_REVOLUTIONS

    firsts: list[float] = []
    losses: list[float] = []
    every_falls = True
    for i in range(phi.shape[1]):
        passes = top_passes(time, phi[:, i], on_wall[:, i], direction)
        index = passes[:, 0].astype(int)
        rising = passes[change[index - 1] > 0] if index.size else passes
        falling = passes[change[index - 1] < 0] if index.size else passes
        firsts.append(float(rising[0, 1]) if rising.size else math.nan)
        if not falling.size:
            every_falls = False
            continue
        t_last = float(falling[-1, 1])
        turned_after = direction * (drum[fall_end] - np.interp(t_last, time, drum))
        if turned_after >= loss_angle * (1 - 1e-12):
            losses.append(t_last)
    if firsts and not any(math.isnan(t) for t in firsts):
        out["t_up"] = max(firsts)
        out["omega_up"] = float(np.interp(out["t_up"], time, omega))
    if every_falls and losses:
        out["t_down"] = min(losses)
        out["omega_down"] = float(np.interp(out["t_down"], time, omega))
    return out
