"""Stability stress test: a grid over dt, k_n, e_n, gamma_s and Omega for one particle (both
kinds) and for 28 rotating particles packed and settled in the drum, and the measured
stability limit against the predicted one.

Every combination is refused by ``scene.resolve`` (``SceneError``), or run and flagged failed
by the kernel's guard, or run ok -- and then its trajectory is checked (finite, every centre
inside the drum) and its error on a known answer reported.  Combinations beyond the limit are
also forced through (``common.force_dt``, bypassing the config check) to see what the guard
does with them.  The measured stability limit (smallest dt at which a real run fails) is
compared with the predicted one (``limits['dt_stability_*']``).  The chatter of a packed pile
beyond the tangential limit is measured by :mod:`drumsweep.bench.chatter`.
"""
from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import analytic, engine
from ..scene import ResolvedScene, SceneError
from . import chatter
from .common import CENTRE_RADIUS, DEFAULT_STIFFNESS, WALL_RADIUS, build, default_tangential_damping, force_dt, log
from .markdown import error_text, fmt, table

#: The stress grid: full and quick.
ONE_PARTICLE_GRID = {
    False: {"stiffness": (1e3, 1e4, 1e5, 1e6, 1e7), "restitution": (0.1, 0.5, 1.0), "damping_factor": (0.01, 1.0, 10.0),
            "omega": (0.0, 20.0, 60.0, 200.0), "rotating": (False, True)},
    True: {"stiffness": (1e4, 1e7), "restitution": (0.5,), "damping_factor": (1.0,), "omega": (20.0, 200.0),
           "rotating": (False,)},
}
PILE_GRID = {
    False: {"stiffness": (1e3, 1e5, 1e7), "restitution": (0.1, 1.0), "damping_factor": (0.01, 1.0, 10.0),
            "omega": (20.0, 200.0)},
    True: {"stiffness": (1e4,), "restitution": (0.5,), "damping_factor": (1.0,), "omega": (20.0,)},
}
PILE_COUNT = 28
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


def _dt_steps(quick: bool) -> tuple[tuple[int, ...], tuple[float, ...]]:
    """Steps per contact within the limit and multiples of the limit beyond it."""
    return ((200, 10), (1.2,)) if quick else ((200, 50, 10, 3), (1.2, 3.0))


def _dt_variants(quick: bool) -> list[tuple[str, Any]]:
    steps, beyond = _dt_steps(quick)
    return [(f"t_c/{s}", ("steps", s)) for s in steps] + [(f"{f:g}x limit", ("beyond", f)) for f in beyond]

def _stress_scene(changes: dict[str, Any], variant, stiffness: float, restitution: float,
                  tangential_damping_factor: float,
                  rotating: bool) -> tuple[ResolvedScene | None, str, ResolvedScene | None]:
    """(scene as the config check resolves it or None, refusal text, forced scene beyond the limit)."""
    gamma_s = (None if tangential_damping_factor == 1.0
               else tangential_damping_factor * default_tangential_damping(stiffness, rotating, restitution))
    base = {**changes, "contact.stiffness": stiffness, "contact.restitution": restitution,
            "contact.tangential_damping": gamma_s, "particles.rotating": rotating}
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
    grid = ONE_PARTICLE_GRID[quick]
    rows = []
    for rotating in grid["rotating"]:
        for omega in grid["omega"]:
            changes, error_name, end = ONE_PARTICLE_CASES[(rotating, omega)]
            changes = {**changes, "drum.omega": omega, "time.end": end}
            for stiffness in grid["stiffness"]:
                for restitution in grid["restitution"]:
                    for factor in grid["damping_factor"]:
                        for label, variant in _dt_variants(quick):
                            rows.extend(_stress_run(changes, variant, label, stiffness, restitution, factor, rotating,
                                                    omega, 1, error_name))
    return rows


