"""Run time against error: error measures with a known answer over a grid of the numerical knobs.

The knobs are ``time.steps_per_contact`` (t_c / dt), ``contact.stiffness`` k_n and
``contact.tangential_damping`` gamma_s as a multiple of its resolved default 5 m_t / t_c; the
integrator is fixed (velocity Verlet with forces at the half-step velocity).  Cost is
``wall_time_s / simulated_time_s`` (the run's own kernel time per simulated second, minimum
over repeats).  The measures:

a. first turning point of one non-rotating particle in full sliding (Omega = 60 rad/s, from
   rest at phi = 0) against ``analytic.turning_angle_deg`` (eq. one_part3);
b. small-oscillation frequency (released at rest at phi0 + 2 deg) against
   ``analytic.small_oscillation_omega`` (eq. focus; R = 0.045 m);
c. Omega_c at mu_w = 0.9 (regime III) by bisection over ``drum.omega`` to 0.01 rad/s, against a
   converged DEM reference (large k_n, small dt) and against the rigid-contact stick-slip ODE
   ``analytic.rigid_critical_omega``;
d. 20 rotating particles: the time-averaged <phi> of a pile at Omega = 5 rad/s (averaged over
   seeds, against a converged reference, with the seed-to-seed scatter as the floor), and the
   outcome of the Omega = 30 rad/s case;
e. the restitution of one wall collision against the configured e_n.

Every sentence of the report that states a finding tests it on the measured numbers first.
"""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import analytic, engine
from ..outcome import oscillation
from ..scene import ResolvedScene, SceneError
from .common import (
    CENTRE_RADIUS,
    DEFAULT_SETTING,
    MANY_CHANGES,
    WALL_RADIUS,
    Setting,
    build,
    effective_steps,
    log,
    pareto_front,
    setting_of,
    timed_run,
)
from .markdown import FLAT, fmt, met, relative_spread, spread, table

#: Targets for the default settings.
TARGET_TURNING_DEG = 0.005
TARGET_FREQUENCY_REL = 2.0e-3
TARGET_OMEGA_C = 0.25  # the sweep's search tolerance [rad/s]
TARGET_RESTITUTION = 0.01
TARGET_COST_RATIO = 2.0

TURNING_FRICTIONS = (0.47, 0.55)
OSCILLATION_FRICTION = 0.47
OSCILLATION_OFFSET_DEG = 2.0
CRITICAL_FRICTION = 0.9
CRITICAL_TOLERANCE = 0.01  # bisection resolution of Omega_c [rad/s]
COLLISION_SPEED = 0.5  # [m/s]
PAPER_OMEGA_C = (15.2, 15.9)  # the paper's Omega_c at mu_w 0.9 [rad/s]


# =========================================================================== measures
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
    omega = oscillation(grid, np.interp(grid, t, phi)).omega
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
                   tolerance: float = CRITICAL_TOLERANCE, end: float = 5.0) -> dict[str, Any]:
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


def _refusal(setting: Setting, changes: dict[str, Any]) -> str:
    """Why the config check refuses ``setting`` for the 20 rotating particles ('' if it accepts it)."""
    try:
        build({**MANY_CHANGES, **changes, **setting.changes(rotating=True)})
    except SceneError as err:
        return str(err).split(";")[0]
    return ""


def measure_many(settings: Sequence[Setting], reference: Setting, seeds: Sequence[int], end: float,
                 omega: float = 5.0) -> dict[str, Any]:
    """(d) time-averaged <phi> (t >= 1 s) of 20 rotating particles, averaged over seeds."""
    rows = []
    for setting in [reference, *settings]:
        refusal = _refusal(setting, {"drum.omega": omega, "time.end": end})
        if refusal:
            rows.append({**setting.as_dict(), "refused": refusal, "mean_phi_deg": math.nan, "per_seed": [],
                         "scatter_deg": math.nan, "cost": math.nan, "reference": setting == reference})
            continue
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
        refusal = _refusal(setting, {"drum.omega": omega, "time.end": end})
        if refusal:
            rows.append({**setting.as_dict(), "refused": refusal, "reference": setting == reference, "per_seed": [],
                         "cost": math.nan})
            continue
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
    damping_factors = (0.1, 0.3, 3.0, 10.0) if not quick else (0.3,)
    cases += [(f"gamma_s x{f:g}", Setting(tangential_damping_factor=f), {}) for f in damping_factors]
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
                  ("k_n 1e6, gamma_s x10, gap 1e-6",
                   Setting(stiffness=1e6, tangential_damping_factor=10, steps_per_contact=100),
                   {"outcome.wall_gap_tolerance": 1e-6})]
    rows = []
    for name, setting, extra in cases:
        found = critical_omega(setting, extra)
        rows.append({"case": name, **found, "shift": found["omega_c"] - reference["omega_c"]})
    return rows


def measure(quick: bool, repeats: int) -> dict[str, Any]:
    """Every measure of the section on the quick or the full grid."""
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
    rigid = analytic.rigid_critical_omega(CRITICAL_FRICTION, radius=CENTRE_RADIUS, wall_radius=WALL_RADIUS)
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
    default = next((r for r in rows if setting_of(r).is_default), None)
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



