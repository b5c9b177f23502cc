#!/usr/bin/env python
"""Issue 2's kernel benchmark: ns per step, numba compile time cold and cached, the first CLI run.

    python scripts/bench_kernels.py            # everything (cold compile ~10 s)
    python scripts/bench_kernels.py --no-cold  # skip the cold compile
    python scripts/bench_kernels.py --steps    # only ns per step of each kernel path (quick)

``--steps`` times every path of the time loop twice: the step kernel alone (``advance_one`` /
``advance_many`` from a fixed state) and the full loop (``integrate`` via ``engine._run_kernel``,
sampling and observing included, no early stop), each as the first call (compile or cache load)
and the median / min of ``--repeats`` steady-state calls.  Paths: one particle non-rotating and
rotating (Omega 20, mu_w 0.47, from a state 0.2 s into the run); N = 20 rotating from the settled
pile at Omega 5 and 50; N = 20 non-rotating at Omega 20.

Targets: <= 40 ns/step for one non-rotating particle, <= 0.6 us/step for 20 rotating particles
(both at the default dt, full run), first CLI run < 3 s with a warm cache.  Prints a table;
exit code 1 if a target is missed.  The numbers come from ``drumsweep.bench`` (min of repeats).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from drumsweep import engine
from drumsweep import kernels as k
from drumsweep.bench import performance
from drumsweep.bench.common import MANY_CHANGES, build, load_average
from drumsweep.bench.report import jsonable


def _step_paths():
    """(label, scene, start state, rotating) of every kernel path ``--steps`` times."""
    one = {"drum.omega": 20.0, "contact.wall_friction": 0.47, "time.end": 2.0}
    paths = []
    for label, changes in (("1 non-rotating", one), ("1 rotating", {**one, "particles.rotating": True})):
        scene = build(changes)
        paths.append((label, scene, performance._kernel_state(scene), scene.rotating))
    for label, changes in (("20 rotating, settled pile, Omega 5", {**MANY_CHANGES, "drum.omega": 5.0}),
                           ("20 rotating, settled pile, Omega 50", {**MANY_CHANGES, "drum.omega": 50.0}),
                           ("20 non-rotating, settled pile, Omega 20",
                            {**MANY_CHANGES, "particles.rotating": False, "drum.omega": 20.0})):
        scene = build({**changes, "time.end": 1.0})
        paths.append((label, scene, engine.start_state(scene), scene.rotating))
    return paths


def _timed(call, repeats):
    """(first call [s], steady-state times [s]) of ``call()``."""
    times = []
    for _ in range(repeats + 1):
        began = time.perf_counter()
        call()
        times.append(time.perf_counter() - began)
    return times[0], times[1:]


def step_table(repeats: int, quick: bool) -> list[dict]:
    """ns per step of the step kernel alone and of the full loop, for every path of ``_step_paths``."""
    rows = []
    for label, scene, state, rotating in _step_paths():
        steps = (40_000 if quick else 200_000) if scene.count == 1 else (4_000 if quick else 20_000)
        params, iparams = engine.kernel_parameters(scene, n_steps=steps, stop_on=0)

        def kernel_only():
            pos, vel, spin = (a.copy() for a in state)
            force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid = k.contact_workspace(
                pos, scene.radius, scene.drum_radius, scene.cell_list)
            k.many_forces(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, False,
                          scene.omega * scene.drum_radius, scene.gravity * scene.mass)
            if scene.count == 1:
                k.advance_one(pos, vel, spin, force, torque, wall_normal, contacts, params, rotating, False, 0, steps)
            else:
                k.advance_many(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference,
                               grid, params, rotating, False, 0, steps)

        def full_loop():
            engine._run_kernel(*(a.copy() for a in state), params, iparams)

        for kind, call in (("step kernel", kernel_only), ("full loop", full_loop)):
            first, steady = _timed(call, repeats)
            rows.append({"path": label, "kind": kind, "steps": steps, "first_call_s": first,
                         "ns_per_step_median": 1e9 * statistics.median(steady) / steps,
                         "ns_per_step_min": 1e9 * min(steady) / steps})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-cold", action="store_true", help="skip the cold compile (fresh NUMBA_CACHE_DIR)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats, the minimum is reported")
    parser.add_argument("--json", action="store_true", help="print the raw numbers as JSON instead")
    parser.add_argument("--steps", action="store_true", help="only ns per step of every kernel path")
    parser.add_argument("--quick", action="store_true", help="with --steps: fewer steps per call")
    args = parser.parse_args(argv)

    if args.steps:
        began = time.perf_counter()
        engine.ensure_compiled()
        print(f"load average: {load_average()}; ensure_compiled {time.perf_counter() - began:.2f} s")
        rows = step_table(args.repeats, args.quick)
        if args.json:
            print(json.dumps(rows, indent=1))
        for row in rows:
            print(f"  {row['path']:<40} {row['kind']:<12} first call {row['first_call_s']:7.3f} s, "
                  f"{row['ns_per_step_median']:8.1f} ns/step median, {row['ns_per_step_min']:8.1f} min")
        print(f"load average after: {load_average()}")
        return 0

    engine.warm_up()
    load = load_average()
    paths = {row["path"]: row for row in performance.paths_table(quick=False, repeats=args.repeats)}
    compiled = performance.compile_times(cold=not args.no_cold, repeats=2)
    cli = performance.cli_first_run(repeats=3)
    one = paths["1 non-rotating, full run (integrate, default dt)"]["ns_per_step"]
    twenty = paths["20 rotating, full run (integrate, default dt)"]["ns_per_step"]
    first_cli = max(cli.get("check_s", float("inf")), cli.get("run_one_scene_s", float("inf")))
    if args.json:
        print(json.dumps(jsonable({"paths": paths, "compile": compiled, "cli": cli, "load": load}), indent=1))
    else:
        print(f"load average before: {load}, after: {load_average()}")
        for name, row in paths.items():
            print(f"  {name:<58} {row['ns_per_step']:8.1f} ns/step")
        for kind in ("cold", "cached"):
            c = compiled.get(kind)
            if c:
                print(f"  compile {kind:<6}: import {c.get('import_s', float('nan')):.2f} s, warm_up "
                      f"{c.get('warm_up_first_s', float('nan')):.2f} s, whole process {c.get('process_s', float('nan')):.2f} s")
        print(f"  first CLI run ({cli['command']}): check {cli.get('check_s', float('nan')):.2f} s, "
              f"one-scene run {cli.get('run_one_scene_s', float('nan')):.2f} s")
    checks = [("N = 1 non-rotating", one, performance.TARGET_NS_ONE, "ns/step"),
              ("N = 20 rotating", twenty, performance.TARGET_NS_TWENTY, "ns/step"),
              ("first CLI run", first_cli, performance.TARGET_FIRST_CLI_S, "s")]
    missed = 0
    for name, value, target, unit in checks:
        ok = value <= target
        missed += not ok
        if not args.json:
            print(f"  target {name}: {value:.3g} {unit} <= {target:g} {unit}: {'met' if ok else 'NOT met'}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
