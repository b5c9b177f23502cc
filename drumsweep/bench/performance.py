"""Performance: ns per step of each kernel path (``kernels.advance_one`` for one particle,
``kernels.advance_many`` for N, rotating or not), cost against N, numba compile time cold
(fresh ``NUMBA_CACHE_DIR`` in a subprocess) and cached, first call against steady state, and the
first CLI run.  Every time is the minimum of repeats."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import compilation, engine
from .. import kernels as k
from ..scene import ResolvedScene, SceneError
from .common import MANY_CHANGES, build, load_average, log
from .markdown import fmt, met, table

#: Targets for the kernels: full runs at the default dt, and the first CLI run with a warm cache.
TARGET_NS_ONE = 40.0
TARGET_NS_TWENTY = 600.0
TARGET_FIRST_CLI_S = 3.0
#: Relative difference below which two timings count as the same (timing noise on a shared machine).
TIMING_NOISE = 0.05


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
    params, iparams = engine.kernel_parameters(scene)
    if not rotating:
        params[k.P_INV_INERTIA] = 0.0
    laws = engine.contact_laws(scene)
    times = []
    for _ in range(repeats + 1):
        pos, vel, spin = (a.copy() for a in state)
        w = engine.contact_workspace(pos, params, iparams)
        n_pairs, _ = k.start_many(pos, vel, spin, params, iparams, False, laws, k.MONODISPERSE, w)
        began = time.perf_counter()
        if path == "one":
            k.advance_one(pos, vel, spin, w.force, w.torque, w.wall_normal, w.contacts, params, rotating, False, 0,
                          steps, laws, w.history)
        else:
            k.advance_many(pos, vel, spin, w.force, w.torque, w.wall_normal, w.contacts, w.pairs, n_pairs,
                           w.reference, w.grid, params, rotating, False, 0, steps, laws, w.history, k.MONODISPERSE)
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
        timing = kernel_ns_per_step(free, free_state, path, False, one_steps, repeats)
        rows.append({"path": label, "count": 1, **timing})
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


_COMPILE_SNIPPET = r"""
import json, time
t0 = time.perf_counter()
import drumsweep.compilation as compilation
import drumsweep.engine as engine
t1 = time.perf_counter()
first = compilation.warm_up()
second = compilation.warm_up()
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


def measure(quick: bool, repeats: int) -> dict[str, Any]:
    """Kernel paths, cost against N, compile times and the first CLI run."""
    began = time.perf_counter()
    compilation.warm_up()
    load_before = load_average()
    log("performance: kernel paths")
    paths = paths_table(quick, repeats)
    log("performance: cost against N")
    counts = cost_against_count(quick, repeats)
    log("performance: compile times and the first CLI run (subprocesses)")
    compiled = compile_times(cold=not quick, repeats=1 if quick else 2)
    cli = cli_first_run(1 if quick else 3)
    return {"paths": paths, "counts": counts, "compile": compiled, "cli": cli, "load_before": load_before,
            "load_after": load_average(), "seconds": time.perf_counter() - began}


# =========================================================================== report
def _compare(a: float, b: float, a_name: str, b_name: str) -> str:
    """'a: x ns against y ns for b (z % less)', or the same within the timing noise."""
    text = f"{a_name}: {a:.1f} ns against {b:.1f} ns for {b_name}"
    if abs(a / b - 1.0) <= TIMING_NOISE:
        return text + f" (the same within the {100 * TIMING_NOISE:g} % timing noise)"
    return text + f" ({100 * abs(1 - a / b):.0f} % {'less' if a < b else 'more'})"


