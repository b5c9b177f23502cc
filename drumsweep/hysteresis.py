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


class RampRecorder:
    """The passes over the top of a run on a drum ramp, gathered sample by sample (``add``), and
    the thresholds they give (``thresholds``; definitions in the module docstring).

    Per particle it keeps the highest level (2k+1) pi its angle reached and the previous
    sample's angle and wall contact; per pass the time, Omega and the drum angle there (each
    interpolated linearly between the two samples around the crossing) and the branch (rising
    or falling Omega) of that interval; and the drum angle at the last falling sample.
    ``direction`` is the drum's turning direction (+1: Omega >= 0).
    """

    def __init__(self, count: int, direction: float = 1.0):
        self.direction = direction
        self.highest = np.full(count, -np.inf)  # highest level index k reached (a >= (2k+1) pi)
        self.previous: tuple | None = None  # (time, a (N,), on_wall (N,), drum, omega) of the last sample
        self.rising: list[list[tuple[float, float]]] = [[] for _ in range(count)]  # per particle (t, Omega)
        self.falling: list[list[tuple[float, float, float]]] = [[] for _ in range(count)]  # (t, drum, Omega)
        self.fall_end_drum = math.nan  # the drum angle at the last sample whose interval Omega fell over
        self.passes: list[list[tuple[int, float]]] = [[] for _ in range(count)]  # per particle (sample, t), all
        self.samples = 0

    def add(self, time: np.ndarray, phi: np.ndarray, drum: np.ndarray, on_wall: np.ndarray,
            omega: np.ndarray) -> None:
        """Take the next samples: ``time`` (S,) [s], ``phi`` (S, N) unwrapped [rad], ``drum`` (S,)
        [rad], ``on_wall`` (S, N) bool, ``omega`` (S,) Omega at each sample [rad/s]."""
        if time.size == 0:
            return
        a = self.direction * np.asarray(phi, dtype=float)
        level = np.floor((a - math.pi) / (2.0 * math.pi))  # highest k with a >= (2k+1) pi
        on_wall = np.asarray(on_wall, dtype=bool)
        if self.previous is None:  # the run's first sample: no interval ends there
            self.previous = (time[0], a[0], on_wall[0], drum[0], omega[0])
            self.highest = level[0].copy()
            self.samples = 1
            time, a, level, on_wall, drum, omega = time[1:], a[1:], level[1:], on_wall[1:], drum[1:], omega[1:]
        t0, a0, wall0, drum0, omega0 = self.previous
        times, angles = np.concatenate([[t0], time]), np.vstack([a0[None], a])
        walls = np.vstack([wall0[None], on_wall])
        drums, omegas = np.concatenate([[drum0], drum]), np.concatenate([[omega0], omega])
        highest = np.maximum.accumulate(np.vstack([self.highest[None], level]), axis=0)
        falling = np.nonzero(np.diff(omegas) < 0)[0]  # intervals (j, j+1) of the stacked samples
        if falling.size:
            self.fall_end_drum = float(drums[falling[-1] + 1])
        for j, i in zip(*np.nonzero((highest[1:] > highest[:-1]) & walls[:-1] & walls[1:])):
            t = self._pass(i, (2.0 * highest[j + 1, i] + 1.0) * math.pi, times[j:j + 2], angles[j:j + 2, i],
                           drums[j:j + 2], omegas[j:j + 2])
            self.passes[i].append((self.samples + int(j), t))  # j + 1 in the stack is sample self.samples + j
        self.highest = highest[-1]
        self.previous = (times[-1], angles[-1], walls[-1], drums[-1], omegas[-1])
        self.samples += time.size

    def _pass(self, i: int, target: float, times: np.ndarray, angles: np.ndarray, drums: np.ndarray,
              omegas: np.ndarray) -> float:
        """Record particle i's pass over ``target`` [rad] within the interval of these two samples; its time [s]."""
        before, after = angles
        weight = min(max((target - before) / (after - before if after > before else 1.0), 0.0), 1.0)
        t = float(times[0] + weight * (times[1] - times[0]))
        change = omegas[1] - omegas[0]
        if change > 0:
            self.rising[i].append((t, float(np.interp(t, times, omegas))))
        elif change < 0:
            self.falling[i].append((t, float(np.interp(t, times, drums)), float(np.interp(t, times, omegas))))
        return t

    def thresholds(self) -> dict[str, float]:
        """``omega_up``, ``omega_down`` [rad/s] and their times ``t_up``, ``t_down`` [s]; NaN where not found."""
        out = {"omega_up": math.nan, "omega_down": math.nan, "t_up": math.nan, "t_down": math.nan}
        if self.samples < 2:
            return out
        firsts = [passes[0] if passes else None for passes in self.rising]
        if firsts and all(first is not None for first in firsts):
            out["t_up"], out["omega_up"] = max(firsts, key=lambda first: first[0])
        losses = []
        for passes in self.falling:
            if not passes:
                return out
            t_last, drum_last, omega_last = passes[-1]
            if self.direction * (self.fall_end_drum - drum_last) >= 2.0 * math.pi * LOSS_REVOLUTIONS * (1 - 1e-12):
                losses.append((t_last, omega_last))
        if losses:
            out["t_down"], out["omega_down"] = min(losses, key=lambda loss: loss[0])
        return out


def top_passes(time: np.ndarray, phi: np.ndarray, on_wall: np.ndarray, direction: float = 1.0) -> np.ndarray:
    """Passes over the top of one particle (``RampRecorder``): (P, 2) array of (sample index j,
    time), j the sample after the crossing.  ``time`` (S,), ``phi`` (S,) unwrapped [rad], ``on_wall`` (S,) bool."""
    recorder = RampRecorder(1, direction)
    time = np.asarray(time, dtype=float)
    recorder.add(time, np.asarray(phi, dtype=float)[:, None], np.zeros(time.size),
                 np.asarray(on_wall, dtype=bool)[:, None], np.zeros(time.size))
    return np.array(recorder.passes[0], dtype=float).reshape(-1, 2)


def ramp_thresholds(time: np.ndarray, phi: np.ndarray, drum: np.ndarray, on_wall: np.ndarray,
                    omega: np.ndarray) -> dict[str, float]:
    """``omega_up``, ``omega_down`` [rad/s] and their times ``t_up``, ``t_down`` [s] of recorded
    samples (module docstring): a ``RampRecorder`` fed all of them at once.

    ``time`` (S,) [s]; ``phi`` (S, N) unwrapped angles [rad]; ``drum`` (S,) drum angle
    [rad]; ``on_wall`` (S, N) bool; ``omega`` (S,) Omega at each sample [rad/s].  NaN where a
    threshold is not found.
    """
    time = np.asarray(time, dtype=float)
    drum = np.asarray(drum, dtype=float)
    phi = np.asarray(phi, dtype=float).reshape(time.size, -1)
    on_wall = np.asarray(on_wall, dtype=bool).reshape(time.size, -1)
    direction = 1.0 if time.size < 2 or drum[-1] >= drum[0] else -1.0
    recorder = RampRecorder(phi.shape[1], direction)
    recorder.add(time, phi, drum, on_wall, np.asarray(omega, dtype=float))
    return recorder.thresholds()