# =========================================================================== findings
def _fit_inverse_stiffness(rows, key) -> float:
    """Median of error * k_n (for errors that scale as 1/k_n)."""
    values = [abs(r[key]) * r["stiffness"] for r in rows if math.isfinite(r.get(key, math.nan))]
    return float(np.median(values)) if values else math.nan


def _groups(rows, by: str, key: str = "error") -> dict[float, list[float]]:
    """Values of ``key`` per value of the knob ``by`` (rows with the default gamma_s only)."""
    out: dict[float, list[float]] = {}
    for r in rows:
        if r.get("tangential_damping_factor", 1.0) == 1.0 and math.isfinite(r.get(key, math.nan)):
            out.setdefault(r[by], []).append(abs(r[key]))
    return out


def dt_effect(rows, key: str = "error") -> float:
    """Largest relative spread of |``key``| over dt at one k_n (default gamma_s); nan if no k_n has two dt."""
    spreads = [relative_spread(v) for v in _groups(rows, "stiffness", key).values()]
    spreads = [s for s in spreads if math.isfinite(s)]
    return max(spreads) if spreads else math.nan


def stiffness_effect(rows, key: str = "error") -> float:
    """Largest relative spread of |``key``| over k_n at one t_c/dt (default gamma_s)."""
    spreads = [relative_spread(v) for v in _groups(rows, "steps_per_contact", key).values()]
    spreads = [s for s in spreads if math.isfinite(s)]
    return max(spreads) if spreads else math.nan


def _steps_range(rows) -> str:
    steps = sorted({r["steps_per_contact"] for r in rows})
    return f"t_c/{steps[0]:g} to t_c/{steps[-1]:g}" if steps else "-"


def _dt_sentence(rows, what: str, key: str = "error") -> str:
    """'dt does not matter for <what>' only if the measured spread over dt says so."""
    effect = dt_effect(rows, key)
    if not math.isfinite(effect):
        return f"One dt per k_n was measured, so the grid says nothing about the effect of dt on {what}."
    if effect <= FLAT:
        return (f"dt does not matter for {what}: at each k_n it changes by at most {100 * effect:.1f} % "
                f"from {_steps_range(rows)}.")
    return f"dt matters for {what}: at one k_n it changes by up to {100 * effect:.0f} % from {_steps_range(rows)}."


def _inverse_stiffness_sentence(rows, keys: Sequence[str], names: Sequence[str]) -> str:
    constants = [_fit_inverse_stiffness(rows, k) for k in keys]
    spreads = [relative_spread([abs(r[k]) * r["stiffness"] for r in rows if math.isfinite(r.get(k, math.nan))])
               for k in keys]
    text = " and ".join(f"{fmt(c, '.3g')} deg N/m ({n})" for c, n in zip(constants, names))
    worst = max((s for s in spreads if math.isfinite(s)), default=math.nan)
    if math.isfinite(worst) and worst <= FLAT:
        return (f"The error scales as 1/k_n: error x k_n = {text}, within {100 * worst:.1f} % over every "
                "setting of the grid.")
    return f"error x k_n has the medians {text}; over the grid it spreads by {fmt(100 * worst, '.0f')} %."


def _gamma_monotone(sens) -> bool | None:
    """Does Omega_c fall as gamma_s grows (over the gamma_s cases and the defaults)?"""
    points = sorted((1.0 if r["case"] == "defaults" else float(r["case"].split("x")[1]), r["omega_c"])
                    for r in sens if r["case"] == "defaults" or r["case"].startswith("gamma_s x"))
    if len(points) < 2:
        return None
    return all(b[1] <= a[1] for a, b in zip(points, points[1:]))


KNOBS = (("gamma_s", "gamma_s"), ("k_n ", "k_n"), ("e_n", "e_n"), ("steps/contact", "dt"))


def _knob_shifts(sens) -> dict[str, float]:
    """Largest |Omega_c - defaults| per knob moved alone."""
    base = next((r for r in sens if r["case"] == "defaults"), None)
    out = {}
    for prefix, name in KNOBS:
        rows = [r for r in sens if r["case"].startswith(prefix) and "gap" not in r["case"]]
        if rows and base is not None:
            out[name] = max(abs(r["omega_c"] - base["omega_c"]) for r in rows)
    return out


def _range_text(sens: list[dict[str, Any]], prefix: str) -> str:
    rows = [r for r in sens if r["case"].startswith(prefix) and "gap" not in r["case"]]
    base = next((r for r in sens if r["case"] == "defaults"), None)
    if not rows or base is None:
        return ""
    parts = ", ".join(f"{r['case']}: {r['omega_c'] - base['omega_c']:+.3f}" for r in rows)
    return f"({parts} rad/s against the defaults)"