def _stress_run(changes, variant, label, stiffness, restitution, damping_factor, rotating, omega, count, error_name,
                start=None) -> list[dict[str, Any]]:
    common = {"count": count, "rotating": rotating, "omega": omega, "stiffness": stiffness,
              "restitution": restitution, "tangential_damping_factor": damping_factor,
              "dt_label": label, "error_name": error_name}
    try:
        scene, refusal, forced = _stress_scene(changes, variant, stiffness, restitution, damping_factor, rotating)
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
           "dt_over_limit": scene.dt / min(scene.limits["dt_stability_normal"],
                                           scene.limits["dt_stability_tangential"]),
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


def stress_pile(quick: bool, count: int = PILE_COUNT) -> list[dict[str, Any]]:
    """28 rotating particles packed and settled (once per material, ``_settling_scene``), then stressed."""
    grid = PILE_GRID[quick]
    rows = []
    for stiffness in grid["stiffness"]:
        for restitution in grid["restitution"]:
            for factor in grid["damping_factor"]:
                gamma_s = None if factor == 1.0 else factor * default_tangential_damping(stiffness, True, restitution)
                material = {"particles.count": count, "particles.rotating": True, "contact.friction": 0.25,
                            "contact.wall_friction": 0.5, "contact.stiffness": stiffness,
                            "contact.restitution": restitution, "contact.tangential_damping": gamma_s}
                settled = engine.start_state(_settling_scene(material))
                for omega in grid["omega"]:
                    changes = {"particles.count": count, "contact.friction": 0.25, "contact.wall_friction": 0.5,
                               "drum.omega": omega, "time.end": 0.1}
                    group = []
                    for label, variant in _dt_variants(quick):
                        group.extend(_stress_run(changes, variant, label, stiffness, restitution, factor, True, omega,
                                                 count, "mean <phi> vs t_c/200 [deg]", start=settled))
                    finest = next((r["mean_phi"] for r in group if r.get("dt_label") == "t_c/200"
                                   and r.get("mean_phi") is not None), None)
                    for row in group:
                        series = row.pop("mean_phi", None)
                        if finest is not None and series is not None and row.get("status") == "ok":
                            row["error"] = float(np.degrees(abs(series.mean() - finest.mean())))
                    rows.extend(group)
    return rows


def _settling_scene(material: dict[str, Any]) -> ResolvedScene:
    """The scene a pile of ``material`` settles in: at t_c/50, or at t_c/200 where the config check
    refuses t_c/50 (a gamma_s of 10x the default beyond the packed-bed tangential limit)."""
    try:
        return build({**material, "time.steps_per_contact": 50.0})
    except SceneError:
        return build({**material, "time.steps_per_contact": 200.0})


