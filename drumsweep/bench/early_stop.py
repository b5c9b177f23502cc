"""Early stops: what stopping a run once its outcome is decided saves, per case and on a small
critical-omega search, with the outcome compared against the same runs to the end."""
from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .. import compilation, engine
from ..config import Scene
from .common import MANY_CHANGES, build, log
from .markdown import fmt, table

RUN_LENGTH = 10.0  # [s], the sweep configs' time.end
MINI_SWEEP_TOLERANCE = 0.25  # [rad/s]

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
            scene = build({**changes, "time.end": RUN_LENGTH, "outcome.early_stop": early})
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
    """A small critical-omega search (coarse scan + bisection to MINI_SWEEP_TOLERANCE) with early stops on/off."""
    frictions = (0.9,) if quick else (0.5, 0.7, 0.9)
    coarse = np.linspace(5.0, 80.0, 8 if quick else 16)
    totals: dict[str, Any] = {}
    for early in (True, False):
        wall = simulated = steps = 0.0
        runs = 0
        found = []

        def centrifugal(omega, mu):
            nonlocal wall, simulated, steps, runs
            scene = build({"drum.omega": float(omega), "contact.wall_friction": mu, "time.end": RUN_LENGTH,
                           "outcome.early_stop": early})
            out = engine.run_scene(scene, keep_trajectory=False).outcome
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
            while high - low > MINI_SWEEP_TOLERANCE:
                mid = 0.5 * (low + high)
                low, high = (low, mid) if centrifugal(mid, mu) else (mid, high)
            found.append((mu, 0.5 * (low + high)))
        key = "on" if early else "off"
        totals[key] = {"runs": runs, "wall_s": wall, "simulated_s": simulated, "steps": steps, "omega_c": found}
    return totals



def measure(quick: bool, repeats: int) -> dict[str, Any]:
    """Per-case savings and the small critical-omega search, early stops on and off."""
    began = time.perf_counter()
    compilation.warm_up()
    log("early stop: cases")
    cases = early_stop_savings(quick, repeats)
    log("early stop: a small critical-omega search")
    sweep = mini_sweep_savings(quick)
    return {"cases": cases, "mini_sweep": sweep, "seconds": time.perf_counter() - began}


def _fmt_found(found) -> str:
    return ", ".join(f"{mu:g}: {'none' if om is None else f'{om:.2f}'}" for mu, om in found)


def section(es: dict[str, Any]) -> list[str]:
    """The section's Markdown lines."""
    outcome = Scene().outcome
    lines = ["## 3. Early stops", "",
             f"Runs of {RUN_LENGTH:g} s (the sweep configs' `time.end`), early stop on (default) and off "
             "(`outcome.early_stop`). Wall = kernel time, min of repeats. A run stops once its outcome is decided: "
             f"centrifugal over a window of `outcome.window_revolutions` = {outcome.window_revolutions:g} drum "
             f"revolutions held for `outcome.hold_revolutions` = {outcome.hold_revolutions:g} more, or periodic: "
             f"`outcome.periodic_cycles` = {outcome.periodic_cycles} cycles with extrema equal within "
             f"`outcome.periodic_tolerance_deg` = {outcome.periodic_tolerance_deg:g} deg, all below 90 deg.", ""]
    early = es["cases"]
    lines += table(["case", "stop", "simulated on / off [s]", "wall on / off [s]", "saved", "same outcome"],
                   [[r["case"], r["stop_on"], f"{r['sim_on']:.2f} / {r['sim_off']:.2f}",
                     f"{r['wall_on']:.4f} / {r['wall_off']:.4f}", f"{100 * (1 - r['wall_on'] / r['wall_off']):.0f} %",
                     fmt(r["centrifugal_on"] == r["centrifugal_off"] and r["regime_on"] == r["regime_off"])]
                    for r in early])
    total_on = sum(r["wall_on"] for r in early)
    total_off = sum(r["wall_off"] for r in early)
    saved = [1 - r["wall_on"] / r["wall_off"] for r in early if r["wall_off"] > 0]
    same = sum(r["centrifugal_on"] == r["centrifugal_off"] and r["regime_on"] == r["regime_off"] for r in early)
    sweep = es["mini_sweep"]
    on, off = sweep["on"], sweep["off"]
    same_found = _fmt_found(on["omega_c"]) == _fmt_found(off["omega_c"])
    lines += [f"Together: {total_on:.3f} s against {total_off:.3f} s ({total_off / total_on:.1f}x); per case "
              f"{100 * min(saved):.0f}-{100 * max(saved):.0f} % saved, the same outcome in {same} of {len(early)} "
              f"cases. A small critical-omega search (mu_w {', '.join(f'{mu:g}' for mu, _ in on['omega_c'])}; coarse "
              f"scan of Omega in [5, 80] then bisection to {MINI_SWEEP_TOLERANCE:g} rad/s, {RUN_LENGTH:g} s runs): "
              f"with early stops {on['runs']} runs, {on['simulated_s']:.1f} s simulated, {on['wall_s']:.2f} s wall; "
              f"without {off['runs']} runs, {off['simulated_s']:.1f} s simulated, {off['wall_s']:.2f} s wall -- "
              f"{off['wall_s'] / on['wall_s']:.1f}x. Omega_c found: on {_fmt_found(on['omega_c'])}, off "
              f"{_fmt_found(off['omega_c'])}" + (" (the same)." if same_found else " (they differ)."), ""]
    return lines