# =========================================================================== report
def section(wp: dict[str, Any], figures: str | None) -> tuple[list[str], list[list[Any]]]:
    """The section's Markdown lines and its rows of the summary table."""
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
    lines += ["### (a) First turning point in full sliding", "",
              "One non-rotating particle from rest at phi = 0, Omega = 60 rad/s, against eq. one_part3 "
              f"({', '.join(f'mu_w {mu:g}: {analytic.turning_angle_deg(mu):.4f} deg' for mu in TURNING_FRICTIONS)}).",
              ""]
    lines += table(["setting", "t_c/dt", *[f"error mu_w {mu:g} [deg]" for mu in TURNING_FRICTIONS], "cost [s/s]",
                    "Pareto"],
                   [[setting_of(r).label, fmt(r["effective_steps"], ".1f"),
                     *[fmt(r[f"error_deg_{mu:g}"], "+.2e") for mu in TURNING_FRICTIONS], fmt(r["cost"], ".3g"),
                     "front" if any(r is f for f in s["front"]) else ""] for r in turning])
    keys = [f"error_deg_{mu:g}" for mu in TURNING_FRICTIONS]
    lines += [_inverse_stiffness_sentence(turning, keys, [f"mu_w {mu:g}" for mu in TURNING_FRICTIONS]) + " "
              + " ".join(_dt_sentence(turning, f"the error at mu_w {mu:g}", key)
                         for mu, key in zip(TURNING_FRICTIONS, keys)), ""]
    summary_rows.append(_summary_row("(a) turning point [deg]", TARGET_TURNING_DEG, s, ".2e"))

    # (b)
    freq = wp["frequency"]
    s = summarize(freq)
    bias = wp["frequency_ode_bias"]
    lines += ["### (b) Small-oscillation frequency", "",
              f"Released at rest at arctan(0.47) + {OSCILLATION_OFFSET_DEG:g} deg, Omega = 60 rad/s, against "
              f"eq. focus omega = sqrt(g/(R cos phi0)) = "
              f"{analytic.small_oscillation_omega(OSCILLATION_FRICTION, CENTRE_RADIUS):.4f} rad/s (R = 0.045 m). "
              f"The rigid ODE itself (eq. one_part1) at this {OSCILLATION_OFFSET_DEG:g} deg amplitude is "
              f"{bias:+.3e} off the small-amplitude formula (a finite-amplitude effect); "
              "'numerical' is the DEM against that ODE.", ""]
    lines += table(["setting", "t_c/dt", "relative error", "numerical part", "cost [s/s]", "simulated [s]", "stop"],
                   [[setting_of(r).label, fmt(r["effective_steps"], ".1f"), fmt(r["relative_error"], "+.3e"),
                     fmt(r["numerical_error"], ".2e"), fmt(r["cost"]), fmt(r["simulated_s"], ".3g"), r["stop"]]
                    for r in freq])
    lines += [_frequency_sentence(wp), ""]
    summary_rows.append(_summary_row("(b) frequency [relative]", TARGET_FREQUENCY_REL, s, ".2e"))

    # (c)
    ref = wp["critical_reference"]
    crit = [r for r in wp["critical"] if "error" in r]
    refused = [r for r in wp["critical"] if "refused" in r]
    s = summarize(crit, floor=0.005)
    lines += ["### (c) Omega_c at mu_w = 0.9 (regime III)", "",
              f"Bisection over `drum.omega` to {CRITICAL_TOLERANCE:g} rad/s (runs of 5 s; centrifugal = the outcome's "
              f"sustained criterion). Converged DEM reference ({Setting(**ref['setting']).label}): "
              f"Omega_c in [{ref['low']:.4f}, {ref['high']:.4f}] rad/s. Cost per simulated second: a 2 s run at "
              "16 rad/s (in wall contact throughout, early stop off); 'bisection' is the wall time of the whole "
              f"search. {len(refused)} grid points were refused by the config check (gamma_s too large for that dt) "
              "and are not shown.", ""]
    lines += table(["setting", "t_c/dt", "Omega_c bracket [rad/s]", "error [rad/s]", "cost [s/s]",
                    "bisection [runs, wall s]", "Pareto"],
                   [[setting_of(r).label, fmt(r["effective_steps"], ".1f"), f"{r['low']:.3f} - {r['high']:.3f}",
                     fmt(r["error"], ".3f"), fmt(r["cost"]), f"{r['runs']}, {r['bisection_wall_s']:.3f}",
                     "front" if any(r is f for f in s["front"]) else ""] for r in crit])
    summary_rows.append(_summary_row("(c) Omega_c [rad/s]", TARGET_OMEGA_C, s, ".3f"))
    lines += _omega_c_explanation(wp)

    # (d)
    many = wp["many"]
    rows = many["rows"]
    ref_row = rows[0]
    lines += ["### (d) Many particles", "",
              f"20 rotating particles, mu = 0.25, mu_w = 0.5, placed from seeds {many['seeds']} and settled, "
              f"Omega = {many['omega']:g} rad/s (a pile rocking at the bottom), "
              f"t_end = {many['end']:g} s, <phi> averaged over t >= 1 s and over the seeds. Reference: "
              f"{Setting(ref_row['steps_per_contact'], ref_row['stiffness']).label}, <phi> = "
              f"{ref_row['mean_phi_deg']:.3f} deg. The seed-to-seed scatter of one run's <phi> is "
              f"{fmt(many['scatter_deg'], '.2f')} deg, so a difference of two seed means below "
              f"~{fmt(many['floor_deg'], '.2f')} deg is noise, not discretisation error.", ""]
    lines += table(["setting", "<phi> [deg]", "per seed [deg]", "abs. error [deg]", "cost [s/s]"],
                   [[setting_of(r).label + (" (reference)" if r["reference"] else ""), fmt(r["mean_phi_deg"], ".3f"),
                     ", ".join(fmt(v, ".2f") for v in r["per_seed"]) or "refused by the config check",
                     fmt(r["error"], ".3f"), fmt(r["cost"])] for r in rows])
    s = summarize([r for r in rows if not r["reference"]])
    summary_rows.append(_summary_row("(d) 20 particles <phi> [deg]", many["floor_deg"], s, ".3f",
                                     note="target: below the seed floor"))
    ring = wp["ring"]
    rates = [x["orbit_rate"] for r in ring["rows"] for x in r["per_seed"] if math.isfinite(x["orbit_rate"])]
    stuck = WALL_RADIUS / CENTRE_RADIUS
    rate_text = (f"orbit rates / Omega from {min(rates):.2f} to {max(rates):.2f} over the settings and seeds (a "
                 f"particle stuck to the wall orbits at (D/2)/R = {stuck:.2f})" if rates else "no orbit rate")
    lines += [f"The Omega = {ring['omega']:g} rad/s case (same particles, t_end = {ring['end']:g} s, "
              f"seeds {ring['seeds']}): {rate_text}. The unwrapped <phi> of particles going round grows with "
              "time, so it is not compared; what a sweep uses -- the centrifugal flag -- is compared per seed "
              "with the reference:", ""]
    lines += table(["setting", "centrifugal per seed", "orbit rate per seed", "mean_phi_deg per seed",
                    "agrees with reference", "cost [s/s]"],
                   [[setting_of(r).label + (" (reference)" if r["reference"] else ""),
                     " ".join("C" if x["centrifugal"] else "-" for x in r["per_seed"]),
                     ", ".join(fmt(x["orbit_rate"], ".2f") for x in r["per_seed"]),
                     ", ".join(fmt(x["mean_phi_deg"], ".0f") for x in r["per_seed"]),
                     f"{r['agree']}/{len(r['per_seed'])}" if r["per_seed"] else "refused by the config check",
                     fmt(r["cost"])] for r in ring["rows"]])

    # (e)
    rest = wp["restitution"]
    s = summarize(rest)
    lines += ["### (e) Restitution of a wall collision", "",
              f"Head-on at {COLLISION_SPEED} m/s without gravity or friction, e_n = 0.9: rebound / impact speed. "
              "rms over 12 impacts: t_c/dt = s, s + 1/4, s + 1/2, s + 3/4 (the error oscillates with the fractional "
              "part of t_c/dt) times 3 start shifts of a third of a step. Cost: that of the (a) run with the same "
              "setting.", ""]
    lines += table(["setting", "t_c/dt", "measured e_n (mean)", "rms relative error", "worst", "cost [s/s]"],
                   [[setting_of(r).label, fmt(r["effective_steps"], ".1f"), fmt(r["restitution"], ".5f"),
                     fmt(r["error"], ".2e"), fmt(r["worst"], ".2e"), fmt(r["cost"])] for r in rest])
    lines += [_restitution_sentence(rest), ""]
    summary_rows.append(_summary_row("(e) restitution [relative]", TARGET_RESTITUTION, s, ".2e"))
    return lines, summary_rows