@dataclasses.dataclass
class LimitCase:
    name: str
    changes: dict[str, Any]
    tangential_damping_factor: float = 1.0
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
    factor = case.tangential_damping_factor
    gamma_s = None if factor == 1.0 else factor * default_tangential_damping(stiffness, rotating, restitution)
    scene = build({**case.changes, "contact.tangential_damping": gamma_s, "time.end": case.end,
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


def measure(quick: bool) -> dict[str, Any]:
    """The stress grid, the measured limits and the chatter table."""
    began = time.perf_counter()
    log("stability: one-particle grid")
    one = stress_one_particle(quick)
    log("stability: 28 packed particles")
    pile = stress_pile(quick)
    log("stability: measured limits")
    limits = [measured_limit(case, quick) for case in limit_cases(quick)]
    log("stability: chatter of a packed pile")
    chatter_rows = chatter.measure(quick)
    return {"one": one, "pile": pile, "limits": limits, "chatter": chatter_rows, "quick": quick,
            "seconds": time.perf_counter() - began}


# =========================================================================== report
def _setting_stress(r: dict[str, Any]) -> str:
    return (f"k_n {r['stiffness']:.0e}, e_n {r['restitution']:g}, gamma_s x{r['tangential_damping_factor']:g}, "
            f"{r['dt_label']}")


def _values(values) -> str:
    return "{" + ", ".join(f"{v:g}" for v in values) + "}"


def _grid_text(quick: bool) -> str:
    """The stress grid as measured (from the grid constants, not fixed text)."""
    one, pile = ONE_PARTICLE_GRID[quick], PILE_GRID[quick]
    steps, beyond = _dt_steps(quick)
    dts = ", ".join([f"t_c/{s}" for s in steps] + [f"{f:g}x the limit" for f in beyond])
    kinds = " and ".join("rotating" if r else "non-rotating" for r in one["rotating"])
    return (f"One particle ({kinds}) x Omega {_values(one['omega'])} rad/s x k_n {_values(one['stiffness'])} N/m x "
            f"e_n {_values(one['restitution'])} x gamma_s {_values(one['damping_factor'])} x default x dt {{{dts}}}; "
            f"{PILE_COUNT} rotating particles packed and settled (mu 0.25, mu_w 0.5) x Omega {_values(pile['omega'])} "
            f"x k_n {_values(pile['stiffness'])} x e_n {_values(pile['restitution'])} x gamma_s "
            f"{_values(pile['damping_factor'])} x default and the same dt.")


def section(st: dict[str, Any], figures: str | None) -> list[str]:
    """The section's Markdown lines."""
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
        _grid_text(st.get("quick", False)) + " Known answers of the one-particle cases: Omega 0 "
        "non-rotating, mu_w 0.1, released at 40 deg: first minimum against the sliding ODE; Omega 0 rotating, mu_w "
        "0.47: rolls without slipping back to -40 deg; Omega 20, mu_w 0.9: rides stuck at (D/2)/R x Omega; Omega "
        "60 and 200, mu_w 0.47: first turning point against eq. one_part3 ('none found' = the answer is not there "
        f"at all). The {PILE_COUNT}-particle error is the difference of the time-averaged <phi> over 0.1 s from the "
        "t_c/200 run of the same physics and the same settled start; colliding particles are chaotic, so part of it "
        "is divergence of trajectories, not discretisation error.", ""]
    if figures:
        lines += [f"![stability]({figures}/bench_stability.png)", ""]
    counts: dict[tuple[str, bool], int] = {}
    for r in rows:
        key = (r["klass"], bool(r.get("forced")))
        counts[key] = counts.get(key, 0) + 1
    lines += table(["class", "forced beyond the limit", "runs"],
                    [[k_, fmt(f), n] for (k_, f), n in sorted(counts.items())])
    lines += ["Each dt beyond the limit appears twice: once refused by the config check, once forced.", ""]
    bad = [r for r in rows if r["klass"] in ("SILENT-BAD", "FLAGGED-BUT-CLAIMS", "ACCEPTED-BEYOND")]
    lines += [f"**Silent failures: {sum(r['klass'] == 'SILENT-BAD' for r in rows)}** (status ok but a non-finite "
              "state or a centre outside the drum); **failed runs that still claim a result: "
              f"{sum(r['klass'] == 'FLAGGED-BUT-CLAIMS' for r in rows)}**; dt beyond the limit accepted by the "
              f"config check: {sum(r['klass'] == 'ACCEPTED-BEYOND' for r in rows)}.", ""]
    if bad:
        lines += table(["N", "Omega", "k_n", "e_n", "gamma_s x", "dt", "class", "reason"],
                        [[r["count"], fmt(r["omega"]), fmt(r["stiffness"], ".0e"), fmt(r["restitution"]),
                          fmt(r["tangential_damping_factor"]), r["dt_label"], r["klass"], r.get("reason", "")[:80]]
                         for r in bad[:30]])
    # ok runs within the limit: bounded error
    accepted = [r for r in rows if r["klass"] == "ok" and not r.get("forced")]
    groups: dict[tuple, list] = {}
    for r in accepted:
        groups.setdefault((r["count"], r["rotating"], r["omega"], r["error_name"]), []).append(r)
    lines += ["Runs the config check accepts and that ran ok: worst error and worst overlap / speed per case "
              "(over every k_n, e_n, gamma_s and dt; and over gamma_s >= the default only -- gamma_s x0.01 cannot "
              "hold a particle stuck, a modelling, not a numerical, error):", ""]
    cells = []
    for (count, rotating, omega, name), sel in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2])):
        def worst_of(subset):
            finite = [r for r in subset if not math.isnan(r.get("error", math.nan))]
            return max(finite, key=lambda r: r["error"]) if finite else None
        worst = worst_of(sel)
        worst_stiff = worst_of([r for r in sel if r["tangential_damping_factor"] >= 1.0])
        cells.append([count, "yes" if rotating else "no", fmt(omega), len(sel), name or "- (bounds only)",
                      error_text(worst["error"]) if worst else "-", _setting_stress(worst) if worst else "-",
                      error_text(worst_stiff["error"]) if worst_stiff else "-",
                      _setting_stress(worst_stiff) if worst_stiff else "-",
                      fmt(max(r["overlap_r"] for r in sel), ".3f"), fmt(max(r["speed_ratio"] for r in sel), ".3f")])
    lines += table(["N", "rotating", "Omega", "runs", "error measure", "worst error", "at",
                     "worst, gamma_s >= default", "at", "max overlap / r", "max speed / bound"], cells)
    flagged = [r for r in rows if r["klass"] == "flagged" and not r.get("forced")]
    if flagged:
        soft = sum(1 for r in flagged if r.get("max_overlap_impact_r", 0) > 0.5)
        lines += [f"Runs accepted by the config check and flagged failed: {len(flagged)}, of which {soft} have an "
                  "impact overlap v sqrt(m_eff/k_n) above r/2 at the largest physical speed (too soft for that drum "
                  "speed: a physical, not a numerical failure, which the overlap guard rightly reports):", ""]
        lines += table(["N", "rotating", "Omega", "k_n", "e_n", "gamma_s x", "dt", "impact overlap / r", "reason"],
                        [[r["count"], fmt(r["rotating"]), fmt(r["omega"]), fmt(r["stiffness"], ".0e"),
                          fmt(r["restitution"]), fmt(r["tangential_damping_factor"]), r["dt_label"],
                          fmt(r.get("max_overlap_impact_r"), ".2f"), r.get("reason", "")[:70]] for r in flagged[:25]])
        if len(flagged) > 25:
            lines += [f"... and {len(flagged) - 25} more.", ""]
    forced = [r for r in rows if r.get("forced")]
    forced_ok = [r for r in forced if r["klass"] == "ok"]
    lines += [f"Forced beyond the limit: {len(forced)} runs, {len(forced) - len(forced_ok)} flagged failed, "
              f"**{len(forced_ok)} ran to the end with status ok**"
              + (" -- finite and inside the drum, so no silent escape, but run at a dt the config check refuses"
                 if not any(r["klass"] == "SILENT-BAD" for r in forced) else "")
              + ". Per case:", ""]
    fgroups: dict[tuple, list] = {}
    for r in forced:
        fgroups.setdefault((r["count"], r["rotating"], r["omega"], r["dt_label"], r["error_name"]), []).append(r)
    cells = []
    for (count, rotating, omega, label, name), sel in sorted(fgroups.items(), key=lambda kv: kv[0][:4]):
        oks = [r for r in sel if r["klass"] == "ok"]
        errors = [r["error"] for r in oks if not math.isnan(r.get("error", math.nan))]
        cells.append([count, fmt(rotating), fmt(omega), label, len(sel), len(sel) - len(oks), len(oks),
                      name or "-", error_text(max(errors)) if errors else "-",
                      fmt(max((r["overlap_r"] for r in oks), default=math.nan), ".3f")])
    lines += table(["N", "rotating", "Omega", "dt", "runs", "flagged", "ok", "error measure", "worst error of the ok",
                     "max overlap / r"], cells)

    lines += ["### Measured against predicted stability limit", "",
              "Predicted: `limits['dt_stability_normal']` / `['dt_stability_tangential']` (spectral radius of one "
              "integrator step for the fastest normal (spring-dashpot) and tangential (viscous) mode of the most-"
              "contacted particle the scene can have: the wall alone for one particle, a ring particle (wall + 2 "
              "neighbours) for N = 2, 3, a packed-bed particle (6 neighbours: 6 k_n/m, 30 gamma_s/m for rotating "
              "spheres) for N >= 4; see `scene.contact_modes`); the smaller governs. Measured: dt / predicted scanned "
              "from 0.5 to 4 on a geometric grid with "
              "real runs (forced past the config check), the first failure bisected to ~1 %. A one-sided contact "
              "(the particle can leave the wall) cuts the linear blow-up off, so between the first failure and "
              "'every probe above fails' some runs survive -- with wrong physics.", ""]
    lines += table(["case", "governs", "predicted dt [s]", "predicted t_c/dt", "first failure / predicted",
                     "every probe above fails from", "ok probes beyond 1x", "known-answer error within / beyond",
                     "run [s]"],
                    [[r["case"], r["governing"], fmt(r["predicted_dt"], ".3e"),
                      fmt(r["predicted_steps_per_contact"], ".2f"),
                      "never (up to 4x)" if r["measured_ratio"] == math.inf else fmt(r["measured_ratio"], ".3f"),
                      "-" if r.get("always_fails_above") == math.inf else fmt(r.get("always_fails_above"), ".2f"),
                      f"{r.get('ok_beyond', '-')}/{r.get('probes_beyond', '-')}",
                      f"{error_text(r.get('worst_error_within', math.nan))} / "
                      f"{error_text(r.get('worst_error_beyond', math.nan))}",
                      fmt(r["run_s"])] for r in st["limits"]])
    never = [r["case"] for r in st["limits"] if r["measured_ratio"] == math.inf]
    if never:
        governing = {r["governing"] for r in st["limits"] if r["measured_ratio"] == math.inf}
        lines += [f"Never blew up up to 4x: {'; '.join(never)}. "
                  + ("There the tangential (viscous) limit governs, and the Coulomb cap bounds the shear force: "
                     "beyond its limit it flips sign every step (chatter) at most mu |f_n| instead of growing; the "
                     "known-answer column shows what that does to the result." if governing == {"tangential"} else
                     f"Governing limit of those cases: {', '.join(sorted(governing))}."), ""]
    pile_rows = [r for r in st["limits"] if r["case"].startswith("28") and r["governing"] == "normal"]
    if pile_rows:
        worst = min(r["measured_ratio"] for r in pile_rows)
        lines += [f"For 28 packed particles with a small gamma_s (so that the normal limit governs) the first "
                  f"failure comes at {worst:.2f}x the predicted limit" +
                  (" -- *below* it: the config check would accept a dt that blows up." if worst < 1.0 else
                   " (the prediction assumes a packed-bed particle with 6 neighbours)."), ""]
    lines += chatter.section(st.get("chatter") or [])
    return lines


def recommendations(st: dict[str, Any]) -> list[str]:
    """What the stress test says about the guards."""
    lines = []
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
                 "the worst error of any accepted run of the same case (or lack the answer).")
    piles = [r for r in st["limits"] if r["case"].startswith(str(PILE_COUNT)) and r["governing"] == "normal"]
    if piles:
        worst = min(r["measured_ratio"] for r in piles)
        lines.append(f"- **Normal limit for N > 1.** `dt_stability_normal` of a scene with several particles is "
                     "computed for omega0^2 = 6 k_n / m for N >= 4 (a packed-bed particle with 6 neighbours), "
                     f"{math.sqrt(2.0 / 6.0):.2f}x the isolated-pair limit; packed piles measured here fail first at "
                     f"{worst:.2f}x that prediction (gamma_s small enough that the normal limit governs).")
    return lines


# =========================================================================== figure
def plot(results: dict[str, Any], path: Path) -> None:
    """Measured against predicted limit per case, and overlap against dt of every stress run."""
    from .markdown import new_figure, save_figure

    fig, (ax1, ax2) = new_figure((14, 5.5), 1, 2, layout="tight", gridspec_kw={"width_ratios": [1.2, 1]})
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
    save_figure(fig, path, dpi=110)
