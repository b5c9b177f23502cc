#!/usr/bin/env python
"""Kernel benchmark: ns per step, numba compile time cold and cached, the first CLI run.

    python scripts/bench_kernels.py            # everything (cold compile ~10 s)
    python scripts/bench_kernels.py --no-cold  # skip the cold compile

Targets: <= 40 ns/step for one non-rotating particle, <= 0.6 us/step for 20 rotating particles
(both at the default dt, full run), first CLI run < 3 s with a warm cache.  Prints a table;
exit code 1 if a target is missed.  The numbers come from ``drumsweep.bench.performance`` (min of repeats).
"""
from __future__ import annotations

import argparse
import json
import sys

from drumsweep import engine
from drumsweep.bench import performance as bench
from drumsweep.bench.common import load_average
from drumsweep.bench.report import jsonable


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-cold", action="store_true", help="skip the cold compile (fresh NUMBA_CACHE_DIR)")
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats, the minimum is reported")
    parser.add_argument("--json", action="store_true", help="print the raw numbers as JSON instead")
    args = parser.parse_args(argv)

    engine.warm_up()
    load = load_average()
    paths = {row["path"]: row for row in bench.paths_table(quick=False, repeats=args.repeats)}
    compiled = bench.compile_times(cold=not args.no_cold, repeats=2)
    cli = bench.cli_first_run(repeats=3)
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
    checks = [("N = 1 non-rotating", one, bench.TARGET_NS_ONE, "ns/step"),
              ("N = 20 rotating", twenty, bench.TARGET_NS_TWENTY, "ns/step"),
              ("first CLI run", first_cli, bench.TARGET_FIRST_CLI_S, "s")]
    missed = 0
    for name, value, target, unit in checks:
        ok = value <= target
        missed += not ok
        if not args.json:
            print(f"  target {name}: {value:.3g} {unit} <= {target:g} {unit}: {'met' if ok else 'NOT met'}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