def _frequency_sentence(wp) -> str:
    freq = wp["frequency"]
    bias = abs(wp["frequency_ode_bias"])
    finite = [r for r in freq if math.isfinite(r["error"])]
    if not finite:
        return "No run gave a frequency."
    dominated = sum(r["numerical_error"] < bias for r in finite)
    by_kn = {kn: float(np.median(v)) for kn, v in _groups(freq, "stiffness", "numerical_error").items()}
    text = (f"The finite-amplitude offset of the ODE ({bias:.2e}) is larger than the numerical part in "
            f"{dominated} of {len(finite)} settings.")
    if len(by_kn) >= 2 and all(v > 0 for v in by_kn.values()):
        x = np.log(list(by_kn)), np.log(list(by_kn.values()))
        slope = float(np.polyfit(*x, 1)[0])
        text += (f" The numerical part (median over dt) scales as k_n^{slope:.2f} over k_n {min(by_kn):.0e} - "
                 f"{max(by_kn):.0e}.")
    return text + " " + _dt_sentence(freq, "the numerical part", "numerical_error")


def _restitution_constant(rows) -> float:
    """Median of rms restitution error x t_c/dt over t_c/dt >= 20 (the error is ~ C / (t_c/dt))."""
    values = [r["error"] * r["effective_steps"] for r in rows if r["effective_steps"] >= 19]
    return float(np.median(values)) if values else math.nan