def section(pf: dict[str, Any], figures: str | None) -> list[str]:
    """The section's Markdown lines."""
    lines = ["## 4. Performance", "",
             f"Load average (1, 5, 15 min) before the timings: {pf['load_before']}, after: {pf['load_after']} "
             f"({os.cpu_count()} cores, possibly shared with other work: every time is the minimum of several "
             "repeats).", ""]
    lines += ["### ns per step of each kernel path", "",
              "Kernel calls timed directly (`kernels.advance_one` / `kernels.advance_many` from a state taken "
              "0.2 s into a real run, one particle at Omega 20 rad/s with mu_w 0.47; 20 rotating particles at "
              "Omega 30 rad/s, mu 0.25, mu_w 0.5); 'full run' is `wall_time_s / steps` of a complete run at the "
              "default dt, sampling every 1 ms and the outcome observers included. First call = the very first "
              "call in this process (compile or cache load included).", ""]
    lines += table(["path", "ns / step (min)", "median", "first call [s]"],
                   [[r["path"], fmt(r["ns_per_step"], ".1f"), fmt(r.get("ns_per_step_median"), ".1f"),
                     fmt(r.get("first_call_s"), ".3g")] for r in pf["paths"]])
    paths = {r["path"]: r["ns_per_step"] for r in pf["paths"]}
    scalar = paths["1 non-rotating, scalar path (advance_one)"]
    general = paths["1 non-rotating, general path (advance_many, N = 1)"]
    scalar_r = paths["1 rotating, scalar path (advance_one)"]
    general_r = paths["1 rotating, general path (advance_many, N = 1)"]
    rot20 = paths["20 rotating, neighbour list (advance_many)"]
    non20 = paths["20 non-rotating, neighbour list (advance_many)"]
    full1 = paths["1 non-rotating, full run (integrate, default dt)"]
    full20 = paths["20 rotating, full run (integrate, default dt)"]
    lines += [f"One non-rotating particle, {_compare(scalar, general, 'scalar path', 'the general path')}; "
              f"rotating, {_compare(scalar_r, general_r, 'scalar path', 'the general path')}. Twenty particles, "
              f"{_compare(non20, rot20, 'non-rotating', 'rotating')}; one particle on the scalar path, "
              f"{_compare(scalar, scalar_r, 'non-rotating', 'rotating')}. Targets: N = 1 non-rotating "
              f"full run {full1:.1f} ns/step ({met(full1 <= TARGET_NS_ONE)}, <= {TARGET_NS_ONE:g}), N = 20 rotating "
              f"{full20:.0f} ns/step ({met(full20 <= TARGET_NS_TWENTY)}, <= {TARGET_NS_TWENTY:g}).", ""]
    free_one = paths["1 in free flight (no contact), scalar path"]
    free_many = paths["1 in free flight (no contact), general path"]
    lines += [f"A step of the general path costs {free_many:.0f} ns for one particle without any contact (scalar "
              f"path: {free_one:.1f} ns): a fixed per-step cost, {100 * free_many / rot20:.0f} % of a 20-particle "
              "step.", ""]
    lines += ["### Cost against N", ""]
    if figures:
        lines += [f"![performance]({figures}/bench_performance.png)", ""]
    lines += table(["N", "ns / step", "ns / particle-step", "first call [s]", "note"],
                   [[r["count"], fmt(r.get("ns_per_step"), ".1f"), fmt(r.get("ns_per_particle_step"), ".1f"),
                     fmt(r.get("first_call_s"), ".3g"),
                     (f"scalar path {r['scalar_ns_per_step']:.1f} ns" if "scalar_ns_per_step" in r else "")
                     + r.get("error", "")[:90]] for r in pf["counts"]])
    lines += _count_sentence(pf["counts"])
    compiled = pf["compile"]
    cold, cached = compiled.get("cold", {}), compiled.get("cached", {})
    cli = pf["cli"]
    lines += ["### Compile time, first call and the first CLI run", "",
              "Subprocesses: 'cold' with a fresh, empty `NUMBA_CACHE_DIR` (everything compiled), 'cached' with "
              "the same directory again (loaded from the on-disk cache). `compilation.warm_up()` compiles or loads "
              "every kernel path; the one-scene run is mu_w 0.9 at Omega 20 rad/s for 2 s.", ""]
    lines += table(["", "import [s]", "warm_up first [s]", "warm_up again [s]", "one scene first [s]",
                    "one scene again [s]", "whole process [s]"],
                   [[name, fmt(c.get("import_s")), fmt(c.get("warm_up_first_s")), fmt(c.get("warm_up_again_s")),
                     fmt(c.get("one_scene_first_s")), fmt(c.get("one_scene_again_s")), fmt(c.get("process_s"))]
                    for name, c in (("cold", cold), ("cached", cached)) if c])
    first_cli = max(cli.get("check_s", math.inf), cli.get("run_one_scene_s", math.inf))
    lines += [f"First CLI run with a warm cache (`{cli['command']}`, whole process, min of repeats): "
              f"`check {cli.get('check_config')}` {fmt(cli.get('check_s'))} s, `run` of one scene "
              f"{fmt(cli.get('run_one_scene_s'))} s ({met(first_cli < TARGET_FIRST_CLI_S)}, < "
              f"{TARGET_FIRST_CLI_S:g} s)." + (f" run error: {cli['run_one_scene_s_error']}"
                                               if "run_one_scene_s_error" in cli else ""), ""]
    return lines


def _count_sentence(counts) -> list[str]:
    rows = [r for r in counts if "ns_per_step" in r and r["count"] > 1]
    if len(rows) < 2:
        return []
    n = np.log([r["count"] for r in rows])
    slope = float(np.polyfit(n, np.log([r["ns_per_step"] for r in rows]), 1)[0])
    per = [r["ns_per_particle_step"] for r in rows]
    return [f"From N = {rows[0]['count']} to {rows[-1]['count']} the cost of a step grows as N^{slope:.2f}; per "
            f"particle-step it is {min(per):.1f}-{max(per):.1f} ns.", ""]


def recommendations(pf: dict[str, Any]) -> list[str]:
    paths = {r["path"]: r["ns_per_step"] for r in pf["paths"]}
    free_many = paths["1 in free flight (no contact), general path"]
    rot20 = paths["20 rotating, neighbour list (advance_many)"]
    return [f"- **Fixed cost of a general-path step: {free_many:.0f} ns** with one particle and no contact, "
            f"{100 * free_many / rot20:.0f} % of a 20-particle step."]


# =========================================================================== figure
def plot(results: dict[str, Any], path: Path) -> None:
    """ns per step and per particle-step against N."""
    from .markdown import new_figure, save_figure

    rows = [r for r in results["counts"] if "ns_per_step" in r]
    fig, (ax1, ax2) = new_figure((12, 4.5), 1, 2, layout="tight")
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
    save_figure(fig, path, dpi=110)
