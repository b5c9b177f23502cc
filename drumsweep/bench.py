"""Benchmarks: run time against error, the stability stress test, and kernel performance.

``python -m drumsweep.bench`` runs all three sections and writes ``docs/benchmarks.md`` with
the figures ``docs/figures/bench_*.png``; ``--quick`` is a < 1 minute smoke version for CI;
``--only work-precision|stability|performance`` runs one section (then the markdown goes to
stdout unless ``--out`` is given).  ``scripts/bench_*.py`` are thin wrappers around this
module.

What is measured
----------------
1. **Work-precision** (section "Run time against error").  Error measures with a known answer,
   each run over a grid of the numerical knobs (``time.steps_per_contact`` = t_c / dt,
   ``contact.stiffness`` k_n, ``contact.tangential_damping`` gamma_s as a multiple of its
   resolved default 5 m_t / t_c; the integrator is fixed: velocity Verlet with forces at the
   half-step velocity).  Cost is ``wall_time_s / simulated_time_s`` (the run's own kernel
   time per simulated second, minimum over repeats):

   a. first turning point of one non-rotating particle in full sliding (Omega = 60 rad/s, from
      rest at phi = 0) against ``analytic.turning_angle_deg`` (eq. one_part3);
   b. small-oscillation frequency (released at rest at phi0 + 2 deg) against
      ``analytic.small_oscillation_omega`` (eq. focus; R = 0.045 m);
   c. Omega_c at mu_w = 0.9 (regime III) by bisection over ``drum.omega`` to 0.01 rad/s,
      against a converged DEM reference (large k_n, small dt) and against the rigid-contact
      stick-slip ODE of :func:`rigid_critical_omega`;
   d. 20 rotating particles: the time-averaged <phi> of a pile at Omega = 5 rad/s (averaged
      over seeds, against a converged reference, with the seed-to-seed scatter as the floor),
      and the outcome of the suggested Omega = 30 rad/s case;
   e. the restitution of one wall collision against the configured e_n.

2. **Stability** (section "Stability stress test").  A grid over dt (t_c/200 .. beyond the
   limit), k_n (1e3 .. 1e7 N/m), e_n (0.1 .. 1), gamma_s (0.01 .. 10 x default) and Omega
   (0 .. 200 rad/s) for one particle (both kinds) and for 28 rotating particles packed and
   settled in the drum.  Every combination is refused by ``scene.resolve`` (``SceneError``),
   or run and flagged failed by the kernel's guard, or run ok -- and then its trajectory is
   checked (finite, every centre inside the drum) and its error on a known answer reported.
   Combinations beyond the limit are also forced through (``dataclasses.replace`` of the
   resolved scene, bypassing the config check) to see what the guard does with them.  The
   measured stability limit (smallest dt at which a real run fails) is compared with the
   predicted one (``limits['dt_stability_*']``).

3. **Performance**.  ns per step of each kernel path (``kernels.advance_one`` for one
   particle, ``kernels.advance_many`` for N, rotating or not), what the one-particle path and
   the early stops save, cost against N, numba compile time cold (fresh ``NUMBA_CACHE_DIR``
   in a subprocess) and cached, first call against steady state, and the first CLI run.
"""
from __future__ import annotations

import argparse
import contextlib
import dataclasses
import datetime as _dt
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from . import analytic
from . import engine
from . import kernels as k
from .config import Scene, scene_with
from .outcome import oscillation
from .scene import ResolvedScene, SceneError, resolve

SECTIONS = ("work-precision", "stability", "performance")

#: Default numerical knobs (config defaults): steps per contact, k_n [N/m], gamma_s factor.
DEFAULT_STEPS_PER_CONTACT = 50.0
DEFAULT_STIFFNESS = 1.0e4

#: Targets of issue 5 for the default settings.
TARGET_TURNING_DEG = 0.005
TARGET_FREQUENCY_REL = 2.0e-3
TARGET_OMEGA_C = 0.25  # the sweep's search tolerance [rad/s]
TARGET_COST_RATIO = 2.0
#: Issue 2 targets for the kernels.
TARGET_NS_ONE = 40.0
TARGET_NS_TWENTY = 600.0
TARGET_FIRST_CLI_S = 3.0

CENTRE_RADIUS = analytic.centre_radius(0.10, 0.01)  # R = 0.045 m
WALL_RADIUS = 0.05
TURNING_FRICTIONS = (0.47, 0.55)
OSCILLATION_FRICTION = 0.47
OSCILLATION_OFFSET_DEG = 2.0
CRITICAL_FRICTION = 0.9
MANY_CHANGES = {"particles.count": 20, "particles.rotating": True, "contact.friction": 0.25,
                "contact.wall_friction": 0.5}
COLLISION_SPEED = 0.5  # [m/s]