def _restitution_sentence(rows) -> str:
    effect = stiffness_effect(rows)
    if not math.isfinite(effect):
        text = "One k_n per t_c/dt was measured, so the grid says nothing about the effect of k_n."
    elif effect <= FLAT:
        text = (f"The error depends on t_c/dt only: at each t_c/dt the k_n values agree within "
                f"{100 * effect:.1f} %.")
    else:
        text = f"At one t_c/dt the error changes by up to {100 * effect:.0f} % with k_n."
    scaled = [r["error"] * r["effective_steps"] for r in rows if r["effective_steps"] >= 19]
    if len(scaled) >= 2:
        text += (f" Over t_c/dt >= 20, error x t_c/dt = {_restitution_constant(rows):.2g} (median; spread "
                 f"{100 * relative_spread(scaled):.0f} %).")
    return text


def _summary_row(name, target, s, spec, note=""):
    d = s.get("default")
    if d is None:
        return [name, fmt(target, spec), "-", "-", "-", "-", "-", "-"]
    c = s["cheapest_same_error"]
    met_error = (d["error"] <= target) if (target is not None and math.isfinite(target)) else None
    ratio = s["cost_ratio"]
    return [name + (f" {note}" if note else ""), fmt(target, spec), fmt(d["error"], spec),
            "-" if met_error is None else met(met_error), fmt(d["cost"]),
            f"{setting_of(c).label}: {fmt(c['error'], spec)} at {fmt(c['cost'])}", fmt(ratio, ".2f"),
            met(ratio <= TARGET_COST_RATIO)]


def _omega_c_explanation(wp: dict[str, Any]) -> list[str]:
    ref = wp["critical_reference"]
    rigid = wp["rigid_omega_c"]
    top = analytic.omega_contact_over_top(CENTRE_RADIUS, WALL_RADIUS)
    stick = analytic.omega_stick_all_round(CRITICAL_FRICTION, CENTRE_RADIUS, WALL_RADIUS)
    sens = wp["omega_c_sensitivity"]
    lines = ["#### How Omega_c depends on gamma_s, k_n and e_n", ""]
    lines += table(["case (all else default)", "Omega_c bracket [rad/s]", "shift from converged [rad/s]"],
                   [[r["case"], f"{r['low']:.3f} - {r['high']:.3f}", fmt(r["shift"], "+.3f")] for r in sens])
    gap = ref["omega_c"] - rigid
    text = [
        f"Two analytic bounds bracket it: contact over the top for a particle stuck to the wall needs "
        f"(Omega D/2)^2 / R >= g, Omega >= {top:.2f} rad/s; sticking all the way round needs "
        f"(Omega D/2)^2 / R >= g sqrt(1 + 1/mu_w^2), Omega >= {stick:.2f} rad/s. In between, the particle rides "
        "stuck from the bottom, slips back where g sin phi > mu_w (v^2/R + g cos phi), loses speed while it slips "
        "and loses contact near the top if it has slowed below sqrt(g R). Integrating that rigid-contact stick-slip "
        "motion (`analytic.rigid_critical_omega`: exact Coulomb sticking, no overlap, no bounce) gives "
        f"**Omega_c = {rigid:.3f} rad/s**. The converged DEM reference, {ref['omega_c']:.3f} rad/s, is "
        f"{abs(gap):.3f} rad/s {'below' if gap < 0 else 'above'} it."]
    tight = [r for r in sens if "1e-6" in r["case"]]
    if tight:
        closest = min(tight, key=lambda r: abs(r["omega_c"] - rigid))
        text.append(f"With a wall gap tolerance of 1e-6 m instead of 1e-4 m the DEM gives {closest['omega_c']:.3f} "
                    f"rad/s ({closest['case']}), {abs(closest['omega_c'] - rigid):.3f} rad/s from the rigid value"
                    + (": the centrifugal criterion counts a particle as on the wall while its gap is below the "
                       "tolerance, so a small lift-off at the top still counts." if
                       abs(closest["omega_c"] - rigid) < abs(gap) else "."))
    low, high = PAPER_OMEGA_C
    text.append(f"The rigid value lies {'inside' if low <= rigid <= high else 'outside'} the paper's "
                f"{low:g}-{high:g} rad/s.")
    lines += [" ".join(text), ""]
    shifts = _knob_shifts(sens)
    if shifts:
        order = sorted(shifts, key=shifts.get, reverse=True)
        parts = [f"Moving one knob at a time over the table's range, the largest shift of Omega_c comes from "
                 f"{order[0]} ({shifts[order[0]]:.3f} rad/s), then " + ", ".join(
                     f"{k} ({shifts[k]:.3f})" for k in order[1:]) + "." if len(order) > 1 else
                 f"Only {order[0]} was moved ({shifts[order[0]]:.3f} rad/s)."]
        monotone = _gamma_monotone(sens)
        if monotone is not None:
            parts.append(("Omega_c falls as gamma_s grows " if monotone else "Omega_c is not monotone in gamma_s ")
                         + _range_text(sens, "gamma_s") + ": the viscous law has no true static friction, a "
                         "'stuck' particle creeps backwards at v = F_t / gamma_s.")
        for prefix, name in KNOBS[1:]:
            if name in shifts:
                within = shifts[name] <= CRITICAL_TOLERANCE * (1 + 1e-9)
                parts.append(f"{name}: " + (f"no shift beyond the {CRITICAL_TOLERANCE:g} rad/s bisection "
                                            "resolution " if within else "") + _range_text(sens, prefix) + ".")
        if "k_n" in shifts:
            parts.append("The default gamma_s = 5 m_t / t_c grows as sqrt(k_n), so a k_n case moves gamma_s too.")
        lines += [" ".join(parts), ""]
    return lines


