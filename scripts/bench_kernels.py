#!/usr/bin/env python
"""The kernel benchmark: ns per step, numba compile time cold and cached, the first CLI run.

    python scripts/bench_kernels.py            # everything (cold compile ~10 s)
    python scripts/bench_kernels.py --no-cold  # skip the cold compile
    python scripts/bench_kernels.py --steps    # only ns per step of each kernel path (quick)
    python scripts/bench_kernels.py --steps --laws  # and of each contact law beyond the paper's

``--steps`` times every path of the time loop twice: the step kernel alone (``advance_one`` /
``advance_many`` from a fixed state) and the full loop (``integrate`` via ``engine.run_kernel``,
sampling and observing included, no early stop), each as the first call (compile or cache load)
and the median / min of ``--repeats`` steady-state calls.  Paths: one particle non-rotating and
rotating (Omega 20, mu_w 0.47, from a state 0.2 s into the run); N = 20 rotating from the settled
pile at Omega 5 and 50; N = 20 non-rotating at Omega 20.  ``--laws`` adds the one rotating
particle and the 20-particle pile at Omega 5 under each law of ``LAW_CHANGES`` (the cost per law:
compare with the same path under the paper's laws).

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

from drumsweep import compilation, engine
from drumsweep import kernels as k
from drumsweep.bench import performance
from drumsweep.bench.common import MANY_CHANGES, build, load_average
from drumsweep.bench.markdown import jsonable

#: The contact laws beyond the paper's, each alone and all three together (``--laws``).
LAW_CHANGES = (
    ("spring", {"contact.tangential": "spring"}),
    ("hertz", {"contact.normal": "hertz"}),
    ("rolling epsd", {"contact.rolling_friction": 0.1}),
    ("rolling constant_torque", {"contact.rolling_friction": 0.1, "contact.rolling_model": "constant_torque"}),
    ("spring + hertz + epsd", {"contact.tangential": "spring", "contact.normal": "hertz",
                               "contact.rolling_friction": 0.1}),
    ("hertz-mindlin (E, nu)", {"contact.tangential": "spring", "contact.normal": "hertz",
                               "contact.youngs_modulus": 1.0e7, "contact.poisson_ratio": 0.3}),
)


def _step_paths(laws: bool = False):
    """(label, scene, start state, rotating) of every kernel path ``--steps`` times; with
    ``laws`` also the rotating paths under each of ``LAW_CHANGES`` (from the same start states)."""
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
    if laws:
        bases = [(label, changes) for label, changes in
                 (("1 rotating", {**one, "particles.rotating": True}),
                  ("20 rotating, settled pile, Omega 5", {**MANY_CHANGES, "drum.omega": 5.0, "time.end": 1.0}))]
        for base_label, base in bases:
            state = next(p[2] for p in paths if p[0] == base_label)
            for law_label, changes in LAW_CHANGES:
                scene = build({**base, **changes})
                paths.append((f"{base_label}, {law_label}", scene, state, scene.rotating))
    return paths


def _timed(call, repeats):
    """(first call [s], steady-state times [s]) of ``call()``."""
    times = []
    for _ in range(repeats + 1):
        began = time.perf_counter()
        call()
        times.append(time.perf_counter() - began)
    return times[0], times[1:]


def step_table(repeats: int, quick: bool, laws: bool = False) -> list[dict]:
    """ns per step of the step kernel alone and of the full loop, for every path of ``_step_paths``.

    Every call is made once first (compile or cache load, timed apart), then the repeats go
    round all calls in turn, so a change of the machine's load reaches every path alike.
    """
    calls = []
    for label, scene, state, rotating in _step_paths(laws):
        steps = (40_000 if quick else 200_000) if scene.count == 1 else (4_000 if quick else 20_000)
        params, iparams = engine.kernel_parameters(scene, n_steps=steps, stop_on=0)
        contact_laws = engine.contact_laws(scene)

        def kernel_only(scene=scene, state=state, rotating=rotating, steps=steps, params=params, iparams=iparams,
                        contact_laws=contact_laws):
            pos, vel, spin = (a.copy() for a in state)
            w = engine.contact_workspace(pos, params, iparams)
            n_pairs, _ = k.start_many(pos, vel, spin, params, iparams, False, contact_laws, k.MONODISPERSE, w)
            if scene.count == 1:
                k.advance_one(pos, vel, spin, w.force, w.torque, w.wall_normal, w.contacts, params, rotating, False, 0,
                              steps, contact_laws, w.history)
            else:
                k.advance_many(pos, vel, spin, w.force, w.torque, w.wall_normal, w.contacts, w.pairs, n_pairs,
                               w.reference, w.grid, params, rotating, False, 0, steps, contact_laws, w.history,
                               k.MONODISPERSE)

        def full_loop(scene=scene, state=state, params=params, iparams=iparams, contact_laws=contact_laws):
            engine.run_kernel(*(a.copy() for a in state), params, iparams, contact_laws,
                              ring_capacity=engine.ring_capacity(scene), chunk_samples=engine.chunk_samples(scene))

        calls += [(label, "step kernel", kernel_only, steps), (label, "full loop", full_loop, steps)]
    first = [_timed(call, 0)[0] for _, _, call, _ in calls]
    steady: list[list[float]] = [[] for _ in calls]
    for _ in range(repeats):
        for times, (_, _, call, _) in zip(steady, calls, strict=True):
            times.append(_timed(call, 0)[0])
    return [{"path": label, "kind": kind, "steps": steps, "first_call_s": first_s,
             "ns_per_step_median": 1e9 * statistics.median(times) / steps,
             "ns_per_step_min": 1e9 * min(times) / steps}
            for (label, kind, _, steps), first_s, times in zip(calls, first, steady, strict=True)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-cold", action="store_true", help="skip the cold compile (fresh NUMBA_CACHE_DIR)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats, the minimum is reported")
    parser.add_argument("--json", action="store_true", help="print the raw numbers as JSON instead")
    parser.add_argument("--steps", action="store_true", help="only ns per step of every kernel path")
    parser.add_argument("--quick", action="store_true", help="with --steps: fewer steps per call")
    parser.add_argument("--laws", action="store_true",
                        help="with --steps: also the rotating paths under each contact law beyond the paper's")
    args = parser.parse_args(argv)

    if args.steps:
        began = time.perf_counter()
        compilation.ensure_compiled()
        print(f"load average: {load_average()}; ensure_compiled {time.perf_counter() - began:.2f} s")
        rows = step_table(args.repeats, args.quick, args.laws)
        if args.json:
            print(json.dumps(rows, indent=1))
        for row in rows:
            print(f"  {row['path']:<40} {row['kind']:<12} first call {row['first_call_s']:7.3f} s, "
                  f"{row['ns_per_step_median']:8.1f} ns/step median, {row['ns_per_step_min']:8.1f} min")
        print(f"load average after: {load_average()}")
        return 0

    compilation.warm_up()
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
                      f"{c.get('warm_up_first_s', float('nan')):.2f} s, whole process "
                      f"{c.get('process_s', float('nan')):.2f} s")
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