def log(message: str) -> None:
    print(f"[bench {time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


# =========================================================================== settings
@dataclasses.dataclass(frozen=True)
class Setting:
    """The numerical knobs of one work-precision point."""

    steps_per_contact: float = DEFAULT_STEPS_PER_CONTACT
    stiffness: float = DEFAULT_STIFFNESS  # k_n [N/m]
    shear_factor: float = 1.0  # gamma_s / (5 m_t / t_c)

    @property
    def is_default(self) -> bool:
        return (self.steps_per_contact == DEFAULT_STEPS_PER_CONTACT and self.stiffness == DEFAULT_STIFFNESS
                and self.shear_factor == 1.0)

    @property
    def label(self) -> str:
        text = f"t_c/{self.steps_per_contact:g}, k_n {self.stiffness:.0e}"
        if self.shear_factor != 1.0:
            text += f", gamma_s x{self.shear_factor:g}"
        return text

    def changes(self, rotating: bool = False) -> dict[str, Any]:
        shear = None
        if self.shear_factor != 1.0:
            shear = self.shear_factor * default_shear(self.stiffness, rotating)
        return {"time.steps_per_contact": self.steps_per_contact, "contact.stiffness": self.stiffness,
                "contact.tangential_damping": shear}

    def as_dict(self) -> dict[str, float]:
        return {"steps_per_contact": self.steps_per_contact, "stiffness": self.stiffness,
                "shear_factor": self.shear_factor}


DEFAULT_SETTING = Setting()


def default_shear(stiffness: float, rotating: bool = False, restitution: float = 0.9) -> float:
    """The resolved default gamma_s = 5 m_t / t_c of a wall contact [N s/m]."""
    scene = scene_with(Scene(), {"contact.stiffness": stiffness, "particles.rotating": rotating,
                                 "contact.restitution": restitution})
    return resolve(scene).tangential_damping


def build(changes: dict[str, Any]) -> ResolvedScene:
    """Resolve the default scene with dotted changes; raises ``SceneError`` or ``ValueError``."""
    return resolve(scene_with(Scene(), changes))


def force_dt(scene: ResolvedScene, dt: float) -> ResolvedScene:
    """The same scene with a time step the config check would refuse (bypasses ``resolve``).

    The sample interval becomes the nearest whole number of steps, the step count covers
    the same end time; ``limits`` keep the values ``resolve`` computed.
    """
    per_sample = max(1, round(scene.sample_interval / dt))
    n_steps = math.ceil(scene.end_time / dt - 1e-9)
    return dataclasses.replace(scene, dt=dt, steps_per_sample=per_sample, sample_interval=per_sample * dt,
                               n_steps=n_steps, end_time=n_steps * dt)


def effective_steps(scene: ResolvedScene) -> float:
    """t_c,min / dt actually used (dt is rounded so that the sample interval is whole steps)."""
    return scene.limits["contact_time_min"] / scene.dt


def timed_run(scene: ResolvedScene, repeats: int = 3, keep_trajectory: bool = True):
    """Run a scene ``repeats`` times from the same start; (last result, min wall / simulated s)."""
    pos, vel, spin = engine.start_state(scene)
    best = math.inf
    result = None
    for _ in range(max(1, repeats)):
        result = engine.simulate(scene, pos, vel, spin, keep_trajectory=keep_trajectory)
        out = result.outcome
        if out["simulated_time_s"] > 0:
            best = min(best, out["wall_time_s"] / out["simulated_time_s"])
    return result, best


def pareto_front(costs: Sequence[float], errors: Sequence[float]) -> list[int]:
    """Indices of the points no other point beats in both cost and error, cheapest first."""
    order = sorted(range(len(costs)), key=lambda i: (costs[i], errors[i]))
    front, best = [], math.inf
    for i in order:
        if math.isfinite(errors[i]) and errors[i] < best:
            front.append(i)
            best = errors[i]
    return front


def load_average() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:  # pragma: no cover - not Linux
        return "n/a"


# =========================================================================== rigid reference
def rigid_centrifugal(omega: float, wall_friction: float, radius: float = CENTRE_RADIUS,
                      wall_radius: float = WALL_RADIUS, gravity: float = analytic.GRAVITY,
                      turns: float = 2.0) -> bool:
    """Does a rigid, non-rotating particle started at rest at phi = 0 ride over the top?

    The rigid-contact limit of the DEM (k_n -> inf, gamma_s -> inf, dt -> 0): the particle
    stays on the circle of radius R while the normal force per mass n = R phi'^2 + g cos phi
    is positive; the wall surface moves at Omega * wall_radius, so a stuck particle orbits
    at w = Omega wall_radius / R.  Phases: slipping behind the wall (friction +mu n, eq.
    one_part1), stuck (phi' = w while g |sin phi| <= mu n), slipping ahead (friction -mu n).
    Returns True if it completes ``turns`` revolutions without n reaching 0 (detachment) and
    without turning back.
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    mu, g, R = float(wall_friction), gravity, radius
    w = omega * wall_radius / R
    phi, rate, mode = 0.0, 0.0, -1  # -1 slower than the wall, 0 stuck, +1 faster
    goal = 2.0 * math.pi * turns
    for _ in range(200):
        if phi >= goal:
            return True
        if mode == 0:
            def excess(p):
                return g * abs(math.sin(p)) - mu * (R * w * w + g * math.cos(p))
            grid = np.linspace(phi, phi + 2.0 * math.pi, 4001)
            values = np.array([excess(p) for p in grid])
            above = np.nonzero(values[1:] > 0.0)[0]
            if above.size == 0:
                return True  # sticks all the way round
            j = int(above[0]) + 1
            phi = brentq(excess, grid[j - 1], grid[j], xtol=1e-13) if values[j - 1] <= 0 else grid[j]
            mode = -1 if math.sin(phi) > 0 else 1
            rate = w * (1.0 - 1e-12 * mode)
            continue
        sign = 1.0 if mode == -1 else -1.0

        def rhs(_t, y, sign=sign):
            return [y[1], (-g * math.sin(y[0]) + sign * mu * (g * math.cos(y[0]) + R * y[1] ** 2)) / R]

        def catch(_t, y):
            return y[1] - w

        def detach(_t, y):
            return R * y[1] ** 2 + g * math.cos(y[0])

        def turn(_t, y):
            return y[1]

        catch.terminal = detach.terminal = turn.terminal = True  # type: ignore[attr-defined]
        catch.direction = 1.0 if mode == -1 else -1.0  # type: ignore[attr-defined]
        detach.direction = turn.direction = -1.0  # type: ignore[attr-defined]
        sol = solve_ivp(rhs, (0.0, 20.0), [phi, rate], events=[catch, detach, turn], rtol=1e-11, atol=1e-12,
                        max_step=1e-3)
        if sol.t_events[1].size or sol.t_events[2].size or not sol.t_events[0].size:
            return False
        phi, rate = float(sol.y_events[0][0][0]), w
        n = R * w * w + g * math.cos(phi)
        if g * abs(math.sin(phi)) <= mu * n:
            mode = 0
        else:
            mode = 1 if -g * math.sin(phi) > mu * n else -1
            rate = w * (1.0 + 1e-12 * mode)
    return phi >= goal


def rigid_critical_omega(wall_friction: float = CRITICAL_FRICTION, tolerance: float = 1e-4) -> float:
    """Lowest Omega [rad/s] at which :func:`rigid_centrifugal` holds (bisection).

    Bracketed by contact over the top, sqrt(g R)/(D/2) (13.3 rad/s), and sticking all the
    way round (16.2 rad/s at mu_w = 0.9), ``analytic.omega_contact_over_top`` and
    ``analytic.omega_stick_all_round``.
    """
    low = analytic.omega_contact_over_top(CENTRE_RADIUS, WALL_RADIUS)
    high = analytic.omega_stick_all_round(wall_friction, CENTRE_RADIUS, WALL_RADIUS) * 1.001
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if rigid_centrifugal(mid, wall_friction) else (mid, high)
    return 0.5 * (low + high)


# =========================================================================== work-precision
def _turning_scene(setting: Setting, wall_friction: float) -> ResolvedScene:
    return build({"drum.omega": 60.0, "contact.wall_friction": wall_friction, "time.end": 0.4,
                  **setting.changes()})


def measure_turning_point(setting: Setting, repeats: int) -> dict[str, Any]:
    """(a) first turning point against eq. one_part3, for each of ``TURNING_FRICTIONS``."""
    row: dict[str, Any] = {**setting.as_dict()}
    errors, costs = [], []
    for mu in TURNING_FRICTIONS:
        scene = _turning_scene(setting, mu)
        result, cost = timed_run(scene, repeats, keep_trajectory=False)
        error = result.outcome["first_turning_point_deg"] - analytic.turning_angle_deg(mu)
        row[f"error_deg_{mu:g}"] = error
        errors.append(abs(error))
        costs.append(cost)
        row["effective_steps"] = effective_steps(scene)
    row["error"] = max(errors)
    row["cost"] = float(np.mean(costs))
    return row


def oscillation_ode_bias() -> float:
    """omega(2 deg amplitude) / omega(small) - 1 of the rigid ODE itself (eq. one_part1)."""
    mu = OSCILLATION_FRICTION
    start = analytic.fixpoint_angle(mu) + math.radians(OSCILLATION_OFFSET_DEG)
    t, phi, _ = analytic.full_sliding_trajectory(mu, CENTRE_RADIUS, 5.0, phi0=start, max_step=2e-4)
    grid = np.arange(0.0, 5.0, 1e-3)
    _, _, omega = oscillation(grid, np.interp(grid, t, phi))
    return omega / analytic.small_oscillation_omega(mu, CENTRE_RADIUS) - 1.0


def measure_frequency(setting: Setting, repeats: int, bias: float) -> dict[str, Any]:
    """(b) small-oscillation frequency about phi0 = arctan mu_w against eq. focus."""
    mu = OSCILLATION_FRICTION
    start = analytic.fixpoint_angle(mu) + math.radians(OSCILLATION_OFFSET_DEG)
    scene = build({"drum.omega": 60.0, "contact.wall_friction": mu, "initial.angle": start, "time.end": 5.0,
                   **setting.changes()})
    result, cost = timed_run(scene, repeats, keep_trajectory=False)
    relative = result.outcome["oscillation_omega_rad_s"] / analytic.small_oscillation_omega(mu, CENTRE_RADIUS) - 1
    return {**setting.as_dict(), "effective_steps": effective_steps(scene), "relative_error": relative,
            "error": abs(relative), "numerical_error": abs(relative - bias), "cost": cost,
            "simulated_s": result.outcome["simulated_time_s"], "stop": result.outcome["stop_reason"]}


def _critical_scene(setting: Setting, omega: float, end: float, extra: dict[str, Any] | None = None):
    return build({"drum.omega": omega, "contact.wall_friction": CRITICAL_FRICTION, "time.end": end,
                  **setting.changes(), **(extra or {})})


def critical_omega(setting: Setting, extra: dict[str, Any] | None = None, low: float = 14.5, high: float = 16.8,
                   tolerance: float = 0.01, end: float = 5.0) -> dict[str, Any]:
    """(c) bisection of Omega_c over ``drum.omega``: the lowest Omega whose run ends centrifugal."""
    runs = {"n": 0, "wall": 0.0, "sim": 0.0}

    def centrifugal(omega: float) -> bool:
        result = engine.run_scene(_critical_scene(setting, omega, end, extra), keep_trajectory=False)
        out = result.outcome
        runs["n"] += 1
        runs["wall"] += out["wall_time_s"]
        runs["sim"] += out["simulated_time_s"]
        return bool(out["centrifugal"])

    while centrifugal(low) and low > 8.0:
        low -= 1.5
    while not centrifugal(high) and high < 40.0:
        low, high = high, high + 2.0
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if centrifugal(mid) else (mid, high)
    return {"low": low, "high": high, "omega_c": 0.5 * (low + high), "runs": runs["n"],
            "bisection_wall_s": runs["wall"], "bisection_sim_s": runs["sim"]}


def measure_critical(setting: Setting, repeats: int, reference: dict[str, Any]) -> dict[str, Any]:
    """(c) Omega_c error against the converged reference; cost: a 2 s run riding at 16 rad/s."""
    found = critical_omega(setting)
    scene = _critical_scene(setting, 16.0, 2.0, {"outcome.early_stop": False})
    _, cost = timed_run(scene, repeats, keep_trajectory=False)
    resolution = 0.5 * (found["high"] - found["low"]) + 0.5 * (reference["high"] - reference["low"])
    return {**setting.as_dict(), **found, "effective_steps": effective_steps(scene),
            "error": abs(found["omega_c"] - reference["omega_c"]), "resolution": resolution, "cost": cost}


def _many_mean_angle(setting: Setting, omega: float, seed: int, end: float) -> tuple[float, float, dict]:
    scene = build({**MANY_CHANGES, "drum.omega": omega, "time.end": end, "seed": seed,
                   "outcome.early_stop": False, **setting.changes(rotating=True)})
    result = engine.run_scene(scene)
    out = result.outcome
    if out["status"] != "ok":
        return math.nan, math.nan, out
    trajectory = result.trajectory
    late = trajectory.time >= 1.0
    mean = float(np.degrees(trajectory.mean_phi[late].mean()))
    return mean, out["wall_time_s"] / out["simulated_time_s"], out


def measure_many(settings: Sequence[Setting], reference: Setting, seeds: Sequence[int], end: float,
                 omega: float = 5.0) -> dict[str, Any]:
    """(d) time-averaged <phi> (t >= 1 s) of 20 rotating particles, averaged over seeds."""
    rows = []
    for setting in [reference, *settings]:
        means, costs = [], []
        for seed in seeds:
            mean, cost, _ = _many_mean_angle(setting, omega, seed, end)
            means.append(mean)
            costs.append(cost)
        rows.append({**setting.as_dict(), "mean_phi_deg": float(np.mean(means)), "per_seed": means,
                     "scatter_deg": float(np.std(means, ddof=1)) if len(means) > 1 else math.nan,
                     "cost": float(np.nanmin(costs)), "reference": setting == reference})
    ref = rows[0]
    for row in rows:
        row["error"] = abs(row["mean_phi_deg"] - ref["mean_phi_deg"])
    # standard error of the difference of two seed means: the statistical floor
    scatter = float(np.nanmean([r["scatter_deg"] for r in rows]))
    floor = scatter * math.sqrt(2.0 / len(seeds)) if len(seeds) > 1 else math.nan
    return {"omega": omega, "end": end, "seeds": list(seeds), "rows": rows, "floor_deg": floor,
            "scatter_deg": scatter}


def measure_many_outcome(settings: Sequence[Setting], reference: Setting, seeds: Sequence[int],
                         omega: float = 30.0, end: float = 2.0) -> dict[str, Any]:
    """(d') the suggested Omega = 30 rad/s case: outcome and <phi> per seed and setting."""
    rows = []
    for setting in [reference, *settings]:
        per_seed = []
        for seed in seeds:
            scene = build({**MANY_CHANGES, "drum.omega": omega, "time.end": end, "seed": seed,
                           **setting.changes(rotating=True)})
            out = engine.run_scene(scene, keep_trajectory=False).outcome
            per_seed.append({"seed": seed, "centrifugal": bool(out["centrifugal"]), "orbit_rate": out["orbit_rate"],
                             "mean_phi_deg": out["mean_phi_deg"], "status": out["status"],
                             "cost": out["wall_time_s"] / max(out["simulated_time_s"], 1e-12)})
        rows.append({**setting.as_dict(), "reference": setting == reference, "per_seed": per_seed,
                     "cost": min(s["cost"] for s in per_seed)})
    ref = {s["seed"]: s for s in rows[0]["per_seed"]}
    for row in rows:
        row["agree"] = sum(s["centrifugal"] == ref[s["seed"]]["centrifugal"] for s in row["per_seed"])
    return {"omega": omega, "end": end, "seeds": list(seeds), "rows": rows}


def measure_restitution(setting: Setting, restitution: float = 0.9, phases: int = 3,
                        offsets: Sequence[float] = (0.0, 0.25, 0.5, 0.75)) -> dict[str, Any]:
    """(e) one head-on wall collision without gravity: rebound / impact speed against e_n.

    The error of one impact oscillates with the fractional part of t_c/dt and with where the
    contact starts between two steps, so it is the rms over t_c/dt = s + offset (s the
    setting's steps per contact) and over ``phases`` start shifts of a fraction of a step.
    """
    changes = {"drum.omega": 0.0, "contact.restitution": restitution, "contact.wall_friction": 0.0,
               "gravity": 0.0, "time.end": 0.26, "outcome.early_stop": False, **setting.changes()}
    contact_time = build(changes).limits["contact_time_min"]
    measured, errors = [], []
    for offset in offsets:
        dt = contact_time / (setting.steps_per_contact + offset)
        per_sample = max(1, round(1e-3 / dt))
        scene = build({**changes, "time.dt": dt, "time.sample_interval": per_sample * dt})
        for phase in range(phases):
            start = np.array([[0.0, COLLISION_SPEED * scene.dt * phase / phases]])
            result = engine.simulate(scene, start, np.array([[0.0, -COLLISION_SPEED]]), np.zeros(1))
            trajectory = result.trajectory
            after = trajectory.velocity[(trajectory.time > 0.12) & (trajectory.time < 0.25), 0, 1]
            value = float(after.mean()) / COLLISION_SPEED if after.size else math.nan
            measured.append(value)
            errors.append(value / restitution - 1.0)
    errors_arr = np.array(errors)
    return {**setting.as_dict(), "effective_steps": setting.steps_per_contact, "restitution": float(np.mean(measured)),
            "error": float(np.sqrt(np.mean(errors_arr**2))), "worst": float(np.max(np.abs(errors_arr)))}


def omega_c_sensitivity(reference: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    """Omega_c at mu_w = 0.9 when one knob moves away from the defaults."""
    cases: list[tuple[str, Setting, dict[str, Any]]] = [("defaults", DEFAULT_SETTING, {})]
    shear = (0.1, 0.3, 3.0, 10.0) if not quick else (0.3,)
    cases += [(f"gamma_s x{f:g}", Setting(shear_factor=f), {}) for f in shear]
    stiff = (1e3, 1e5, 1e6, 1e7) if not quick else (1e5,)
    cases += [(f"k_n {kn:.0e}", Setting(stiffness=kn), {}) for kn in stiff]
    rest = (0.1, 0.5, 1.0) if not quick else (0.5,)
    cases += [(f"e_n {e:g}", DEFAULT_SETTING, {"contact.restitution": e}) for e in rest]
    if not quick:
        cases += [("steps/contact 10", Setting(steps_per_contact=10), {}),
                  ("steps/contact 200", Setting(steps_per_contact=200), {}),
                  ("wall gap tol. 1e-5 m", DEFAULT_SETTING, {"outcome.wall_gap_tolerance": 1e-5}),
                  ("wall gap tol. 1e-6 m", DEFAULT_SETTING, {"outcome.wall_gap_tolerance": 1e-6}),
                  ("k_n 1e6, gap tol. 1e-6 m", Setting(stiffness=1e6), {"outcome.wall_gap_tolerance": 1e-6}),
                  ("k_n 1e6, gamma_s x10, gap 1e-6", Setting(stiffness=1e6, shear_factor=10, steps_per_contact=100),
                   {"outcome.wall_gap_tolerance": 1e-6})]
    rows = []
    for name, setting, extra in cases:
        found = critical_omega(setting, extra)
        rows.append({"case": name, **found, "shift": found["omega_c"] - reference["omega_c"]})
    return rows


def work_precision(quick: bool, repeats: int) -> dict[str, Any]:
    began = time.perf_counter()
    if quick:
        grid = [Setting(s, kn) for kn in (1e4, 1e5) for s in (5, 50)]
        critical_grid = [DEFAULT_SETTING, Setting(5, 1e4), Setting(50, 1e5)]
        reference_setting = Setting(50, 1e6)
        many_settings, many_reference, many_seeds, many_end = [DEFAULT_SETTING], Setting(100, 1e5), (1,), 2.0
        ring_settings, ring_reference, ring_seeds = [DEFAULT_SETTING], Setting(100, 1e5), (1,)
    else:
        grid = [Setting(s, kn) for kn in (1e3, 3e3, 1e4, 3e4, 1e5, 1e6) for s in (3, 5, 10, 20, 50, 100, 200)]
        critical_grid = [Setting(s, kn, f) for kn in (1e3, 1e4, 1e5, 1e6) for s in (5, 10, 20, 50, 100)
                         for f in (0.3, 1.0, 3.0, 10.0)]
        reference_setting = Setting(100, 1e7)
        many_settings = [Setting(s, kn) for kn in (1e4, 1e5) for s in (10, 20, 50, 100)] + [Setting(50, 1e4, 10.0)]
        many_reference, many_seeds, many_end = Setting(100, 1e6), (1, 2, 3), 4.0
        ring_settings = [Setting(10, 1e4), Setting(20, 1e4), DEFAULT_SETTING, Setting(100, 1e4), Setting(50, 1e5)]
        ring_reference, ring_seeds = Setting(100, 1e6), (1, 2, 3, 4)

    log("work-precision: (a) turning point")
    turning = [measure_turning_point(s, repeats) for s in grid]
    log("work-precision: (b) oscillation frequency")
    bias = oscillation_ode_bias()
    frequency = [measure_frequency(s, repeats, bias) for s in grid]
    log("work-precision: (e) wall restitution")
    restitution = [measure_restitution(s) for s in grid]
    costs = {(r["steps_per_contact"], r["stiffness"]): r["cost"] for r in turning}
    for row in restitution:
        row["cost"] = costs[(row["steps_per_contact"], row["stiffness"])]

    log("work-precision: (c) Omega_c reference and rigid limit")
    reference = critical_omega(reference_setting)
    reference["setting"] = reference_setting.as_dict()
    rigid = rigid_critical_omega()
    log("work-precision: (c) Omega_c grid")
    critical = []
    for setting in critical_grid:
        try:
            critical.append(measure_critical(setting, repeats, reference))
        except SceneError as err:  # beyond the tangential limit: not a valid point
            critical.append({**setting.as_dict(), "refused": str(err).split(";")[0]})
    log("work-precision: (c) Omega_c sensitivity")
    sensitivity = omega_c_sensitivity(reference, quick)
    log("work-precision: (d) 20 rotating particles")
    many = measure_many(many_settings, many_reference, many_seeds, many_end)
    ring = measure_many_outcome(ring_settings, ring_reference, ring_seeds)
    return {"turning": turning, "frequency": frequency, "frequency_ode_bias": bias, "restitution": restitution,
            "critical": critical, "critical_reference": reference, "rigid_omega_c": rigid,
            "omega_c_sensitivity": sensitivity, "many": many, "ring": ring,
            "seconds": time.perf_counter() - began}


def summarize(rows: list[dict[str, Any]], floor: float = 0.0) -> dict[str, Any]:
    """Default point, Pareto front, cheapest point reaching the default's error."""
    rows = [r for r in rows if "error" in r and math.isfinite(r.get("error", math.nan))]
    default = next((r for r in rows if Setting(r["steps_per_contact"], r["stiffness"],
                                               r.get("shear_factor", 1.0)).is_default), None)
    costs = [r["cost"] for r in rows]
    errors = [max(r["error"], floor) for r in rows]
    front = pareto_front(costs, errors)
    out: dict[str, Any] = {"front": [rows[i] for i in front], "default": default}
    if default is not None:
        level = max(default["error"], floor) * (1 + 1e-9)
        reaching = [r for r, e in zip(rows, errors) if e <= level]
        cheapest = min(reaching, key=lambda r: r["cost"])
        out["cheapest_same_error"] = cheapest
        out["cost_ratio"] = default["cost"] / cheapest["cost"]
        out["default_on_front"] = any(r is default for r in out["front"]) or out["cost_ratio"] <= 1.0 + 1e-9
    return out


# =========================================================================== stability
ONE_PARTICLE_CASES = {
    # (rotating, Omega): (changes, error name, end time)
    (False, 0.0): ({"contact.wall_friction": 0.1, "initial.angle": math.radians(40.0)}, "first minimum [deg]", 0.4),
    (False, 20.0): ({"contact.wall_friction": 0.9, "outcome.early_stop": False}, "orbit rate / (D/2)/R - 1", 1.0),
    (False, 60.0): ({"contact.wall_friction": 0.47}, "turning point [deg]", 0.3),
    (False, 200.0): ({"contact.wall_friction": 0.47}, "turning point [deg]", 0.3),
    (True, 0.0): ({"contact.wall_friction": 0.47, "initial.angle": math.radians(40.0)}, "rolling minimum [deg]", 0.4),
    (True, 20.0): ({"contact.wall_friction": 0.9}, "", 0.5),
    (True, 60.0): ({"contact.wall_friction": 0.47}, "", 0.3),
    (True, 200.0): ({"contact.wall_friction": 0.47}, "", 0.3),
}


def _first_minimum_ode(wall_friction: float, start: float) -> float:
    """First minimum [deg] of a particle sliding down from rest at ``start`` on a wall at rest."""
    t, phi, rate = analytic.full_sliding_trajectory(wall_friction, CENTRE_RADIUS, 0.5, phi0=start, max_step=1e-4)
    turn = np.nonzero((rate[:-1] < 0) & (rate[1:] >= 0))[0]
    return math.degrees(float(phi[turn[0] + 1] if turn.size else phi.min()))


def _known_error(rotating: bool, omega: float, result) -> float:
    """Error of a one-particle stress run on the known answer of its case (nan if none)."""
    out = result.outcome
    if not rotating and omega == 0.0:
        return abs(out["phi_min_deg"] - _first_minimum_ode(0.1, math.radians(40.0)))
    if not rotating and omega == 20.0:
        tr = result.trajectory
        late = tr.time >= 0.5
        if late.sum() < 10:
            return math.nan
        rate = np.polyfit(tr.time[late], tr.phi_unwrapped[late, 0], 1)[0]
        return abs(rate / omega / (WALL_RADIUS / CENTRE_RADIUS) - 1.0)
    if not rotating:
        return abs(out["first_turning_point_deg"] - analytic.turning_angle_deg(0.47))
    if omega == 0.0:  # rolling without slip conserves energy: back to -40 deg
        return abs(out["phi_min_deg"] + 40.0)
    return math.nan


def check_trajectory(scene: ResolvedScene, result) -> dict[str, Any]:
    """Finite state, centres inside the drum, largest overlap and speed against the physical bound."""
    tr = result.trajectory
    if tr is None or tr.position.size == 0:
        return {"finite": True, "inside": True, "overlap_r": math.nan, "speed_ratio": math.nan}
    finite = bool(np.isfinite(tr.position).all() and np.isfinite(tr.velocity).all() and np.isfinite(tr.spin).all())
    dist = np.hypot(tr.position[..., 0], tr.position[..., 1])
    speed = np.hypot(tr.velocity[..., 0], tr.velocity[..., 1])
    bound = abs(scene.omega) * scene.drum_radius + math.sqrt(2.0 * scene.gravity * scene.drum_diameter) + 0.1
    return {"finite": finite, "inside": bool(np.nanmax(dist) <= scene.drum_radius) if finite else False,
            "overlap_r": result.extra.get("max_overlap_m", math.nan) / scene.radius,
            "speed_ratio": float(np.nanmax(speed)) / bound if finite else math.nan}


def classify(scene: ResolvedScene, result) -> dict[str, Any]:
    out = result.outcome
    check = check_trajectory(scene, result)
    row = {"status": out["status"], "reason": out["failure_reason"], **check,
           "claims_success": bool(out["centrifugal"]) or bool(out["regime"]),
           "outcome_finite": all(math.isfinite(out[key]) for key in ("steps", "simulated_time_s", "wall_time_s"))}
    if out["status"] == "ok":
        row["klass"] = "ok" if check["finite"] and check["inside"] and row["outcome_finite"] else "SILENT-BAD"
    else:
        row["klass"] = "flagged" if not row["claims_success"] else "FLAGGED-BUT-CLAIMS"
    return row


def _dt_variants(quick: bool) -> list[tuple[str, Any]]:
    steps = (200, 10) if quick else (200, 50, 10, 3)
    return [(f"t_c/{s}", ("steps", s)) for s in steps] + [(f"{f:g}x limit", ("beyond", f)) for f in
                                                         ((1.2,) if quick else (1.2, 3.0))]


def _stress_scene(changes: dict[str, Any], variant, stiffness: float, restitution: float, shear_factor: float,
                  rotating: bool) -> tuple[ResolvedScene | None, str, ResolvedScene | None]:
    """(scene as the config check resolves it or None, refusal text, forced scene beyond the limit)."""
    shear = None if shear_factor == 1.0 else shear_factor * default_shear(stiffness, rotating, restitution)
    base = {**changes, "contact.stiffness": stiffness, "contact.restitution": restitution,
            "contact.tangential_damping": shear, "particles.rotating": rotating}
    kind, value = variant
    if kind == "steps":
        try:
            return build({**base, "time.steps_per_contact": float(value)}), "", None
        except SceneError as err:
            return None, str(err), None
    reference = build({**base, "time.steps_per_contact": 50.0})
    limit = min(reference.limits["dt_stability_normal"], reference.limits["dt_stability_tangential"])
    try:
        build({**base, "time.dt": value * limit})
        refusal = ""
    except SceneError as err:
        refusal = str(err)
    return None, refusal, force_dt(reference, value * limit)


def stress_one_particle(quick: bool) -> list[dict[str, Any]]:
    stiffnesses = (1e4, 1e7) if quick else (1e3, 1e4, 1e5, 1e6, 1e7)
    restitutions = (0.5,) if quick else (0.1, 0.5, 1.0)
    shears = (1.0,) if quick else (0.01, 1.0, 10.0)
    omegas = (20.0, 200.0) if quick else (0.0, 20.0, 60.0, 200.0)
    kinds = (False,) if quick else (False, True)
    rows = []
    for rotating in kinds:
        for omega in omegas:
            changes, error_name, end = ONE_PARTICLE_CASES[(rotating, omega)]
            changes = {**changes, "drum.omega": omega, "time.end": end}
            for stiffness in stiffnesses:
                for restitution in restitutions:
                    for shear in shears:
                        for label, variant in _dt_variants(quick):
                            rows.extend(_stress_run(changes, variant, label, stiffness, restitution, shear, rotating,
                                                    omega, 1, error_name))
    return rows


def _stress_run(changes, variant, label, stiffness, restitution, shear, rotating, omega, count, error_name,
                start=None) -> list[dict[str, Any]]:
    common = {"count": count, "rotating": rotating, "omega": omega, "stiffness": stiffness,
              "restitution": restitution, "shear_factor": shear, "dt_label": label, "error_name": error_name}
    try:
        scene, refusal, forced = _stress_scene(changes, variant, stiffness, restitution, shear, rotating)
    except (SceneError, ValueError) as err:  # the base scene itself is refused
        return [{**common, "klass": "refused", "reason": str(err).split(";")[0], "forced": False}]
    rows = []
    if scene is None:
        rows.append({**common, "klass": "refused", "reason": refusal, "forced": False})
        if forced is None:
            return rows
        if not refusal:  # the config would have accepted this dt: record that
            rows[-1] = {**common, "klass": "ACCEPTED-BEYOND", "reason": "config check accepted it", "forced": False}
        scene, is_forced = forced, True
    else:
        is_forced = False
    if start is None:
        result = engine.run_scene(scene, check_limits=not is_forced)
    else:
        result = engine.simulate(scene, *start, check_limits=not is_forced)
    row = {**common, **classify(scene, result), "forced": is_forced, "dt": scene.dt,
           "dt_over_limit": scene.dt / min(scene.limits["dt_stability_normal"], scene.limits["dt_stability_tangential"]),
           "max_overlap_impact_r": _impact_overlap(scene) / scene.radius}
    if count == 1 and row["status"] == "ok":
        row["error"] = _known_error(rotating, omega, result)
        if error_name and not math.isfinite(row["error"]):
            row["error"] = math.inf  # the known answer is not there at all (e.g. no turning point)
    else:
        row["error"] = math.nan
        row["mean_phi"] = result.trajectory.mean_phi if (result.trajectory is not None and row["status"] == "ok") \
            else None
    rows.append(row)
    return rows


def _impact_overlap(scene: ResolvedScene) -> float:
    """Overlap of a head-on pair impact at the largest physical speed, v sqrt(m_eff / k_n) [m]."""
    speed = abs(scene.omega) * scene.drum_radius + math.sqrt(2.0 * scene.gravity * scene.drum_diameter)
    m_eff = scene.mass if scene.count == 1 else 0.5 * scene.mass
    return speed * math.sqrt(m_eff / scene.stiffness)


def stress_pile(quick: bool, count: int = 28) -> list[dict[str, Any]]:
    """28 rotating particles packed and settled (once per material at t_c/50), then stressed."""
    stiffnesses = (1e4,) if quick else (1e3, 1e5, 1e7)
    restitutions = (0.5,) if quick else (0.1, 1.0)
    shears = (1.0,) if quick else (0.01, 1.0, 10.0)
    omegas = (20.0,) if quick else (20.0, 200.0)
    rows = []
    for stiffness in stiffnesses:
        for restitution in restitutions:
            for shear in shears:
                shear_value = None if shear == 1.0 else shear * default_shear(stiffness, True, restitution)
                material = {"particles.count": count, "particles.rotating": True, "contact.friction": 0.25,
                            "contact.wall_friction": 0.5, "contact.stiffness": stiffness,
                            "contact.restitution": restitution, "contact.tangential_damping": shear_value}
                settled = engine.start_state(build({**material, "time.steps_per_contact": 50.0}))
                for omega in omegas:
                    changes = {"particles.count": count, "contact.friction": 0.25, "contact.wall_friction": 0.5,
                               "drum.omega": omega, "time.end": 0.1}
                    group = []
                    for label, variant in _dt_variants(quick):
                        group.extend(_stress_run(changes, variant, label, stiffness, restitution, shear, True, omega,
                                                 count, "mean <phi> vs t_c/200 [deg]", start=settled))
                    finest = next((r["mean_phi"] for r in group if r.get("dt_label") == "t_c/200"
                                   and r.get("mean_phi") is not None), None)
                    for row in group:
                        series = row.pop("mean_phi", None)
                        if finest is not None and series is not None and row.get("status") == "ok":
                            row["error"] = float(np.degrees(abs(series.mean() - finest.mean())))
                    rows.extend(group)
    return rows


@dataclasses.dataclass
class LimitCase:
    name: str
    changes: dict[str, Any]
    shear_factor: float = 1.0
    end: float = 0.5
    known: tuple[bool, float] | None = None  # (rotating, Omega) of a ONE_PARTICLE_CASES known answer


def limit_cases(quick: bool) -> list[LimitCase]:
    """Scenes whose stability limit is measured; gamma_s x0.01 makes the normal limit govern."""
    one = {"particles.count": 1}
    pile = {"particles.count": 28, "particles.rotating": True, "contact.friction": 0.25, "contact.wall_friction": 0.5,
            "drum.omega": 20.0}
    cases = [LimitCase("1 particle at rest, e_n 0.9, gamma_s x0.01", {**one, "drum.omega": 0.0}, 0.01),
             LimitCase("1 particle sliding (Omega 60, mu_w 0.47), gamma_s x0.01", {**one, "drum.omega": 60.0}, 0.01,
                       0.5, (False, 60.0)),
             LimitCase("28 packed, gamma_s x0.01, e_n 0.9", pile, 0.01, 0.2)]
    if quick:
        return cases
    cases[1:1] = [LimitCase(f"1 particle at rest, e_n {e:g}, gamma_s x0.01",
                            {**one, "drum.omega": 0.0, "contact.restitution": e}, 0.01) for e in (0.1, 0.5, 1.0)]
    cases[4:4] = [LimitCase("1 particle at rest, k_n 1e6, gamma_s x0.01",
                            {**one, "drum.omega": 0.0, "contact.stiffness": 1e6}, 0.01)]
    cases += [
        LimitCase("1 particle sliding (Omega 60, mu_w 0.47), default gamma_s", {**one, "drum.omega": 60.0}, 1.0, 0.5,
                  (False, 60.0)),
        LimitCase("1 particle sticking (Omega 20, mu_w 0.9), gamma_s x10",
                  {**one, "drum.omega": 20.0, "contact.wall_friction": 0.9, "outcome.early_stop": False}, 10.0, 1.0,
                  (False, 20.0)),
        LimitCase("1 rotating particle rolling (Omega 0, from 40 deg), gamma_s x10",
                  {**one, "drum.omega": 0.0, "initial.angle": math.radians(40.0), "particles.rotating": True}, 10.0,
                  0.4, (True, 0.0)),
        LimitCase("28 packed, gamma_s x0.01, e_n 0.1", {**pile, "contact.restitution": 0.1}, 0.01, 0.2),
        LimitCase("28 packed, gamma_s x0.01, k_n 1e6", {**pile, "contact.stiffness": 1e6}, 0.01, 0.2),
        LimitCase("28 packed, default gamma_s", pile, 1.0, 0.2),
    ]
    return cases


def measured_limit(case: LimitCase, quick: bool) -> dict[str, Any]:
    """Scan dt / predicted limit on a geometric grid, then bisect the first failure (1 %)."""
    rotating = bool(case.changes.get("particles.rotating", False))
    stiffness = case.changes.get("contact.stiffness", DEFAULT_STIFFNESS)
    restitution = case.changes.get("contact.restitution", 0.9)
    shear = None if case.shear_factor == 1.0 else case.shear_factor * default_shear(stiffness, rotating, restitution)
    scene = build({**case.changes, "contact.tangential_damping": shear, "time.end": case.end,
                   "time.steps_per_contact": 50.0})
    start = engine.start_state(scene)
    predicted = min(scene.limits["dt_stability_normal"], scene.limits["dt_stability_tangential"])
    governing = "normal" if scene.limits["dt_stability_normal"] <= scene.limits["dt_stability_tangential"] \
        else "tangential"

    def fails(factor: float) -> tuple[bool, dict]:
        forced = force_dt(scene, factor * predicted)
        result = engine.simulate(forced, *start, check_limits=False)
        check = classify(forced, result)
        if case.known is not None and result.outcome["status"] == "ok":
            check["error"] = _known_error(*case.known, result)
            if not math.isfinite(check["error"]):
                check["error"] = math.inf
        return result.outcome["status"] != "ok", check

    factors = np.geomspace(0.5, 4.0, 10 if quick else 19)
    outcomes = [(f, *fails(f)) for f in factors]
    first = next((i for i, (_, failed, _) in enumerate(outcomes) if failed), None)
    row: dict[str, Any] = {"case": case.name, "governing": governing, "predicted_dt": predicted,
                           "predicted_steps_per_contact": scene.limits["contact_time_min"] / predicted,
                           "normal_dt": scene.limits["dt_stability_normal"],
                           "tangential_dt": scene.limits["dt_stability_tangential"], "run_s": case.end,
                           "silent_bad": sum(c["klass"] not in ("ok", "flagged") for _, _, c in outcomes)}
    beyond = [c for f, failed, c in outcomes if f > 1.0 and not failed]
    errors = [c["error"] for c in beyond if "error" in c]
    row["worst_error_beyond"] = max(errors) if errors else math.nan
    within = [c["error"] for f, failed, c in outcomes if f <= 1.0 and not failed and "error" in c]
    row["worst_error_within"] = max(within) if within else math.nan
    row["probes_beyond"] = sum(1 for f, _, _ in outcomes if f > 1.0)
    if first is None:
        row.update(measured_ratio=math.inf, always_fails_above=math.inf, ok_beyond=len(beyond))
        return row
    low = factors[first - 1] if first > 0 else 0.0
    high = factors[first]
    for _ in range(3 if quick else 6):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if fails(mid)[0] else (mid, high)
    always = next((f for i, (f, _, _) in enumerate(outcomes) if all(o[1] for o in outcomes[i:])), math.inf)
    row.update(measured_ratio=high, always_fails_above=always, ok_beyond=len(beyond))
    return row


# --------------------------------------------------------------------------- chatter
#: Pile of the chatter measurement: rotating spheres, mu = mu_w = 0.5, settled, then run
#: ``CHATTER_RUN`` s sampled at every step.  Resting (Omega 0) is the hardest case: every
#: contact sticks, so every contact's viscous shear acts (measured 0.8 % flips at the default
#: gamma_s, 50 % at 0.88x the one-contact limit); Omega 20 shears the pile (1 % and 16 %).
CHATTER_PILE = {"particles.count": 36, "particles.rotating": True, "contact.friction": 0.5,
                "contact.wall_friction": 0.5, "outcome.early_stop": False}
CHATTER_RUN = 0.05  # [s]; ~3000 steps


def sign_flip_fraction(series: np.ndarray) -> float:
    """Fraction of steps at which the per-step increment of ``series`` (steps, particles) flips sign.

    Counted over the (step, particle) pairs whose two consecutive increments are both nonzero
    (a particle without contact has a zero spin increment); nan if there are none.  A smooth
    motion flips at its extrema only; a contact beyond its stability limit whose shear force is
    held by the Coulomb cap flips every step (chatter).
    """
    increment = np.diff(np.asarray(series, dtype=np.float64), axis=0)
    before, after = increment[:-1], increment[1:]
    counted = (before != 0.0) & (after != 0.0)
    total = int(counted.sum())
    return float(((before * after) < 0.0).sum() / total) if total else math.nan


def sampled_every_step(scene: ResolvedScene) -> ResolvedScene:
    """The same run sampled after every step (the step sequence, and so the physics, is unchanged)."""
    return dataclasses.replace(scene, steps_per_sample=1, sample_interval=scene.dt)


def force_shear(scene: ResolvedScene, gamma_s: float) -> ResolvedScene:
    """The same scene with a gamma_s the config check may refuse (bypasses ``resolve``; limits kept)."""
    return dataclasses.replace(scene, tangential_damping=gamma_s)


def tangential_velocity(position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """v.e_phi about the drum centre [m/s] for arrays (..., 2)."""
    radius = np.hypot(position[..., 0], position[..., 1])
    return (position[..., 0] * velocity[..., 1] - position[..., 1] * velocity[..., 0]) / radius


def chatter(scene: ResolvedScene, start) -> dict[str, Any]:
    """Run ``scene`` from ``start`` sampled every step (no limit check); sign-flip fractions of the
    spin increment and of the tangential velocity increment, and the run status."""
    result = engine.simulate(sampled_every_step(scene), *start, check_limits=False)
    tr = result.trajectory
    return {"spin_flips": sign_flip_fraction(tr.spin),
            "tangential_flips": sign_flip_fraction(tangential_velocity(tr.position, tr.velocity)),
            "status": result.outcome["status"], "steps": int(result.outcome["steps"])}


def contact_network_rates(scene: ResolvedScene, pos: np.ndarray, tolerance: float = 0.0) -> dict[str, float]:
    """Largest eigenvalues of M^-1 K (normal) and M^-1 C (shear) of the contacts of ``pos`` (numpy).

    K = k_n sum_c b_c b_c^T over every contact, C = gamma_s sum_c t_c t_c^T over the contacts with
    friction > 0 (a pair's relative surface velocity (v_i - v_j).t + (w_i + w_j) r, a wall contact's
    v_i.t + w_i r; spin only if rotating); M = diag(m, m, I / r^2) per particle.  Returned as
    multiples of k_n/m and gamma_s/m, with the number of contacts of the most-contacted particle.
    """
    n = len(pos)
    dof = 3 if scene.rotating else 2
    stiff = np.zeros((n * dof, n * dof))
    shear = np.zeros_like(stiff)
    contacts = np.zeros(n, dtype=int)
    r = scene.radius

    def add(matrix, i, direction, j=None, spin=True):
        """Add b b^T for the relative velocity direction.(v_i - v_j) (+ w_i r + w_j r if spin)."""
        b = np.zeros(n * dof)
        for index, sign in ((i, 1.0), (j, -1.0)):
            if index is None:
                continue
            b[dof * index:dof * index + 2] += sign * direction
            if spin and dof == 3:
                b[dof * index + 2] += 1.0
        matrix += np.outer(b, b)

    for i in range(n):
        dist = math.hypot(*pos[i])
        if dist + r > scene.drum_radius - tolerance:
            normal = pos[i] / dist
            contacts[i] += 1
            add(stiff, i, normal, spin=False)
            if scene.wall_friction > 0.0:
                add(shear, i, np.array([-normal[1], normal[0]]))
        for j in range(i + 1, n):
            delta = pos[j] - pos[i]
            dist = math.hypot(*delta)
            if dist >= 2.0 * r + tolerance:
                continue
            normal = delta / dist
            contacts[i] += 1
            contacts[j] += 1
            add(stiff, i, normal, j, spin=False)
            if scene.friction > 0.0:
                add(shear, i, np.array([-normal[1], normal[0]]), j)
    masses = np.tile([1.0, 1.0, scene.inertia / (scene.mass * r**2)][:dof], n)  # in units of m
    weight = 1.0 / np.sqrt(masses)

    def top(matrix):
        return float(np.linalg.eigvalsh(matrix * weight[:, None] * weight[None, :]).max()) if n else 0.0

    return {"normal_k_over_m": top(stiff), "shear_gamma_over_m": top(shear),
            "most_contacts": int(contacts.max()) if n else 0}


def chatter_cases(quick: bool) -> list[dict[str, Any]]:
    """The chatter table: the pile at rest (and sheared by Omega 20) at several gamma_s."""
    omegas = (0.0,) if quick else (0.0, 20.0)
    rows = []
    for omega in omegas:
        scene = build({**CHATTER_PILE, "drum.omega": omega, "time.end": CHATTER_RUN})
        start = engine.start_state(scene)
        network = contact_network_rates(scene, start[0])
        default = scene.tangential_damping
        # the limits scale as 1 / gamma_s (pure viscous: dt < 2 / rate): gamma_s that puts dt at a limit
        # against the dt the config check tests (t_c / steps_per_contact; the run's dt is rounded down
        # to whole samples), just inside, so that "new limit" is accepted
        checked_dt = scene.limits["contact_time_min"] / DEFAULT_STEPS_PER_CONTACT
        new_limit = default * scene.limits["dt_stability_tangential"] / checked_dt * (1.0 - 1e-9)
        old_limit = 2.0 * scene.tangential_mass_pair / scene.dt  # one contact: gamma_s dt / m_t,pair = 2
        probes = [("default", default), ("new limit", new_limit), ("1.2x new limit", 1.2 * new_limit),
                  ("0.88x old limit", 0.88 * old_limit), ("1.2x old limit", 1.2 * old_limit)]
        if not quick:
            probes.insert(3, ("ring-count limit", default * stability_limit_for_rate(
                scene.tangential_damping * ring_rate(scene)) / checked_dt))
        for label, gamma in probes:
            refused = ""
            try:
                build({**CHATTER_PILE, "drum.omega": omega, "time.end": CHATTER_RUN,
                       "contact.tangential_damping": gamma})
            except SceneError as err:
                refused = str(err).split(":")[0]
            measured = chatter(force_shear(scene, gamma), start)
            rows.append({"omega": omega, "probe": label, "gamma_s": gamma, "gamma_over_default": gamma / default,
                         "gamma_dt_over_m": gamma * scene.dt / scene.mass,
                         "network_rate_dt": network["shear_gamma_over_m"] * gamma * scene.dt / scene.mass,
                         "refused_by": refused, **measured, "network": network,
                         "assumed_rate": scene.limits["tangential_mode_rate"] * scene.mass / default,
                         "ring_rate": ring_rate(scene) * scene.mass})
    return rows


def ring_rate(scene: ResolvedScene) -> float:
    """Fastest shear rate / gamma_s of a ring particle (the wall + 2 neighbours) [1/kg]: what a ring count assumes."""
    from .scene import ring_sine, ring_spin_rate

    sine = ring_sine(scene.drum_radius, scene.radius)
    if scene.rotating:
        return ring_spin_rate(scene.mass, scene.inertia / scene.radius**2, sine)
    return 4.0 * (1.0 - sine**2) / scene.mass


def stability_limit_for_rate(rate: float) -> float:
    """Largest dt for a pure viscous mode of damping rate ``rate`` [1/s] (= 2 / rate)."""
    from .scene import stability_limit

    return stability_limit(0.0, rate, 1.0 / rate)


def stability(quick: bool) -> dict[str, Any]:
    began = time.perf_counter()
    log("stability: one-particle grid")
    one = stress_one_particle(quick)
    log("stability: 28 packed particles")
    pile = stress_pile(quick)
    log("stability: measured limits")
    limits = [measured_limit(case, quick) for case in limit_cases(quick)]
    log("stability: chatter of a packed pile")
    chatter_rows = chatter_cases(quick)
    return {"one": one, "pile": pile, "limits": limits, "chatter": chatter_rows,
            "seconds": time.perf_counter() - began}


# =========================================================================== performance
def _kernel_state(scene: ResolvedScene, settle_run: float = 0.2):
    """A dynamic state: the start state advanced ``settle_run`` s with the drum turning."""
    warm = dataclasses.replace(scene, n_steps=math.ceil(settle_run / scene.dt), end_time=settle_run,
                               early_stop=False)
    result = engine.run_scene(warm)
    if result.outcome["status"] != "ok" or result.trajectory is None:
        raise RuntimeError(result.outcome["failure_reason"] or "the start run failed")
    tr = result.trajectory
    return (np.ascontiguousarray(tr.position[-1]), np.ascontiguousarray(tr.velocity[-1]),
            np.ascontiguousarray(tr.spin[-1]))


def kernel_ns_per_step(scene: ResolvedScene, state, path: str, rotating: bool, steps: int,
                       repeats: int) -> dict[str, float]:
    """ns per step of ``advance_one`` (path 'one') or ``advance_many`` ('many'); first call separately."""
    params, _ = engine.kernel_parameters(scene)
    if not rotating:
        params[k.P_INV_INERTIA] = 0.0
    times = []
    for _ in range(repeats + 1):
        pos, vel, spin = (a.copy() for a in state)
        force, torque, wall_normal, contacts, pairs, n_pairs, reference = k.contact_workspace(pos, scene.radius)
        k.many_forces(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, False,
                      scene.omega * scene.drum_radius, scene.gravity * scene.mass)
        began = time.perf_counter()
        if path == "one":
            k.advance_one(pos, vel, spin, force, torque, wall_normal, contacts, params, rotating, False, 0, steps)
        else:
            k.advance_many(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, params,
                           rotating, False, 0, steps)
        times.append(time.perf_counter() - began)
    return {"first_call_s": times[0], "ns_per_step": 1e9 * min(times[1:]) / steps,
            "ns_per_step_median": 1e9 * float(np.median(times[1:])) / steps}


def end_to_end_ns(scene: ResolvedScene, repeats: int) -> float:
    """ns per step of the full time loop (``kernels.integrate``, sampling and observing included)."""
    pos, vel, spin = engine.start_state(scene)
    best = math.inf
    for _ in range(repeats):
        out = engine.simulate(scene, pos, vel, spin, keep_trajectory=False).outcome
        best = min(best, out["wall_time_s"] / max(out["steps"], 1))
    return 1e9 * best


def paths_table(quick: bool, repeats: int) -> list[dict[str, Any]]:
    one_steps, many_steps = (50_000, 5_000) if quick else (400_000, 40_000)
    rows = []
    one = build({"drum.omega": 20.0, "contact.wall_friction": 0.47, "time.end": 2.0})
    one_rot = build({"drum.omega": 20.0, "contact.wall_friction": 0.47, "particles.rotating": True, "time.end": 2.0})
    state = _kernel_state(one)
    state_rot = _kernel_state(one_rot)
    for label, scene, st, path, rotating in (
            ("1 non-rotating, scalar path (advance_one)", one, state, "one", False),
            ("1 rotating, scalar path (advance_one)", one_rot, state_rot, "one", True),
            ("1 non-rotating, general path (advance_many, N = 1)", one, state, "many", False),
            ("1 rotating, general path (advance_many, N = 1)", one_rot, state_rot, "many", True)):
        rows.append({"path": label, "count": 1, **kernel_ns_per_step(scene, st, path, rotating, one_steps, repeats)})
    # no contact at all: what is left is the fixed cost of a step of each path
    free = build({"drum.omega": 20.0, "gravity": 0.0, "time.end": 2.0})
    free_state = (np.zeros((1, 2)), np.zeros((1, 2)), np.zeros(1))
    for label, path in (("1 in free flight (no contact), scalar path", "one"),
                        ("1 in free flight (no contact), general path", "many")):
        rows.append({"path": label, "count": 1, **kernel_ns_per_step(free, free_state, path, False, one_steps, repeats)})
    twenty = build({**MANY_CHANGES, "drum.omega": 30.0, "time.end": 1.0})
    twenty_state = _kernel_state(twenty)
    for label, rotating in (("20 rotating, neighbour list (advance_many)", True),
                            ("20 non-rotating, neighbour list (advance_many)", False)):
        rows.append({"path": label, "count": 20,
                     **kernel_ns_per_step(twenty, twenty_state, "many", rotating, many_steps, repeats)})
    # the full loop at the default dt: what a run costs per step, sampling included
    rows.append({"path": "1 non-rotating, full run (integrate, default dt)", "count": 1,
                 "ns_per_step": end_to_end_ns(one, repeats)})
    rows.append({"path": "20 rotating, full run (integrate, default dt)", "count": 20,
                 "ns_per_step": end_to_end_ns(twenty, max(2, repeats // 2))})
    return rows


def cost_against_count(quick: bool, repeats: int) -> list[dict[str, Any]]:
    counts = (1, 5, 20, 28) if quick else (1, 2, 5, 10, 20, 28, 36, 40, 45, 50, 60)
    rows = []
    for count in counts:
        try:
            scene = build({**MANY_CHANGES, "particles.count": count, "drum.omega": 30.0, "time.end": 0.5})
        except SceneError as err:
            rows.append({"count": count, "error": str(err)})
            continue
        try:
            state = _kernel_state(scene)
        except RuntimeError as err:
            rows.append({"count": count, "error": str(err)})
            continue
        if not np.isfinite(state[0]).all():
            rows.append({"count": count, "error": "start state failed"})
            continue
        steps = max(2_000, int((40_000 if not quick else 4_000) * 20 / max(count, 1)))
        row = {"count": count, **kernel_ns_per_step(scene, state, "many", True, steps, 2 * repeats)}
        if count == 1:
            row["scalar_ns_per_step"] = kernel_ns_per_step(scene, state, "one", True, steps * 5, repeats)["ns_per_step"]
        row["ns_per_particle_step"] = row["ns_per_step"] / count
        rows.append(row)
    return rows


EARLY_STOP_CASES = [
    ("I: mu_w 0.47, Omega 20 (periodic)", {"contact.wall_friction": 0.47, "drum.omega": 20.0}),
    ("I: mu_w 0.3, Omega 60 (periodic)", {"contact.wall_friction": 0.3, "drum.omega": 60.0}),
    ("I: mu_w 0.6, Omega 40", {"contact.wall_friction": 0.6, "drum.omega": 40.0}),
    ("III: mu_w 0.9, Omega 20", {"contact.wall_friction": 0.9, "drum.omega": 20.0}),
    ("III: mu_w 0.8, Omega 40", {"contact.wall_friction": 0.8, "drum.omega": 40.0}),
    ("20 rotating, Omega 50 (centrifugal)", {**MANY_CHANGES, "drum.omega": 50.0}),
]


def early_stop_savings(quick: bool, repeats: int) -> list[dict[str, Any]]:
    cases = EARLY_STOP_CASES[:2] + EARLY_STOP_CASES[3:4] if quick else EARLY_STOP_CASES
    rows = []
    for name, changes in cases:
        row: dict[str, Any] = {"case": name}
        for early in (True, False):
            scene = build({**changes, "time.end": 10.0, "outcome.early_stop": early})
            pos, vel, spin = engine.start_state(scene)
            best, out = math.inf, None
            for _ in range(repeats if scene.count == 1 else 1):
                out = engine.simulate(scene, pos, vel, spin, keep_trajectory=False).outcome
                best = min(best, out["wall_time_s"])
            key = "on" if early else "off"
            row[f"sim_{key}"] = out["simulated_time_s"]
            row[f"wall_{key}"] = best
            row[f"stop_{key}"] = out["stop_reason"]
            row[f"regime_{key}"] = out["regime"]
            row[f"centrifugal_{key}"] = out["centrifugal"]
        rows.append(row)
    return rows


def mini_sweep_savings(quick: bool) -> dict[str, Any]:
    """A small critical-omega search (coarse scan + bisection to 0.25 rad/s) with early stops on/off."""
    frictions = (0.9,) if quick else (0.5, 0.7, 0.9)
    coarse = np.linspace(5.0, 80.0, 8 if quick else 16)
    totals: dict[str, Any] = {}
    for early in (True, False):
        wall = simulated = steps = 0.0
        runs = 0
        found = []

        def centrifugal(omega, mu):
            nonlocal wall, simulated, steps, runs
            out = engine.run_scene(build({"drum.omega": float(omega), "contact.wall_friction": mu, "time.end": 10.0,
                                          "outcome.early_stop": early}), keep_trajectory=False).outcome
            wall += out["wall_time_s"]
            simulated += out["simulated_time_s"]
            steps += out["steps"]
            runs += 1
            return out["centrifugal"]

        for mu in frictions:
            flags = [centrifugal(om, mu) for om in coarse]
            if not any(flags):
                found.append((mu, None))
                continue
            i = flags.index(True)
            if i == 0:
                found.append((mu, float(coarse[0])))
                continue
            low, high = coarse[i - 1], coarse[i]
            while high - low > 0.25:
                mid = 0.5 * (low + high)
                low, high = (low, mid) if centrifugal(mid, mu) else (mid, high)
            found.append((mu, 0.5 * (low + high)))
        key = "on" if early else "off"
        totals[key] = {"runs": runs, "wall_s": wall, "simulated_s": simulated, "steps": steps, "omega_c": found}
    return totals


_COMPILE_SNIPPET = r"""
import json, time
t0 = time.perf_counter()
import drumsweep.engine as engine
t1 = time.perf_counter()
first = engine.warm_up()
second = engine.warm_up()
from drumsweep.config import Scene, scene_with
from drumsweep.scene import resolve
scene = resolve(scene_with(Scene(), {"drum.omega": 20.0, "contact.wall_friction": 0.9, "time.end": 2.0}))
t2 = time.perf_counter(); engine.run_scene(scene, keep_trajectory=False); t3 = time.perf_counter()
engine.run_scene(scene, keep_trajectory=False); t4 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "warm_up_first_s": first, "warm_up_again_s": second,
                  "one_scene_first_s": t3 - t2, "one_scene_again_s": t4 - t3}))
"""


def _subprocess_json(code: str, env: dict[str, str]) -> dict[str, Any]:
    began = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"exit {done.returncode}"}
    data = json.loads(done.stdout.strip().splitlines()[-1])
    data["process_s"] = time.perf_counter() - began
    return data


def compile_times(cold: bool = True, repeats: int = 2) -> dict[str, Any]:
    """numba compile cold (fresh NUMBA_CACHE_DIR) and cached (same dir again), in subprocesses."""
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="drumsweep-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        if cold:
            out["cold"] = _subprocess_json(_COMPILE_SNIPPET, env)
        else:  # fill the fresh cache without reporting it
            _subprocess_json(_COMPILE_SNIPPET, env)
        cached = [_subprocess_json(_COMPILE_SNIPPET, env) for _ in range(max(1, repeats))]
        cached = [c for c in cached if "error" not in c] or cached
        out["cached"] = min(cached, key=lambda c: c.get("process_s", math.inf))
    return out


def _cli_command() -> list[str]:
    exe = shutil.which("drumsweep")
    return [exe] if exe else [sys.executable, "-m", "drumsweep.cli"]


def cli_first_run(repeats: int = 3) -> dict[str, Any]:
    """Wall time of ``drumsweep check`` and of a one-scene ``drumsweep run`` (warm cache), min of repeats."""
    out: dict[str, Any] = {"command": " ".join(Path(c).name for c in _cli_command())}
    with tempfile.TemporaryDirectory(prefix="drumsweep-bench-") as tmp:
        config = Path(tmp) / "one.yaml"
        config.write_text("name: bench-one-scene\nscene:\n  drum: {omega: 20.0}\n  contact: {wall_friction: 0.9}\n"
                          "  time: {end: 2.0}\noutput: {trajectory: false}\n")
        smoke = Path("configs/smoke.yaml")
        check_target = smoke if smoke.is_file() else config
        out["check_config"] = str(check_target)
        for name, args in (("check_s", ["check", str(check_target)]),
                           ("run_one_scene_s", ["run", str(config), "-j", "1", "--no-progress"])):
            best, error = math.inf, ""
            for i in range(repeats):
                extra = ["-o", str(Path(tmp) / f"out{name}{i}")] if args[0] == "run" else []
                began = time.perf_counter()
                done = subprocess.run(_cli_command() + args + extra, capture_output=True, text=True, timeout=300)
                elapsed = time.perf_counter() - began
                if done.returncode == 0:
                    best = min(best, elapsed)
                else:
                    error = (done.stderr.strip().splitlines() or [f"exit {done.returncode}"])[-1]
            out[name] = best
            if error and not math.isfinite(best):
                out[name + "_error"] = error
    return out


def performance(quick: bool, repeats: int) -> dict[str, Any]:
    began = time.perf_counter()
    engine.warm_up()
    load_before = load_average()
    log("performance: kernel paths")
    paths = paths_table(quick, repeats)
    log("performance: cost against N")
    counts = cost_against_count(quick, repeats)
    log("performance: early stops")
    early = early_stop_savings(quick, repeats)
    sweep = mini_sweep_savings(quick)
    log("performance: compile times and the first CLI run (subprocesses)")
    compiled = compile_times(cold=not quick, repeats=1 if quick else 2)
    cli = cli_first_run(1 if quick else 3)
    return {"paths": paths, "counts": counts, "early_stop": early, "mini_sweep": sweep, "compile": compiled,
            "cli": cli, "load_before": load_before, "load_after": load_average(),
            "seconds": time.perf_counter() - began}


# =========================================================================== figures
def _front_line(ax, rows, floor=0.0):
    summary = summarize(rows, floor)
    front = summary["front"]
    if front:
        ax.step([r["cost"] for r in front], [max(r["error"], floor) for r in front], where="post", color="k",
                lw=1.2, label="Pareto front")
    return summary


def plot_work_precision(results: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    many_rows = [r for r in results["many"]["rows"] if not r["reference"]]
    panels = [
        ("(a) first turning point, max over mu_w 0.47/0.55", results["turning"], "|error| [deg]", 1e-6,
         TARGET_TURNING_DEG),
        ("(b) small-oscillation frequency, mu_w 0.47", results["frequency"], "|relative error|", 1e-6,
         TARGET_FREQUENCY_REL),
        ("(c) Omega_c at mu_w 0.9", [r for r in results["critical"] if "error" in r], "|error| [rad/s]",
         0.005, TARGET_OMEGA_C),
        ("(d) 20 rotating, <phi> at Omega 5 rad/s", many_rows, "|<phi> - reference| [deg]", 1e-3, None),
        ("(e) wall restitution, e_n 0.9 (rms over 12 impacts)", results["restitution"], "|relative error|",
         1e-5, 0.01),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(17, 10), constrained_layout=True)
    norm = LogNorm(1e3, 1e7)
    for ax, (title, rows, ylabel, floor, target) in zip(axes.flat, panels):
        rows = [r for r in rows if math.isfinite(r.get("error", math.nan))]
        if not rows:
            ax.set_visible(False)
            continue
        costs = np.array([r["cost"] for r in rows])
        errors = np.array([max(r["error"], floor) for r in rows])
        steps = np.array([r["steps_per_contact"] for r in rows])
        sizes = 12 + 14 * np.log2(steps / steps.min() + 1)
        shear = np.array([r.get("shear_factor", 1.0) for r in rows])
        markers = {0.3: "v", 1.0: "o", 3.0: "^", 10.0: "s"}
        for factor in sorted(set(shear)):
            sel = shear == factor
            sc = ax.scatter(costs[sel], errors[sel], c=[r["stiffness"] for r, s in zip(rows, sel) if s], s=sizes[sel],
                            cmap="viridis", norm=norm, marker=markers.get(factor, "o"), alpha=0.8,
                            label=f"gamma_s x{factor:g}" if len(set(shear)) > 1 else None, edgecolors="none")
        summary = _front_line(ax, rows, floor)
        if summary.get("default"):
            d = summary["default"]
            ax.scatter([d["cost"]], [max(d["error"], floor)], marker="*", s=320, facecolor="none",
                       edgecolor="red", lw=1.8, label="defaults (t_c/50, k_n 1e4)", zorder=5)
            c = summary["cheapest_same_error"]
            ax.scatter([c["cost"]], [max(c["error"], floor)], marker="o", s=260, facecolor="none",
                       edgecolor="orange", lw=1.8, label="cheapest at the default's error", zorder=5)
        if target:
            ax.axhline(target, color="red", ls=":", lw=1, label="target")
        if title.startswith("(d)") and math.isfinite(results["many"]["floor_deg"]):
            ax.axhline(results["many"]["floor_deg"], color="grey", ls="--", lw=1, label="seed scatter floor")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("wall time per simulated second [s/s]")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.2)
        ax.legend(fontsize=6.5, loc="best", framealpha=0.6)
    ax = axes.flat[-1]
    sens = results["omega_c_sensitivity"]
    ax.barh([r["case"] for r in sens], [r["omega_c"] for r in sens],
            xerr=[0.5 * (r["high"] - r["low"]) for r in sens], color="tab:blue", alpha=0.7)
    ref = results["critical_reference"]["omega_c"]
    ax.axvline(ref, color="k", lw=1, label=f"converged DEM {ref:.3f}")
    ax.axvline(results["rigid_omega_c"], color="green", ls="--", lw=1,
               label=f"rigid stick-slip ODE {results['rigid_omega_c']:.3f}")
    ax.axvspan(15.2, 15.9, color="orange", alpha=0.15, label="paper 15.2-15.9")
    lo = min(r["omega_c"] for r in sens) - 0.1
    hi = max(r["omega_c"] for r in sens) + 0.1
    ax.set_xlim(lo, hi)
    ax.set_xlabel("Omega_c at mu_w 0.9 [rad/s]")
    ax.set_title("Omega_c sensitivity (one knob at a time)", fontsize=10)
    ax.tick_params(axis="y", labelsize=7)
    ax.legend(fontsize=7, loc="lower right")
    fig.colorbar(sc, ax=axes, shrink=0.6, label="k_n [N/m] (marker size ~ log steps per contact)")
    fig.suptitle("Error against wall time per simulated second (every point a real run; min of repeats)")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_stability(results: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(14, 5.5), gridspec_kw={"width_ratios": [1.2, 1]})
    limits = results["limits"]
    names = [r["case"] for r in limits]
    ratios = [min(r["measured_ratio"], 5.0) for r in limits]
    always = [min(r.get("always_fails_above", math.inf), 5.0) for r in limits]
    y = np.arange(len(limits))
    ax1.barh(y, ratios, color=["tab:blue" if r["governing"] == "normal" else "tab:purple" for r in limits],
             alpha=0.8, label="first failure (measured) / predicted")
    ax1.scatter(always, y, marker="|", s=200, color="k", label="every probe above fails")
    ax1.axvline(1.0, color="red", ls="--", label="predicted limit (config check)")
    ax1.set_yticks(y)
    ax1.set_yticklabels(names, fontsize=8)
    for i, r in enumerate(limits):
        if r["measured_ratio"] == math.inf:
            ax1.text(2.5, i, "no failure up to 4x", va="center", ha="center", fontsize=8, color="white")
    ax1.set_xlabel("dt / predicted stability limit (capped at 5)")
    ax1.set_title("Measured against predicted stability limit (blue: normal, purple: tangential governs)",
                  fontsize=9)
    ax1.legend(fontsize=8)
    rows = [r for r in results["one"] + results["pile"] if "dt_over_limit" in r]
    colors = {"ok": "tab:green", "flagged": "tab:red"}
    for klass in sorted({r["klass"] for r in rows}):
        sel = [r for r in rows if r["klass"] == klass]
        ax2.scatter([r["dt_over_limit"] for r in sel],
                    [min(max(r.get("overlap_r", 1e-9), 1e-9), 1e2) for r in sel],
                    s=12, alpha=0.6, color=colors.get(klass, "k"), label=f"{klass} ({len(sel)})")
    ax2.axvline(1.0, color="red", ls="--")
    ax2.axhline(1.0, color="grey", ls=":", label="overlap = r (guard)")
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("dt / predicted limit")
    ax2.set_ylabel("largest overlap / r (clipped at 100)")
    ax2.set_title("Stress runs that ran (refused ones are not shown)", fontsize=9)
    ax2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_performance(results: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in results["counts"] if "ns_per_step" in r]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    n = np.array([r["count"] for r in rows])
    ns = np.array([r["ns_per_step"] for r in rows])
    ax1.loglog(n, ns, "o-", label="advance_many (rotating, neighbour list)")
    one = [r for r in rows if "scalar_ns_per_step" in r]
    if one:
        ax1.loglog([1], [one[0]["scalar_ns_per_step"]], "s", color="tab:red", label="advance_one (scalar path)")
    ax1.loglog(n, ns[0] * n, ":", color="grey", label="~ N")
    free = [r for r in results["paths"] if r["path"] == "1 in free flight (no contact), general path"]
    if free:
        ax1.axhline(free[0]["ns_per_step"], color="tab:orange", ls="--", lw=1,
                    label="fixed cost per step (N = 1, no contact)")
    ax1.set_xlabel("particles N")
    ax1.set_ylabel("ns per step")
    ax1.grid(True, which="both", alpha=0.2)
    ax1.legend(fontsize=8)
    ax1.set_title("Cost of one step against N (min of repeats)", fontsize=10)
    ax2.plot(n, ns / n, "o-")
    ax2.set_xlabel("particles N")
    ax2.set_ylabel("ns per particle-step")
    ax2.set_xscale("log")
    ax2.grid(True, which="both", alpha=0.2)
    ax2.set_title("Per particle", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# =========================================================================== report
def _g(value: Any, fmt: str = ".3g") -> str:
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(value):
        return "-"
    if math.isinf(value):
        return "inf"
    return format(value, fmt)


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def _setting_text(row: dict[str, Any]) -> str:
    return Setting(row["steps_per_contact"], row["stiffness"], row.get("shear_factor", 1.0)).label


def _met(ok: bool) -> str:
    return "met" if ok else "**NOT met**"


def _fit_inverse_stiffness(rows, key) -> float:
    """Median of error * k_n (for errors that scale as 1/k_n)."""
    values = [abs(r[key]) * r["stiffness"] for r in rows if math.isfinite(r.get(key, math.nan))]
    return float(np.median(values)) if values else math.nan


def report_work_precision(wp: dict[str, Any], figures: str | None) -> tuple[list[str], list[list[Any]]]:
    lines = ["## 1. Run time against error", ""]
    lines += [
        "Knobs: `time.steps_per_contact` (dt = t_c / steps; the tables give the *effective* t_c/dt after dt is "
        "rounded to whole steps per sample), `contact.stiffness` k_n, `contact.tangential_damping` gamma_s as a "
        "multiple of its resolved default 5 m_t / t_c (which itself scales as sqrt(k_n)). The integrator is fixed "
        "(velocity Verlet, forces at the half-step velocity). Cost = `wall_time_s / simulated_time_s`, the run's own "
        "kernel time per simulated second, minimum over repeats. Every point is a real run.", ""]
    if figures:
        lines += [f"![work-precision]({figures}/bench_work_precision.png)", "",
                  "Colour: k_n; marker size: steps per contact; black step line: Pareto front; red star: the "
                  "defaults; orange circle: the cheapest setting whose error is no worse than the defaults'.", ""]
    summary_rows: list[list[Any]] = []

    # (a)
    turning = wp["turning"]
    s = summarize(turning)
    c_tp = {mu: _fit_inverse_stiffness(turning, f"error_deg_{mu:g}") for mu in TURNING_FRICTIONS}
    lines += ["### (a) First turning point in full sliding", "",
              "One non-rotating particle from rest at phi = 0, Omega = 60 rad/s, against eq. one_part3 "
              f"({', '.join(f'mu_w {mu:g}: {analytic.turning_angle_deg(mu):.4f} deg' for mu in TURNING_FRICTIONS)}).",
              ""]
    lines += _table(["setting", "t_c/dt", *[f"error mu_w {mu:g} [deg]" for mu in TURNING_FRICTIONS], "cost [s/s]",
                     "Pareto"],
                    [[_setting_text(r), _g(r["effective_steps"], ".1f"),
                      *[_g(r[f"error_deg_{mu:g}"], "+.2e") for mu in TURNING_FRICTIONS], _g(r["cost"], ".3g"),
                      "front" if any(r is f for f in s["front"]) else ""] for r in turning])
    lines += [f"The error is set by the contact stiffness alone: error x k_n = {_g(c_tp[0.47], '.3g')} deg N/m "
              f"(mu_w 0.47) and {_g(c_tp[0.55], '.3g')} deg N/m (mu_w 0.55) at every dt, from t_c/3 to t_c/200 "
              "(the particle's distance from the drum centre follows the load-dependent overlap, which changes the "
              "friction it feels). dt does not matter for this measure: a smooth sliding orbit is resolved by far "
              "fewer steps than a contact needs.", ""]
    summary_rows.append(_summary_row("(a) turning point [deg]", TARGET_TURNING_DEG, s, ".2e"))

    # (b)
    freq = wp["frequency"]
    s = summarize(freq)
    lines += ["### (b) Small-oscillation frequency", "",
              f"Released at rest at arctan(0.47) + {OSCILLATION_OFFSET_DEG:g} deg, Omega = 60 rad/s, against "
              f"eq. focus omega = sqrt(g/(R cos phi0)) = "
              f"{analytic.small_oscillation_omega(OSCILLATION_FRICTION, CENTRE_RADIUS):.4f} rad/s (R = 0.045 m). "
              f"The rigid ODE itself (eq. one_part1) at this 2 deg amplitude is "
              f"{wp['frequency_ode_bias']:+.3e} off the small-amplitude formula (a finite-amplitude effect); "
              "'numerical' is the DEM against that ODE.", ""]
    lines += _table(["setting", "t_c/dt", "relative error", "numerical part", "cost [s/s]", "simulated [s]", "stop"],
                    [[_setting_text(r), _g(r["effective_steps"], ".1f"), _g(r["relative_error"], "+.3e"),
                      _g(r["numerical_error"], ".2e"), _g(r["cost"]), _g(r["simulated_s"], ".3g"), r["stop"]]
                     for r in freq])
    summary_rows.append(_summary_row("(b) frequency [relative]", TARGET_FREQUENCY_REL, s, ".2e"))

    # (c)
    ref = wp["critical_reference"]
    crit = [r for r in wp["critical"] if "error" in r]
    refused = [r for r in wp["critical"] if "refused" in r]
    s = summarize(crit, floor=0.005)
    lines += ["### (c) Omega_c at mu_w = 0.9 (regime III)", "",
              f"Bisection over `drum.omega` to 0.01 rad/s (runs of 5 s; centrifugal = the outcome's sustained "
              f"criterion). Converged DEM reference ({Setting(**ref['setting']).label}): "
              f"Omega_c in [{ref['low']:.4f}, {ref['high']:.4f}] rad/s. Cost per simulated second: a 2 s run at 16 rad/s (in wall contact throughout, early stop off); 'bisection' is the wall time of the whole search. "
              f"{len(refused)} grid points were refused by the config check (gamma_s too large for that dt) and "
              "are not shown.", ""]
    lines += _table(["setting", "t_c/dt", "Omega_c bracket [rad/s]", "error [rad/s]", "cost [s/s]",
                     "bisection [runs, wall s]", "Pareto"],
                    [[_setting_text(r), _g(r["effective_steps"], ".1f"), f"{r['low']:.3f} - {r['high']:.3f}",
                      _g(r["error"], ".3f"), _g(r["cost"]), f"{r['runs']}, {r['bisection_wall_s']:.3f}",
                      "front" if any(r is f for f in s["front"]) else ""] for r in crit])
    summary_rows.append(_summary_row("(c) Omega_c [rad/s]", TARGET_OMEGA_C, s, ".3f"))
    lines += _omega_c_explanation(wp)

    # (d)
    many = wp["many"]
    rows = many["rows"]
    ref_row = rows[0]
    lines += ["### (d) Many particles", "",
              f"20 rotating particles, mu = 0.25, mu_w = 0.5, placed from seeds {many['seeds']} and settled, "
              f"Omega = {many['omega']:g} rad/s (a pile rocking at the bottom: a statistically stationary state), "
              f"t_end = {many['end']:g} s, <phi> averaged over t >= 1 s and over the seeds. Reference: "
              f"{Setting(ref_row['steps_per_contact'], ref_row['stiffness']).label}, <phi> = "
              f"{ref_row['mean_phi_deg']:.3f} deg. The seed-to-seed scatter of one run's <phi> is "
              f"{_g(many['scatter_deg'], '.2f')} deg, so a difference of two seed means below "
              f"~{_g(many['floor_deg'], '.2f')} deg is noise, not discretisation error.", ""]
    lines += _table(["setting", "<phi> [deg]", "per seed [deg]", "abs. error [deg]", "cost [s/s]"],
                    [[_setting_text(r) + (" (reference)" if r["reference"] else ""), _g(r["mean_phi_deg"], ".3f"),
                      ", ".join(_g(v, ".2f") for v in r["per_seed"]), _g(r["error"], ".3f"), _g(r["cost"])]
                     for r in rows])
    s = summarize([r for r in rows if not r["reference"]])
    summary_rows.append(_summary_row("(d) 20 particles <phi> [deg]", many["floor_deg"], s, ".3f",
                                     note="target: below the seed floor"))
    ring = wp["ring"]
    lines += [f"The suggested Omega = {ring['omega']:g} rad/s case (same particles, t_end = {ring['end']:g} s, "
              f"seeds {ring['seeds']}): a ring that rolls along the wall and lags it; its unwrapped <phi> grows "
              "with time and its orbit rate changes from seed to seed and with any perturbation, so <phi> is not "
              "a convergent quantity there. What a sweep uses -- the centrifugal flag -- is compared per seed "
              "with the reference:", ""]
    lines += _table(["setting", "centrifugal per seed", "orbit rate per seed", "mean_phi_deg per seed",
                     "agrees with reference", "cost [s/s]"],
                    [[_setting_text(r) + (" (reference)" if r["reference"] else ""),
                      " ".join("C" if x["centrifugal"] else "-" for x in r["per_seed"]),
                      ", ".join(_g(x["orbit_rate"], ".2f") for x in r["per_seed"]),
                      ", ".join(_g(x["mean_phi_deg"], ".0f") for x in r["per_seed"]),
                      f"{r['agree']}/{len(r['per_seed'])}", _g(r["cost"])] for r in ring["rows"]])

    # (e)
    rest = wp["restitution"]
    s = summarize(rest)
    lines += ["### (e) Restitution of a wall collision", "",
              f"Head-on at {COLLISION_SPEED} m/s without gravity or friction, e_n = 0.9: rebound / impact speed. "
              "rms over 12 impacts: t_c/dt = s, s + 1/4, s + 1/2, s + 3/4 (the error oscillates with the fractional "
              "part of t_c/dt) times 3 start shifts of a third of a step. Cost: that of the (a) run with the same "
              "setting. The contact starts and ends between steps, so the error is O(omega0 dt) and depends on "
              "t_c/dt only.", ""]
    lines += _table(["setting", "t_c/dt", "measured e_n (mean)", "rms relative error", "worst", "cost [s/s]"],
                    [[_setting_text(r), _g(r["effective_steps"], ".1f"), _g(r["restitution"], ".5f"),
                      _g(r["error"], ".2e"), _g(r["worst"], ".2e"), _g(r["cost"])] for r in rest])
    summary_rows.append(_summary_row("(e) restitution [relative]", 0.01, s, ".2e", note="(no issue target; 1 % used)"))
    return lines, summary_rows


def _summary_row(name, target, s, fmt, note=""):
    d = s.get("default")
    if d is None:
        return [name, _g(target, fmt), "-", "-", "-", "-", "-", "-"]
    c = s["cheapest_same_error"]
    met_error = (d["error"] <= target) if (target is not None and math.isfinite(target)) else None
    ratio = s["cost_ratio"]
    return [name + (f" {note}" if note else ""), _g(target, fmt), _g(d["error"], fmt),
            "-" if met_error is None else _met(met_error), _g(d["cost"]),
            f"{_setting_text(c)}: {_g(c['error'], fmt)} at {_g(c['cost'])}", _g(ratio, ".2f"),
            _met(ratio <= TARGET_COST_RATIO)]


def _omega_c_explanation(wp: dict[str, Any]) -> list[str]:
    ref = wp["critical_reference"]
    rigid = wp["rigid_omega_c"]
    top = analytic.omega_contact_over_top(CENTRE_RADIUS, WALL_RADIUS)
    stick = analytic.omega_stick_all_round(CRITICAL_FRICTION, CENTRE_RADIUS, WALL_RADIUS)
    sens = wp["omega_c_sensitivity"]
    lines = ["#### How Omega_c depends on gamma_s, k_n and e_n, and why it is where it is", ""]
    lines += _table(["case (all else default)", "Omega_c bracket [rad/s]", "shift from converged [rad/s]"],
                    [[r["case"], f"{r['low']:.3f} - {r['high']:.3f}", _g(r["shift"], "+.3f")] for r in sens])
    lines += [
        f"Two analytic bounds bracket it: contact over the top for a particle stuck to the wall needs "
        f"(Omega D/2)^2 / R >= g, Omega >= {top:.2f} rad/s; sticking all the way round needs "
        f"(Omega D/2)^2 / R >= g sqrt(1 + 1/mu_w^2), Omega >= {stick:.2f} rad/s. In between, the particle rides "
        "stuck from the bottom, starts to slip back where g sin phi > mu_w (v^2/R + g cos phi) (past ~110 deg), "
        "loses speed while it slips and loses contact near the top if it has slowed below sqrt(g R). Integrating "
        "that rigid-contact stick-slip motion (`bench.rigid_centrifugal`: exact Coulomb sticking, no overlap, no "
        f"bounce) gives **Omega_c = {rigid:.3f} rad/s** -- the number the DEM converges to. The converged DEM "
        f"reference, {ref['omega_c']:.3f} rad/s, sits slightly lower because the centrifugal criterion counts a "
        "particle as on the wall while its gap is below `outcome.wall_gap_tolerance` = 1e-4 m: a lift-off at the top "
        "smaller than that still counts; with a tolerance of 1e-6 m and a stiff contact the DEM gives the rigid "
        "value (table). The paper's 15.2-15.9 rad/s is this threshold.", "",
        "Of the knobs, gamma_s matters most: the viscous law has no true static friction, a 'stuck' particle creeps "
        "backwards at v = F_t / gamma_s, so it slips earlier and arrives at the top slower -- Omega_c shifts up "
        "roughly as 1/gamma_s " + _range_text(sens, "gamma_s") + ". Because the default gamma_s = 5 m_t / t_c grows "
        "as sqrt(k_n), raising k_n moves Omega_c down mostly through gamma_s " + _range_text(sens, "k_n ") + ". "
        "e_n only enters through the small normal oscillations of the riding particle (no bounce happens above "
        "Omega_c) " + _range_text(sens, "e_n") + "; dt does not matter " + _range_text(sens, "steps/contact") + ".",
        ""]
    return lines


def _range_text(sens: list[dict[str, Any]], prefix: str) -> str:
    rows = [r for r in sens if r["case"].startswith(prefix) and "gap" not in r["case"]]
    base = next((r for r in sens if r["case"] == "defaults"), None)
    if not rows or base is None:
        return ""
    parts = ", ".join(f"{r['case']}: {r['omega_c'] - base['omega_c']:+.3f}" for r in rows)
    return f"({parts} rad/s against the defaults)"


def report_stability(st: dict[str, Any], figures: str | None) -> list[str]:
    lines = ["## 2. Stability stress test", ""]
    one, pile = st["one"], st["pile"]
    rows = one + pile
    lines += [
        "Every combination of the grid below is either refused by the config check (`SceneError` from "
        "`scene.resolve`), or run and flagged failed by the kernel's guard (NaN, centre outside the drum, overlap > "
        "r, speed > 20x the physical bound), or run ok -- then every sample of its trajectory is checked (finite, "
        "every centre inside the drum) and its error on a known answer is reported. dt values beyond the limit "
        "are first offered to the config check through `time.dt`, then forced through with "
        "`dataclasses.replace(resolved, dt=...)` to see what the guard does with them ('forced').", "",
        "One particle (non-rotating and rotating) x Omega {0, 20, 60, 200} rad/s x k_n {1e3 .. 1e7} N/m x e_n "
        "{0.1, 0.5, 1} x gamma_s {0.01, 1, 10} x default x dt {t_c/200, t_c/50, t_c/10, t_c/3, 1.2x and 3x the "
        "limit}; 28 rotating particles packed and settled (mu 0.25, mu_w 0.5) x Omega {20, 200} x k_n {1e3, 1e5, "
        "1e7} x e_n {0.1, 1} x the same gamma_s and dt. Known answers of the one-particle cases: Omega 0 "
        "non-rotating, mu_w 0.1, released at 40 deg: first minimum against the sliding ODE; Omega 0 rotating, mu_w "
        "0.47: rolls without slipping back to -40 deg; Omega 20, mu_w 0.9: rides stuck at (D/2)/R x Omega; Omega "
        "60 and 200, mu_w 0.47: first turning point against eq. one_part3 ('none found' = the answer is not there "
        "at all). The 28-particle error is the difference of the time-averaged <phi> over 0.1 s from the t_c/200 run "
        "of the same physics and the same settled start; 28 colliding particles are chaotic, so part of it is "
        "divergence of trajectories, not discretisation error.", ""]
    if figures:
        lines += [f"![stability]({figures}/bench_stability.png)", ""]
    counts: dict[tuple[str, bool], int] = {}
    for r in rows:
        key = (r["klass"], bool(r.get("forced")))
        counts[key] = counts.get(key, 0) + 1
    lines += _table(["class", "forced beyond the limit", "runs"],
                    [[k_, _g(f), n] for (k_, f), n in sorted(counts.items())])
    lines += ["Each dt beyond the limit appears twice: once refused by the config check, once forced.", ""]
    bad = [r for r in rows if r["klass"] in ("SILENT-BAD", "FLAGGED-BUT-CLAIMS", "ACCEPTED-BEYOND")]
    lines += [f"**Silent failures: {sum(r['klass'] == 'SILENT-BAD' for r in rows)}** (status ok but a non-finite "
              "state or a centre outside the drum); **failed runs that still claim a result: "
              f"{sum(r['klass'] == 'FLAGGED-BUT-CLAIMS' for r in rows)}**; dt beyond the limit accepted by the "
              f"config check: {sum(r['klass'] == 'ACCEPTED-BEYOND' for r in rows)}.", ""]
    if bad:
        lines += _table(["N", "Omega", "k_n", "e_n", "gamma_s x", "dt", "class", "reason"],
                        [[r["count"], _g(r["omega"]), _g(r["stiffness"], ".0e"), _g(r["restitution"]),
                          _g(r["shear_factor"]), r["dt_label"], r["klass"], r.get("reason", "")[:80]]
                         for r in bad[:30]])
    # ok runs within the limit: bounded error
    accepted = [r for r in rows if r["klass"] == "ok" and not r.get("forced")]
    groups: dict[tuple, list] = {}
    for r in accepted:
        groups.setdefault((r["count"], r["rotating"], r["omega"], r["error_name"]), []).append(r)
    lines += ["Runs the config check accepts and that ran ok: worst error and worst overlap / speed per case "
              "(over every k_n, e_n, gamma_s and dt; and over gamma_s >= the default only -- gamma_s x0.01 cannot "
              "hold a particle stuck, a modelling, not a numerical, error):", ""]
    table = []
    for (count, rotating, omega, name), sel in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2])):
        def worst_of(subset):
            finite = [r for r in subset if not math.isnan(r.get("error", math.nan))]
            return max(finite, key=lambda r: r["error"]) if finite else None
        worst = worst_of(sel)
        worst_stiff = worst_of([r for r in sel if r["shear_factor"] >= 1.0])
        table.append([count, "yes" if rotating else "no", _g(omega), len(sel), name or "- (bounds only)",
                      _err(worst["error"]) if worst else "-", _setting_stress(worst) if worst else "-",
                      _err(worst_stiff["error"]) if worst_stiff else "-",
                      _setting_stress(worst_stiff) if worst_stiff else "-",
                      _g(max(r["overlap_r"] for r in sel), ".3f"), _g(max(r["speed_ratio"] for r in sel), ".3f")])
    lines += _table(["N", "rotating", "Omega", "runs", "error measure", "worst error", "at",
                     "worst, gamma_s >= default", "at", "max overlap / r", "max speed / bound"], table)
    flagged = [r for r in rows if r["klass"] == "flagged" and not r.get("forced")]
    if flagged:
        soft = sum(1 for r in flagged if r.get("max_overlap_impact_r", 0) > 0.5)
        lines += [f"Runs accepted by the config check and flagged failed: {len(flagged)}, of which {soft} have an "
                  "impact overlap v sqrt(m_eff/k_n) above r/2 at the largest physical speed (too soft for that drum "
                  "speed: a physical, not a numerical failure, which the overlap guard rightly reports):", ""]
        lines += _table(["N", "rotating", "Omega", "k_n", "e_n", "gamma_s x", "dt", "impact overlap / r", "reason"],
                        [[r["count"], _g(r["rotating"]), _g(r["omega"]), _g(r["stiffness"], ".0e"),
                          _g(r["restitution"]), _g(r["shear_factor"]), r["dt_label"],
                          _g(r.get("max_overlap_impact_r"), ".2f"), r.get("reason", "")[:70]] for r in flagged[:25]])
        if len(flagged) > 25:
            lines += [f"... and {len(flagged) - 25} more.", ""]
    forced = [r for r in rows if r.get("forced")]
    forced_ok = [r for r in forced if r["klass"] == "ok"]
    lines += [f"Forced beyond the limit: {len(forced)} runs, {len(forced) - len(forced_ok)} flagged failed, "
              f"**{len(forced_ok)} ran to the end with status ok** -- finite and inside the drum, so no silent escape, "
              "but run at a dt the config check refuses, and reported as ordinary results. Per case:", ""]
    fgroups: dict[tuple, list] = {}
    for r in forced:
        fgroups.setdefault((r["count"], r["rotating"], r["omega"], r["dt_label"], r["error_name"]), []).append(r)
    table = []
    for (count, rotating, omega, label, name), sel in sorted(fgroups.items(), key=lambda kv: kv[0][:4]):
        oks = [r for r in sel if r["klass"] == "ok"]
        errors = [r["error"] for r in oks if not math.isnan(r.get("error", math.nan))]
        table.append([count, _g(rotating), _g(omega), label, len(sel), len(sel) - len(oks), len(oks),
                      name or "-", _err(max(errors)) if errors else "-",
                      _g(max((r["overlap_r"] for r in oks), default=math.nan), ".3f")])
    lines += _table(["N", "rotating", "Omega", "dt", "runs", "flagged", "ok", "error measure", "worst error of the ok",
                     "max overlap / r"], table)

    lines += ["### Measured against predicted stability limit", "",
              "Predicted: `limits['dt_stability_normal']` / `['dt_stability_tangential']` (spectral radius of one "
              "integrator step for the fastest normal (spring-dashpot) and tangential (viscous) mode of the most-"
              "contacted particle the scene can have: the wall alone for one particle, a ring particle (wall + 2 "
              "neighbours) for N = 2, 3, a packed-bed particle (6 neighbours: 6 k_n/m, 30 gamma_s/m for rotating "
              "spheres) for N >= 4; see `scene.contact_modes`); the smaller governs. Measured: dt / predicted scanned from 0.5 to 4 on a geometric grid with "
              "real runs (forced past the config check), the first failure bisected to ~1 %. A one-sided contact "
              "(the particle can leave the wall) cuts the linear blow-up off, so between the first failure and "
              "'every probe above fails' some runs survive -- with wrong physics.", ""]
    lines += _table(["case", "governs", "predicted dt [s]", "predicted t_c/dt", "first failure / predicted",
                     "every probe above fails from", "ok probes beyond 1x", "known-answer error within / beyond",
                     "run [s]"],
                    [[r["case"], r["governing"], _g(r["predicted_dt"], ".3e"),
                      _g(r["predicted_steps_per_contact"], ".2f"),
                      "never (up to 4x)" if r["measured_ratio"] == math.inf else _g(r["measured_ratio"], ".3f"),
                      "-" if r.get("always_fails_above") == math.inf else _g(r.get("always_fails_above"), ".2f"),
                      f"{r.get('ok_beyond', '-')}/{r.get('probes_beyond', '-')}",
                      f"{_err(r.get('worst_error_within', math.nan))} / {_err(r.get('worst_error_beyond', math.nan))}",
                      _g(r["run_s"])] for r in st["limits"]])
    never = [r["case"] for r in st["limits"] if r["measured_ratio"] == math.inf]
    if never:
        lines += [f"Never blew up up to 4x: {'; '.join(never)}. There the tangential (viscous) limit governs and the "
                  "Coulomb cap bounds the shear force: beyond its limit it flips sign every step (chatter) at most "
                  "mu |f_n| instead of growing; the known-answer column shows what that does to the result.", ""]
    pile_rows = [r for r in st["limits"] if r["case"].startswith("28") and r["governing"] == "normal"]
    if pile_rows:
        worst = min(r["measured_ratio"] for r in pile_rows)
        lines += [f"For 28 packed particles with a small gamma_s (so that the normal limit governs) the first "
                  f"failure comes at {worst:.2f}x the predicted limit" +
                  (" -- *below* it: the config check would accept a dt that blows up; the guard still flags those "
                   "runs (none is stored as ok)." if worst < 1.0 else
                   " (the limit assumes a packed-bed particle with 6 neighbours; settled piles have at most 5-6 "
                   "contacts and fastest normal modes of 4.3-5.3 k_n/m)."), ""]
    chatter_rows = st.get("chatter") or []
    if chatter_rows:
        network = chatter_rows[0]["network"]
        lines += ["### Chatter of a packed pile", "",
                  f"{CHATTER_PILE['particles.count']} rotating spheres, mu = mu_w = 0.5, settled, then "
                  f"{CHATTER_RUN:g} s at the default dt (t_c/50), sampled every step, with gamma_s set past the config "
                  "check (`bench.force_shear`, `check_limits=False`). 'Flips': fraction of steps at which the "
                  "increment of a particle's spin (or of its velocity along the wall) changes sign, over the steps "
                  "with nonzero increments (`bench.sign_flip_fraction`). 'New limit': gamma_s at which dt equals "
                  "`dt_stability_tangential` (a packed-bed particle, 6 neighbours: "
                  f"{chatter_rows[0]['assumed_rate']:.3g} gamma_s/m); 'old limit': the one-contact limit of an "
                  "isolated pair, gamma_s dt / m_t,pair = 2; 'ring-count limit': a ring particle (wall + 2, "
                  f"{chatter_rows[0]['ring_rate']:.3g} gamma_s/m). The settled pile at rest has at most "
                  f"{network['most_contacts']} contacts per particle and fastest modes "
                  f"{network['shear_gamma_over_m']:.3g} gamma_s/m (shear) and {network['normal_k_over_m']:.3g} k_n/m "
                  "(normal) (numpy eigenvalues of its contact network, `bench.contact_network_rates`); "
                  "'network rate x dt' is that shear rate times dt: above 2 the mode is unstable and only the "
                  "Coulomb cap holds it.", ""]
        lines += _table(["Omega", "gamma_s", "x default", "gamma_s dt / m", "network rate x dt", "config check",
                         "spin flips", "tangential flips", "status"],
                        [[_g(r["omega"]), r["probe"], _g(r["gamma_over_default"], ".3g"),
                          _g(r["gamma_dt_over_m"], ".3g"), _g(r["network_rate_dt"], ".3g"),
                          f"refused ({r['refused_by']})" if r["refused_by"] else "accepted",
                          f"{100 * r['spin_flips']:.1f} %", f"{100 * r['tangential_flips']:.1f} %", r["status"]]
                         for r in chatter_rows])
    return lines


def _err(value: float) -> str:
    return "none found" if value == math.inf else _g(value, ".3g")


def _setting_stress(r: dict[str, Any]) -> str:
    return f"k_n {r['stiffness']:.0e}, e_n {r['restitution']:g}, gamma_s x{r['shear_factor']:g}, {r['dt_label']}"


def report_performance(pf: dict[str, Any], figures: str | None) -> list[str]:
    lines = ["## 3. Performance", "",
             f"Load average (1, 5, 15 min) before the timings: {pf['load_before']}, after: {pf['load_after']} "
             "(2 cores, shared with other work: every time is the minimum of several repeats).", ""]
    lines += ["### ns per step of each kernel path", "",
              "Kernel calls timed directly (`kernels.advance_one` / `kernels.advance_many` from a state taken "
              "0.2 s into a real run, one particle at Omega 20 rad/s with mu_w 0.47; 20 rotating particles at "
              "Omega 30 rad/s, mu 0.25, mu_w 0.5); 'full run' is `wall_time_s / steps` of a complete run at the "
              "default dt, sampling every 1 ms and the outcome observers included. First call = the very first "
              "call in this process (compile or cache load included).", ""]
    lines += _table(["path", "ns / step (min)", "median", "first call [s]"],
                    [[r["path"], _g(r["ns_per_step"], ".1f"), _g(r.get("ns_per_step_median"), ".1f"),
                      _g(r.get("first_call_s"), ".3g")] for r in pf["paths"]])
    paths = {r["path"]: r for r in pf["paths"]}
    scalar = paths["1 non-rotating, scalar path (advance_one)"]["ns_per_step"]
    general = paths["1 non-rotating, general path (advance_many, N = 1)"]["ns_per_step"]
    scalar_r = paths["1 rotating, scalar path (advance_one)"]["ns_per_step"]
    general_r = paths["1 rotating, general path (advance_many, N = 1)"]["ns_per_step"]
    rot20 = paths["20 rotating, neighbour list (advance_many)"]["ns_per_step"]
    non20 = paths["20 non-rotating, neighbour list (advance_many)"]["ns_per_step"]
    full1 = paths["1 non-rotating, full run (integrate, default dt)"]["ns_per_step"]
    full20 = paths["20 rotating, full run (integrate, default dt)"]["ns_per_step"]
    lines += [f"The scalar one-particle path is {general / scalar:.2f}x faster than the general path for the same "
              f"particle (non-rotating; {general_r / scalar_r:.2f}x rotating): a one-particle sweep (every Omega_c "
              f"search) saves {100 * (1 - scalar / general):.0f} % of its kernel time. "
              + (f"Skipping the spin update of non-rotating particles saves {100 * (1 - non20 / rot20):.0f} % at "
                 f"N = 20 ({100 * (1 - scalar / scalar_r):.0f} % for one particle). "
                 if 1 - non20 / rot20 > 0.05 else
                 f"Rotating and non-rotating particles cost the same within the timing noise ({rot20:.0f} against "
                 f"{non20:.0f} ns at N = 20, {scalar_r:.1f} against {scalar:.1f} ns for one): the spin update is "
                 "negligible next to the contacts. ")
              + f"Issue 2 targets: N = 1 non-rotating "
              f"full run {full1:.1f} ns/step ({_met(full1 <= TARGET_NS_ONE)}, <= {TARGET_NS_ONE:g}), N = 20 rotating "
              f"{full20:.0f} ns/step ({_met(full20 <= TARGET_NS_TWENTY)}, <= {TARGET_NS_TWENTY:g}).", ""]
    free_one = paths["1 in free flight (no contact), scalar path"]["ns_per_step"]
    free_many = paths["1 in free flight (no contact), general path"]["ns_per_step"]
    lines += [f"A step of the general path costs {free_many:.0f} ns even for one particle without any contact (scalar "
              f"path: {free_one:.1f} ns): a fixed per-step cost that does not depend on N and is "
              f"{100 * free_many / rot20:.0f} % of a 20-particle step. It sits in the call of `many_forces` from "
              "`advance_many` (see 'Engine guards' below).", ""]
    lines += ["### Early stops", "",
              "Runs of 10 s (the sweep configs' `time.end`), early stop on (default) and off "
              "(`scene.outcome.early_stop`). Wall = kernel time, min of repeats.", ""]
    early = pf["early_stop"]
    lines += _table(["case", "stop", "simulated on / off [s]", "wall on / off [s]", "saved", "same outcome"],
                    [[r["case"], r["stop_on"], f"{r['sim_on']:.2f} / {r['sim_off']:.2f}",
                      f"{r['wall_on']:.4f} / {r['wall_off']:.4f}", f"{100 * (1 - r['wall_on'] / r['wall_off']):.0f} %",
                      _g(r["centrifugal_on"] == r["centrifugal_off"] and r["regime_on"] == r["regime_off"])]
                     for r in early])
    total_on = sum(r["wall_on"] for r in early)
    total_off = sum(r["wall_off"] for r in early)
    sweep = pf["mini_sweep"]
    on, off = sweep["on"], sweep["off"]
    lines += [f"Together: {total_on:.3f} s against {total_off:.3f} s ({total_off / total_on:.1f}x). A small "
              f"critical-omega search (mu_w {', '.join(f'{mu:g}' for mu, _ in on['omega_c'])}; coarse scan of "
              "Omega in [5, 80] then bisection to 0.25 rad/s, 10 s runs): with early stops "
              f"{on['runs']} runs, {on['simulated_s']:.1f} s simulated, {on['wall_s']:.2f} s wall; without "
              f"{off['runs']} runs, {off['simulated_s']:.1f} s simulated, {off['wall_s']:.2f} s wall -- "
              f"{off['wall_s'] / on['wall_s']:.1f}x. Omega_c found: on {_fmt_found(on['omega_c'])}, off "
              f"{_fmt_found(off['omega_c'])}. Skipped: the rest of runs already centrifugal for two revolutions, and "
              "of regime-I oscillations whose extrema repeat within 0.01 deg for 3 cycles below 90 deg. The scalar "
              f"path would save another {100 * (1 - scalar / general):.0f} % of the remaining kernel time against the "
              "general path.", ""]
    lines += ["### Cost against N", ""]
    if figures:
        lines += [f"![performance]({figures}/bench_performance.png)", ""]
    lines += _table(["N", "ns / step", "ns / particle-step", "first call [s]", "note"],
                    [[r["count"], _g(r.get("ns_per_step"), ".1f"), _g(r.get("ns_per_particle_step"), ".1f"),
                      _g(r.get("first_call_s"), ".3g"),
                      (f"scalar path {r['scalar_ns_per_step']:.1f} ns" if "scalar_ns_per_step" in r else "")
                      + r.get("error", "")[:90]] for r in pf["counts"]])
    compiled = pf["compile"]
    cold, cached = compiled.get("cold", {}), compiled.get("cached", {})
    cli = pf["cli"]
    lines += ["### Compile time, first call and the first CLI run", "",
              "Subprocesses: 'cold' with a fresh, empty `NUMBA_CACHE_DIR` (everything compiled), 'cached' with "
              "the same directory again (loaded from the on-disk cache). `engine.warm_up()` compiles or loads "
              "every kernel path; the one-scene run is mu_w 0.9 at Omega 20 rad/s for 2 s.", ""]
    lines += _table(["", "import [s]", "warm_up first [s]", "warm_up again [s]", "one scene first [s]",
                     "one scene again [s]", "whole process [s]"],
                    [[name, _g(c.get("import_s")), _g(c.get("warm_up_first_s")), _g(c.get("warm_up_again_s")),
                      _g(c.get("one_scene_first_s")), _g(c.get("one_scene_again_s")), _g(c.get("process_s"))]
                     for name, c in (("cold", cold), ("cached", cached)) if c])
    first_cli = max(cli.get("check_s", math.inf), cli.get("run_one_scene_s", math.inf))
    lines += [f"First CLI run with a warm cache (`{cli['command']}`, whole process, min of repeats): "
              f"`check {cli.get('check_config')}` {_g(cli.get('check_s'))} s, `run` of one scene "
              f"{_g(cli.get('run_one_scene_s'))} s ({_met(first_cli < TARGET_FIRST_CLI_S)}, < "
              f"{TARGET_FIRST_CLI_S:g} s)." + (f" run error: {cli['run_one_scene_s_error']}"
                                               if "run_one_scene_s_error" in cli else ""), ""]
    return lines


def _fmt_found(found) -> str:
    return ", ".join(f"{mu:g}: {'none' if om is None else f'{om:.2f}'}" for mu, om in found)


def _restitution_constant(rows) -> float:
    """Median of rms restitution error x t_c/dt over t_c/dt >= 20 (the error is ~ C / (t_c/dt))."""
    values = [r["error"] * r["effective_steps"] for r in rows if r["effective_steps"] >= 19]
    return float(np.median(values)) if values else math.nan


def _first_steps(rows, level: float) -> str:
    """Smallest steps per contact whose restitution error is below ``level`` for every k_n."""
    steps = sorted({r["steps_per_contact"] for r in rows})
    for s_ in steps:
        if all(r["error"] <= level for r in rows if r["steps_per_contact"] >= s_):
            return f"{s_:g}"
    return "none on the grid"


def joint_settings(wp: dict[str, Any]) -> dict[str, Any]:
    """Settings (gamma_s default) measured on every one-particle measure: which meet all targets at once."""
    def key(r):
        return (r["steps_per_contact"], r["stiffness"])

    tables = {name: {key(r): r for r in wp[name] if r.get("shear_factor", 1.0) == 1.0 and "error" in r}
              for name in ("turning", "frequency", "critical", "restitution")}
    keys = set.intersection(*(set(t) for t in tables.values()))
    rows = []
    for kk in keys:
        row = {"steps_per_contact": kk[0], "stiffness": kk[1], "cost": tables["turning"][kk]["cost"]}
        for name in tables:
            row[name] = tables[name][kk]["error"]
        rows.append(row)
    targets = {"turning": TARGET_TURNING_DEG, "frequency": TARGET_FREQUENCY_REL, "critical": TARGET_OMEGA_C,
               "restitution": 0.01}
    out: dict[str, Any] = {"rows": rows}
    default = next((r for r in rows if Setting(r["steps_per_contact"], r["stiffness"]).is_default), None)
    meeting = [r for r in rows if all(r[n] <= t for n, t in targets.items())]
    out["cheapest_meeting_targets"] = min(meeting, key=lambda r: r["cost"]) if meeting else None
    if default is not None:
        slack = {"critical": 0.0101}  # the bisection resolution
        matching = [r for r in rows if all(r[n] <= default[n] * (1 + 1e-9) + slack.get(n, 0.0) for n in targets)]
        out["default"] = default
        out["cheapest_matching_default"] = min(matching, key=lambda r: r["cost"]) if matching else None
    return out


def guidance(wp: dict[str, Any]) -> list[str]:
    turning = wp["turning"]
    c47 = _fit_inverse_stiffness(turning, "error_deg_0.47")
    c55 = _fit_inverse_stiffness(turning, "error_deg_0.55")
    sens = {r["case"]: r for r in wp["omega_c_sensitivity"]}
    base = sens.get("defaults")
    freq_worst = max((r["error"] for r in wp["frequency"]), default=math.nan)
    c_rest = _restitution_constant(wp["restitution"])
    floor_cost = min((r["cost"] for r in turning), default=math.nan)
    lines = ["## How to pick dt and k_n for a target error", ""]
    lines += [
        f"- **k_n sets the one-particle angles.** Turning-point error ~ {c47:.3g} deg N/m / k_n at mu_w 0.47 and "
        f"{c55:.3g} deg N/m / k_n at mu_w 0.55 (it grows toward mu_w = 1/sqrt 2), independent of dt: for 0.005 deg "
        f"take k_n >= {c55 / TARGET_TURNING_DEG:.0f} N/m, for 0.001 deg k_n >= {c55 / 1e-3:.0f} N/m. The "
        f"frequency error is at most {freq_worst:.2e} over the whole grid (target 2e-3); most of it is the 2 deg "
        "finite-amplitude effect of the theory itself, the numerical part falls as 1/k_n.",
        "- **gamma_s sets Omega_c.** The default 5 m_t / t_c leaves a creep that raises Omega_c by "
        + (f"{base['shift']:+.3f} rad/s at k_n = 1e4" if base else "a few hundredths of a rad/s")
        + " against the converged value; the shift falls roughly as 1/gamma_s, and because the default gamma_s "
        "grows as sqrt(k_n), raising k_n also reduces it (see the sensitivity table). gamma_s is bounded by the "
        "tangential stability limit gamma_s dt / m_t < 2: t_c/dt > 2.5 x the gamma_s factor for one particle, "
        "3.5 x for pairs.",
        f"- **dt sets collisions.** The rms restitution error of a wall impact is ~ {c_rest:.2g} / (t_c/dt) "
        f"(fit over t_c/dt >= 20); on the grid, e_n to 1 % first holds at t_c/dt = "
        f"{_first_steps(wp['restitution'], 0.01)} and to 0.1 % at t_c/dt = {_first_steps(wp['restitution'], 0.001)} "
        "(for every k_n). Sliding, sticking and Omega_c are insensitive to dt right down to the stability "
        "limit (t_c/dt ~ 2.5 with the default gamma_s; keep a margin for packed piles, section 2).",
        f"- **Cost** ~ (t_c/dt) x sqrt(k_n) steps per simulated second, with a floor of ~{1e3 * floor_cost:.2f} ms "
        "per simulated second at the coarsest dt (the 1 ms sampling and observers): halving dt doubles the cost, "
        "k_n x 100 costs x 10.",
    ]
    many = wp["many"]
    by_stiffness: dict[float, list[float]] = {}
    by_steps: dict[float, list[float]] = {}
    for r in many["rows"]:
        if r["reference"]:
            continue
        by_stiffness.setdefault(r["stiffness"], []).append(r["mean_phi_deg"])
        by_steps.setdefault(r["steps_per_contact"], []).append(r["mean_phi_deg"])
    ref = many["rows"][0]
    stiff_text = ", ".join(f"k_n {kn:.0e}: {np.mean(v):.2f} deg" for kn, v in sorted(by_stiffness.items()))
    lines += [f"- **Many particles: k_n, not dt.** The pile's <phi> at Omega = {many['omega']:g} rad/s is "
              f"{stiff_text} (mean over dt), reference {ref['mean_phi_deg']:.2f} deg at k_n "
              f"{ref['stiffness']:.0e}; between dt values at one k_n the spread is of the order of the seed "
              f"scatter ({_g(many['scatter_deg'], '.2f')} deg per run). To bring <phi> within the seed floor, "
              "raise k_n (and average over seeds); refining dt does not help.", ""]
    return lines


def write_report(results: dict[str, Any], out: Path | None, figures_dir: Path | None, quick: bool,
                 started: float) -> str:
    rel = None
    if figures_dir is not None and out is not None:
        rel = os.path.relpath(figures_dir, out.parent)
    elif figures_dir is not None:
        rel = str(figures_dir)
    lines = ["# drumsweep benchmarks", "",
             f"Generated by `python -m drumsweep.bench{' --quick' if quick else ''}` on "
             f"{_dt.datetime.now().strftime('%Y-%m-%d %H:%M')} from a real run ({time.perf_counter() - started:.0f} s "
             f"in all). Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
             f"{platform.python_version()}, numpy {np.__version__}, numba {_numba_version()}; load average at the "
             f"start {results.get('load_start', 'n/a')}, at the end {load_average()}. "
             + (f"Commit {results['commit']}." if results.get("commit") else ""), ""]
    if quick:
        lines += ["**Quick mode**: small grids and few repeats (CI smoke); the numbers are indicative only.", ""]
    summary_rows: list[list[Any]] = []
    wp_lines: list[str] = []
    if "work_precision" in results:
        wp_lines, summary_rows = report_work_precision(results["work_precision"], rel)
    if summary_rows:
        lines += ["## Summary: the default settings (t_c/50, k_n 1e4 N/m, gamma_s = 5 m_t/t_c)", ""]
        lines += _table(["measure", "target", "default error", "error target", "default cost [s/s]",
                         "cheapest setting with the same error", "cost ratio", "<= 2x"], summary_rows)
        lines += ["'Cost ratio' is the defaults' cost over that of the cheapest grid setting whose error on this "
                  "measure is no worse than the defaults'. Each one-particle measure alone is insensitive to dt, so "
                  "its cheapest setting is a coarse dt -- but one setting has to serve every measure at once: dt is "
                  "set by collisions (e), k_n by the angles (a) and the pile (d), gamma_s by sticking (c).", ""]
        lines += _joint_lines(joint_settings(results["work_precision"]))
    lines += wp_lines
    if "work_precision" in results:
        lines += guidance(results["work_precision"])
    if "stability" in results:
        lines += report_stability(results["stability"], rel)
    if "performance" in results:
        lines += report_performance(results["performance"], rel)
    lines += report_recommendations(results)
    text = "\n".join(lines).rstrip() + "\n"
    text = text.replace("<phi>", "\u27e8\u03c6\u27e9")  # an HTML tag to a markdown renderer
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(out.suffix + ".tmp")
        tmp.write_text(text)
        tmp.replace(out)
    return text


def _joint_lines(joint: dict[str, Any]) -> list[str]:
    lines = []
    default = joint.get("default")
    meet = joint.get("cheapest_meeting_targets")
    match = joint.get("cheapest_matching_default")

    def text(r):
        return (f"{Setting(r['steps_per_contact'], r['stiffness']).label} (cost {_g(r['cost'])} s/s; errors "
                f"{r['turning']:.2e} deg, {r['frequency']:.2e}, {r['critical']:.3f} rad/s, {r['restitution']:.2e})")

    if default is not None:
        lines.append(f"- Jointly, over the settings measured on (a), (b), (c) and (e) with the default gamma_s: the "
                     f"defaults are {text(default)}.")
        if match is not None:
            ratio = default["cost"] / match["cost"]
            lines.append(f"- Cheapest setting at least as accurate as the defaults on all four: {text(match)}; the "
                         f"defaults cost {ratio:.2f}x that ({_met(ratio <= TARGET_COST_RATIO)} within 2x).")
    if meet is not None:
        ratio = default["cost"] / meet["cost"] if default is not None else math.nan
        lines.append(f"- Cheapest setting meeting every target at once (0.005 deg, 0.2 %, 0.25 rad/s, e_n to 1 %): "
                     f"{text(meet)}; the defaults cost {ratio:.1f}x that.")
    return lines + [""] if lines else []


def report_recommendations(results: dict[str, Any]) -> list[str]:
    """Engine changes the measurements point to (the engine is not changed by the benchmark)."""
    lines = ["## Engine guards and open trade-offs", ""]
    st = results.get("stability")
    if st:
        rows = st["one"] + st["pile"]
        forced = [r for r in rows if r.get("forced")]
        forced_ok = [r for r in forced if r["klass"] == "ok"]
        baseline: dict[tuple, float] = {}
        for r in rows:
            if r["klass"] == "ok" and not r.get("forced") and math.isfinite(r.get("error", math.nan)):
                case = (r["count"], r["rotating"], r["omega"])
                baseline[case] = max(baseline.get(case, 0.0), r["error"])
        judged = [r for r in forced_ok if (r["count"], r["rotating"], r["omega"]) in baseline
                  and not math.isnan(r.get("error", math.nan))]
        wrong = [r for r in judged if r["error"] > 10.0 * baseline[(r["count"], r["rotating"], r["omega"])]]
        lines.append(f"- **dt beyond the limit is refused twice.** The config check refuses it, and `engine.simulate` "
                     "returns a failed result ('dt ... exceeds the stability limit') for a `ResolvedScene` built any "
                     "other way. The forced runs of the stress test bypass that check (`check_limits=False`) to find "
                     f"where runs really blow up: {len(forced_ok)} of {len(forced)} of them finished without the run "
                     f"guard firing, and of the {len(judged)} with a known answer {len(wrong)} are off by more than 10x "
                     "the worst error of any accepted run of the same case (or lack the answer), which is why a dt "
                     "beyond the limit is never run by default.")
        piles = [r for r in st["limits"] if r["case"].startswith("28") and r["governing"] == "normal"]
        if piles:
            worst = min(r["measured_ratio"] for r in piles)
            lines.append(f"- **Normal limit for N > 1.** `dt_stability_normal` of a scene with several particles is "
                         "computed for omega0^2 = 6 k_n / m for N >= 4 (a packed-bed particle with 6 neighbours), 0.58x "
                         f"the isolated-pair limit; packed piles measured here fail first at {worst:.2f}x that "
                         "prediction "
                         "(gamma_s small enough that the normal limit governs).")
    pf = results.get("performance")
    if pf:
        paths = {r["path"]: r for r in pf["paths"]}
        free_many = paths["1 in free flight (no contact), general path"]["ns_per_step"]
        rot20 = paths["20 rotating, neighbour list (advance_many)"]["ns_per_step"]
        lines.append(f"- **Fixed cost of a general-path step: {free_many:.0f} ns** with one particle and no contact, "
                     f"{100 * free_many / rot20:.0f} % of a 20-particle step. It was ~105 ns while numba's default "
                     "error model gave every division a Python exception path, which kept the refcount pruner from "
                     "removing the incref/decref pairs around the force call; the force loops now use "
                     "`error_model='numpy'` (see the kernels' module docstring).")
    wp = results.get("work_precision")
    if wp:
        joint = joint_settings(wp)
        meet, default = joint.get("cheapest_meeting_targets"), joint.get("default")
        if meet is not None and default is not None and default["cost"] / meet["cost"] > 1.5:
            lines.append(f"- **Defaults.** One-particle sweeps (Omega_c searches) would run {default['cost'] / meet['cost']:.1f}x "
                         f"faster at {Setting(meet['steps_per_contact'], meet['stiffness']).label}, which meets every "
                         "target of this page (restitution to 1 %); t_c/50 (the specification's default) buys "
                         "restitution to ~0.2 %. Set `time.steps_per_contact: 20` in a one-particle sweep to take "
                         "the saving (it changes run ids, so old results would be recomputed).")
    return lines + [""]


def _numba_version() -> str:
    import numba

    return numba.__version__


def _commit() -> str:
    with contextlib.suppress(Exception):
        done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                              cwd=Path(__file__).resolve().parent)
        if done.returncode == 0:
            return done.stdout.strip()
    return ""


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k_): _jsonable(v) for k_, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return None
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else str(float(value))
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    return value


# =========================================================================== entry point
def run_sections(sections: Sequence[str], quick: bool, repeats: int) -> dict[str, Any]:
    """Run the chosen sections; the timing-heavy performance section always last."""
    results: dict[str, Any] = {"load_start": load_average(), "commit": _commit(), "quick": quick}
    engine.warm_up()
    if "work-precision" in sections:
        results["work_precision"] = work_precision(quick, repeats)
    if "stability" in sections:
        results["stability"] = stability(quick)
    if "performance" in sections:
        results["performance"] = performance(quick, max(repeats, 7) if not quick else 2)
    return results


def _parse_sections(values: list[str] | None) -> list[str]:
    if not values:
        return list(SECTIONS)
    chosen = []
    for value in values:
        for part in value.split(","):
            part = part.strip()
            if part not in SECTIONS:
                raise argparse.ArgumentTypeError(f"--only: unknown section {part!r} (use {', '.join(SECTIONS)})")
            chosen.append(part)
    return [s for s in SECTIONS if s in chosen]


def main(argv: list[str] | None = None) -> int:
    """``python -m drumsweep.bench [--quick] [--out docs/benchmarks.md] [--only SECTION]``."""
    parser = argparse.ArgumentParser(
        prog="drumsweep bench",
        description="Benchmarks: run time against error, the stability stress test, kernel performance. "
                    "Writes a markdown report with figures. Example: python -m drumsweep.bench --quick --out /tmp/b.md")
    parser.add_argument("--quick", action="store_true", help="small grids, < 1 minute (CI smoke)")
    parser.add_argument("--out", type=Path, default=None,
                        help="markdown report [default: docs/benchmarks.md for a full run, stdout with --only]")
    parser.add_argument("--figures", type=Path, default=None,
                        help="folder for bench_*.png [default: figures/ next to --out]")
    parser.add_argument("--only", action="append", metavar="SECTION",
                        help=f"run only these sections ({', '.join(SECTIONS)}; repeat or comma-separate)")
    parser.add_argument("--repeats", type=int, default=3, help="timing repeats, the minimum is reported [3]")
    parser.add_argument("--json", type=Path, default=None, help="also write the raw results as JSON")
    args = parser.parse_args(argv)
    try:
        sections = _parse_sections(args.only)
    except argparse.ArgumentTypeError as err:
        parser.error(str(err))
    if args.repeats < 1:
        parser.error("--repeats: must be at least 1")
    out = args.out
    if out is None and not args.only:
        out = Path("docs/benchmarks.md")
    figures = args.figures if args.figures is not None else (out.parent / "figures" if out is not None else None)

    started = time.perf_counter()
    results = run_sections(sections, args.quick, args.repeats)
    if figures is not None:
        figures.mkdir(parents=True, exist_ok=True)
        if "work_precision" in results:
            plot_work_precision(results["work_precision"], figures / "bench_work_precision.png")
        if "stability" in results:
            plot_stability(results["stability"], figures / "bench_stability.png")
        if "performance" in results:
            plot_performance(results["performance"], figures / "bench_performance.png")
    text = write_report(results, out, figures, args.quick, started)
    if args.json is not None:
        args.json.write_text(json.dumps(_jsonable(results), indent=1))
    if out is None:
        sys.stdout.write(text)
    else:
        log(f"wrote {out}" + (f" and {figures}/bench_*.png" if figures else ""))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