def summary_lines(wp: dict[str, Any], summary_rows: list[list[Any]]) -> list[str]:
    """The summary table of the defaults and the joint comparison of settings."""
    lines = ["## Summary: the default settings (t_c/50, k_n 1e4 N/m, gamma_s = 5 m_t/t_c)", ""]
    lines += table(["measure", "target", "default error", "error target", "default cost [s/s]",
                    "cheapest setting with the same error", "cost ratio", "<= 2x"], summary_rows)
    lines += ["'Cost ratio' is the defaults' cost over that of the cheapest grid setting whose error on this "
              "measure is no worse than the defaults'. " + _cheapest_sentence(wp) + " One setting has to serve "
              "every measure at once:", ""]
    return lines + _joint_lines(joint_settings(wp))


def _cheapest_sentence(wp) -> str:
    parts, coarser = [], 0
    for name, rows, floor in (("(a)", wp["turning"], 0.0), ("(b)", wp["frequency"], 0.0),
                              ("(c)", [r for r in wp["critical"] if "error" in r], 0.005),
                              ("(e)", wp["restitution"], 0.0)):
        s = summarize(rows, floor)
        c = s.get("cheapest_same_error")
        if c is None:
            continue
        parts.append(f"{name} t_c/{c['steps_per_contact']:g}")
        coarser += c["steps_per_contact"] < DEFAULT_SETTING.steps_per_contact
    if not parts:
        return ""
    return (f"The cheapest setting with the defaults' error is at {', '.join(parts)}: {coarser} of {len(parts)} "
            "one-particle measures reach it at a coarser dt than the default "
            f"t_c/{DEFAULT_SETTING.steps_per_contact:g}.")


def joint_settings(wp: dict[str, Any]) -> dict[str, Any]:
    """Settings (gamma_s default) measured on every one-particle measure: which meet all targets at once."""
    def key(r):
        return (r["steps_per_contact"], r["stiffness"])

    tables = {name: {key(r): r for r in wp[name] if r.get("tangential_damping_factor", 1.0) == 1.0 and "error" in r}
              for name in ("turning", "frequency", "critical", "restitution")}
    keys = set.intersection(*(set(t) for t in tables.values()))
    rows = []
    for kk in keys:
        row = {"steps_per_contact": kk[0], "stiffness": kk[1], "cost": tables["turning"][kk]["cost"]}
        for name in tables:
            row[name] = tables[name][kk]["error"]
        rows.append(row)
    targets = {"turning": TARGET_TURNING_DEG, "frequency": TARGET_FREQUENCY_REL, "critical": TARGET_OMEGA_C,
               "restitution": TARGET_RESTITUTION}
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


def _joint_lines(joint: dict[str, Any]) -> list[str]:
    lines = []
    default = joint.get("default")
    meet = joint.get("cheapest_meeting_targets")
    match = joint.get("cheapest_matching_default")

    def text(r):
        return (f"{Setting(r['steps_per_contact'], r['stiffness']).label} (cost {fmt(r['cost'])} s/s; errors "
                f"{r['turning']:.2e} deg, {r['frequency']:.2e}, {r['critical']:.3f} rad/s, {r['restitution']:.2e})")

    if default is not None:
        lines.append(f"- Jointly, over the settings measured on (a), (b), (c) and (e) with the default gamma_s: the "
                     f"defaults are {text(default)}.")
        if match is not None:
            ratio = default["cost"] / match["cost"]
            lines.append(f"- Cheapest setting at least as accurate as the defaults on all four: {text(match)}; the "
                         f"defaults cost {ratio:.2f}x that ({met(ratio <= TARGET_COST_RATIO)} within 2x).")
    if meet is not None:
        ratio = default["cost"] / meet["cost"] if default is not None else math.nan
        lines.append(f"- Cheapest setting meeting every target at once ({TARGET_TURNING_DEG:g} deg, "
                     f"{100 * TARGET_FREQUENCY_REL:g} %, {TARGET_OMEGA_C:g} rad/s, e_n to "
                     f"{100 * TARGET_RESTITUTION:g} %): {text(meet)}; the defaults cost {ratio:.1f}x that.")
    return lines + [""] if lines else []


def _first_steps(rows, level: float) -> str:
    """Smallest steps per contact whose restitution error is below ``level`` for every k_n."""
    steps = sorted({r["steps_per_contact"] for r in rows})
    for s_ in steps:
        if all(r["error"] <= level for r in rows if r["steps_per_contact"] >= s_):
            return f"{s_:g}"
    return "none on the grid"


def _cost_exponents(rows) -> tuple[float, float] | None:
    """Least-squares exponents (a, b) of cost ~ (t_c/dt)^a k_n^b over t_c/dt >= 20 (above the fixed cost)."""
    sel = [r for r in rows if r["steps_per_contact"] >= 20 and r["cost"] > 0 and math.isfinite(r["cost"])]
    if len(sel) < 3 or len({r["stiffness"] for r in sel}) < 2 or len({r["steps_per_contact"] for r in sel}) < 2:
        return None
    a = np.c_[np.log([r["effective_steps"] for r in sel]), np.log([r["stiffness"] for r in sel]), np.ones(len(sel))]
    coef = np.linalg.lstsq(a, np.log([r["cost"] for r in sel]), rcond=None)[0]
    return float(coef[0]), float(coef[1])


def _tangential_floor() -> str:
    """The smallest t_c/dt the config check accepts per unit gamma_s factor, for one particle and a pile."""
    parts = []
    for name, changes in (("one non-rotating particle", {}),
                          ("a packed pile of rotating particles with mu > 0",
                           {**MANY_CHANGES, "particles.count": 28})):
        scene = build(changes)
        ratio = scene.limits["contact_time_min"] / scene.limits["dt_stability_tangential"]
        parts.append(f"{ratio:.2g} x the gamma_s factor for {name}")
    return ", ".join(parts)


def guidance(wp: dict[str, Any]) -> list[str]:
    """How to pick dt and k_n: each statement from the numbers above."""
    turning = wp["turning"]
    c47 = _fit_inverse_stiffness(turning, "error_deg_0.47")
    c55 = _fit_inverse_stiffness(turning, "error_deg_0.55")
    sens = {r["case"]: r for r in wp["omega_c_sensitivity"]}
    base = sens.get("defaults")
    freq_worst = max((r["error"] for r in wp["frequency"]), default=math.nan)
    c_rest = _restitution_constant(wp["restitution"])
    floor_cost = min((r["cost"] for r in turning), default=math.nan)
    dt_a = dt_effect(turning, "error_deg_0.55")
    lines = ["## How to pick dt and k_n for a target error", ""]
    lines.append(
        f"- **One-particle angles.** Turning-point error ~ {c47:.3g} deg N/m / k_n at mu_w 0.47 and "
        f"{c55:.3g} deg N/m / k_n at mu_w 0.55"
        + (f", within {100 * dt_a:.1f} % at every dt" if math.isfinite(dt_a) and dt_a <= FLAT else
           (f", changing by up to {100 * dt_a:.0f} % with dt" if math.isfinite(dt_a) else ""))
        + f": for {TARGET_TURNING_DEG:g} deg take k_n >= {c55 / TARGET_TURNING_DEG:.0f} N/m, for 0.001 deg "
        f"k_n >= {c55 / 1e-3:.0f} N/m. The frequency error is at most {freq_worst:.2e} over the grid (target "
        f"{TARGET_FREQUENCY_REL:g}).")
    monotone = _gamma_monotone(wp["omega_c_sensitivity"])
    lines.append(
        "- **Omega_c and gamma_s.** With the defaults Omega_c is "
        + (f"{base['shift']:+.3f} rad/s off the converged value" if base else "not measured")
        + ("; it falls as gamma_s grows" if monotone else "" if monotone is None else
           "; it is not monotone in gamma_s")
        + " (sensitivity table). gamma_s is bounded by the tangential stability limit: the config check refuses "
        f"t_c/dt below {_tangential_floor()}.")
    dt_c = [r for r in wp["critical"]
            if "error" in r and r["tangential_damping_factor"] == 1.0 and r["stiffness"] == 1e4]
    dt_c_spread = spread([r["omega_c"] for r in dt_c])
    lines.append(
        f"- **Collisions and dt.** The rms restitution error of a wall impact is ~ {c_rest:.2g} / (t_c/dt) "
        f"(fit over t_c/dt >= 20); on the grid, e_n to 1 % first holds at t_c/dt = "
        f"{_first_steps(wp['restitution'], 0.01)} and to 0.1 % at t_c/dt = {_first_steps(wp['restitution'], 0.001)} "
        "(for every k_n)."
        + (f" Omega_c at k_n 1e4 and the default gamma_s spans {dt_c_spread:.3f} rad/s over "
           f"{_steps_range(dt_c)}" + (f", within the {CRITICAL_TOLERANCE:g} rad/s bisection resolution."
                                      if dt_c_spread <= CRITICAL_TOLERANCE * (1 + 1e-9) else ".")
           if math.isfinite(dt_c_spread) else ""))
    exponents = _cost_exponents(turning)
    lines.append(
        "- **Cost** "
        + (f"~ (t_c/dt)^{exponents[0]:.2f} x k_n^{exponents[1]:.2f} per simulated second (fit over t_c/dt >= 20), "
           if exponents else "")
        + f"with a floor of ~{1e3 * floor_cost:.2f} ms per simulated second at the coarsest setting.")
    many = wp["many"]
    by_stiffness: dict[float, list[float]] = {}
    for r in many["rows"]:
        if not r["reference"] and r["tangential_damping_factor"] == 1.0 and math.isfinite(r["mean_phi_deg"]):
            by_stiffness.setdefault(r["stiffness"], []).append(r["mean_phi_deg"])
    ref = many["rows"][0]
    stiff_text = ", ".join(f"k_n {kn:.0e}: {np.mean(v):.2f} deg" for kn, v in sorted(by_stiffness.items()))
    within = max((spread(v) for v in by_stiffness.values() if len(v) > 1), default=math.nan)
    between = spread([float(np.mean(v)) for v in by_stiffness.values()])
    text = (f"- **Many particles.** The pile's <phi> at Omega = {many['omega']:g} rad/s is {stiff_text} (mean over "
            f"dt), reference {ref['mean_phi_deg']:.2f} deg at k_n {ref['stiffness']:.0e}.")
    if math.isfinite(within):
        text += f" Between dt values at one k_n it spreads by up to {within:.2f} deg"
        text += (f", between k_n by {between:.2f} deg" if math.isfinite(between) else "")
        text += f"; the seed scatter of one run is {fmt(many['scatter_deg'], '.2f')} deg."
        if math.isfinite(between) and between > within:
            text += " k_n moves it more than dt does."
    lines += [text, ""]
    return lines


def recommendations(wp: dict[str, Any]) -> list[str]:
    """Open trade-offs of the defaults that the measurements show."""
    joint = joint_settings(wp)
    meet, default = joint.get("cheapest_meeting_targets"), joint.get("default")
    if meet is None or default is None or default["cost"] / meet["cost"] <= 1.5:
        return []
    return [f"- **Defaults.** One-particle sweeps (Omega_c searches) would run {default['cost'] / meet['cost']:.1f}x "
            f"faster at {Setting(meet['steps_per_contact'], meet['stiffness']).label}, which meets every target of "
            f"this page (restitution error {meet['restitution']:.1e}); the default t_c/"
            f"{DEFAULT_SETTING.steps_per_contact:g} buys restitution to {default['restitution']:.1e}. Set "
            f"`time.steps_per_contact: {meet['steps_per_contact']:g}` in a one-particle sweep to take the saving "
            "(it changes run ids, so old results would be recomputed)."]


# =========================================================================== figure
def _front_line(ax, rows, floor=0.0):
    summary = summarize(rows, floor)
    front = summary["front"]
    if front:
        ax.step([r["cost"] for r in front], [max(r["error"], floor) for r in front], where="post", color="k",
                lw=1.2, label="Pareto front")
    return summary


def plot(results: dict[str, Any], path: Path) -> None:
    """Error against cost per measure, with the Omega_c sensitivity as the last panel."""
    from matplotlib.colors import LogNorm

    from .markdown import new_figure, save_figure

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
         1e-5, TARGET_RESTITUTION),
    ]
    fig, axes = new_figure((17, 10), 2, 3)
    norm = LogNorm(1e3, 1e7)
    sc = None
    for ax, (title, rows, ylabel, floor, target) in zip(axes.flat, panels):
        rows = [r for r in rows if math.isfinite(r.get("error", math.nan))]
        if not rows:
            ax.set_visible(False)
            continue
        costs = np.array([r["cost"] for r in rows])
        errors = np.array([max(r["error"], floor) for r in rows])
        steps = np.array([r["steps_per_contact"] for r in rows])
        sizes = 12 + 14 * np.log2(steps / steps.min() + 1)
        damping_factor = np.array([r.get("tangential_damping_factor", 1.0) for r in rows])
        markers = {0.3: "v", 1.0: "o", 3.0: "^", 10.0: "s"}
        for factor in sorted(set(damping_factor)):
            sel = damping_factor == factor
            sc = ax.scatter(costs[sel], errors[sel], c=[r["stiffness"] for r, s in zip(rows, sel) if s], s=sizes[sel],
                            cmap="viridis", norm=norm, marker=markers.get(factor, "o"), alpha=0.8,
                            label=f"gamma_s x{factor:g}" if len(set(damping_factor)) > 1 else None, edgecolors="none")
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
    ax.axvspan(*PAPER_OMEGA_C, color="orange", alpha=0.15, label=f"paper {PAPER_OMEGA_C[0]:g}-{PAPER_OMEGA_C[1]:g}")
    lo = min(r["omega_c"] for r in sens) - 0.1
    hi = max(r["omega_c"] for r in sens) + 0.1
    ax.set_xlim(lo, hi)
    ax.set_xlabel("Omega_c at mu_w 0.9 [rad/s]")
    ax.set_title("Omega_c sensitivity (one knob at a time)", fontsize=10)
    ax.tick_params(axis="y", labelsize=7)
    ax.legend(fontsize=7, loc="lower right")
    if sc is not None:
        fig.colorbar(sc, ax=axes, shrink=0.6, label="k_n [N/m] (marker size ~ log steps per contact)")
    fig.suptitle("Error against wall time per simulated second (every point a real run; min of repeats)")
    save_figure(fig, path, dpi=100)
