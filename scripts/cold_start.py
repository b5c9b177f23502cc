#!/usr/bin/env python
"""Cold start of the README's main job: ``drumsweep run configs/smoke.yaml -o OUT --plot``.

    python scripts/cold_start.py               # cold (empty numba cache), then warm
    python scripts/cold_start.py --repeats 3   # the warm job three times (min reported too)
    python scripts/cold_start.py --separate    # `drumsweep run`, then `drumsweep plot` (two processes)

Each command runs in a fresh subprocess with ``NUMBA_CACHE_DIR`` pointing to a directory this
script creates empty, first with that cache empty (cold), then again with the cache the cold
job filled (warm); the output folder is removed before each ``run`` so every run is computed.
Per command it prints the wall time seen from outside, the CPU time of the command and of its
forked workers, and what the wall time went to inside: imports of the command's modules, numba
compiling (outermost compile events, in the parent, which compiles the time loop and within
it the step function, in its compile helper, which compiles the loop's observers on the second
core meanwhile and then the outcome's kernels, and in each worker: the workers should compile
nothing) and the rest (the sweep or the figures).  A warm job that compiles anything,
or writes a file into the numba cache, is named in the output: the cache did not hit.  A
command that does without numba (``plot``) is run without it: compiles are listened to only
if the command's imports brought numba in, and the output says whether numba was imported.

``--breakdown`` then times the warm job's parts one by one in a fresh process: the
libraries' imports, numba's compiler registries, one run of the sweep, encoding its run file,
matplotlib's figure code.

Targets: the main job (run + plot) under 15 s cold and under 3 s warm.  The machine is shared:
the load average is printed before and after; wall times on a loaded machine are longer than
the CPU times.
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMPILE_HELPER = "drumsweep-compile-helper"  # drumsweep.engine.COMPILE_HELPER (not imported: timed)
CONFIG = ROOT / "configs" / "smoke.yaml"
TARGET_COLD_S = 15.0
TARGET_WARM_S = 3.0
#: What each command imports before it works (timed apart from the command itself).
IMPORTS = {"run": ("drumsweep.sweep",), "plot": ("drumsweep.analysis", "drumsweep.plot")}


def child(log: str, argv: list[str]) -> None:
    """Run one drumsweep command here, appending JSON lines to ``log``: one per outermost numba
    compile (in this process or a forked worker) and a summary of this process at the end."""
    began = time.perf_counter()
    import importlib

    for module in IMPORTS.get(argv[0], ()):
        importlib.import_module(module)
    imported = time.perf_counter()
    if "numba" in sys.modules:  # not imported here for a command that does without it (plot)
        listen_to_compiles(log)
    from drumsweep import cli

    code = 0
    try:
        cli.main(argv, standalone_mode=False)
    except SystemExit as exc:
        code = exc.code or 0
    kernels = sys.modules.get("drumsweep.kernels")
    dispatchers = [d for d in vars(kernels).values() if hasattr(d, "_cache_hits")] if kernels else []
    with open(log, "a") as out:
        out.write(json.dumps({"pid": os.getpid(), "summary": True, "exit": code, "import_s": imported - began,
                              "command_s": time.perf_counter() - imported,
                              "cache_hits": sum(sum(d._cache_hits.values()) for d in dispatchers),
                              "cache_misses": sum(sum(d._cache_misses.values()) for d in dispatchers),
                              "loaded": sorted(d.py_func.__name__ for d in dispatchers if d.signatures),
                              "numba_imported": "numba" in sys.modules}) + "\n")


def listen_to_compiles(log: str) -> None:
    """Append a JSON line to ``log`` for each outermost numba compile (in this process or a
    forked worker); nested compiles are part of their caller's."""
    from numba.core import event

    class Outermost(event.Listener):
        def __init__(self) -> None:
            self.depth, self.start = 0, 0.0

        def on_start(self, ev) -> None:
            if self.depth == 0:
                self.start = time.perf_counter()
            self.depth += 1

        def on_end(self, ev) -> None:
            self.depth -= 1
            if self.depth == 0:
                with open(log, "a") as out:
                    out.write(json.dumps({"pid": os.getpid(), "process": multiprocessing.current_process().name,
                                          "name": ev.data["dispatcher"].py_func.__qualname__,
                                          "seconds": time.perf_counter() - self.start}) + "\n")

    event.register("numba:compile", Outermost())


def measure(argv: list[str], cache: Path, log: Path) -> dict:
    """Run ``drumsweep ARGV`` in a subprocess with numba's cache in ``cache``; its numbers."""
    log.write_text("")
    files_before = {p: p.stat().st_mtime_ns for p in cache.rglob("*") if p.is_file()}
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    began = time.perf_counter()
    done = subprocess.run([sys.executable, __file__, "--child", str(log), "--", *argv], env=env, cwd=ROOT,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - began
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"drumsweep {' '.join(argv)} failed ({done.returncode}):\n{done.stderr}")
    lines = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    summary = next(line for line in lines if line.get("summary"))
    compiles = [line for line in lines if not line.get("summary")]
    parent = summary["pid"]
    written = [p for p in cache.rglob("*") if p.is_file() and files_before.get(p) != p.stat().st_mtime_ns]
    return {
        "command": "drumsweep " + " ".join(argv), "wall_s": wall,
        "cpu_s": (cpu_after.ru_utime + cpu_after.ru_stime) - (cpu_before.ru_utime + cpu_before.ru_stime),
        "import_s": summary["import_s"], "command_s": summary["command_s"],
        "compile_s": sum(c["seconds"] for c in compiles if c["pid"] == parent),
        "helper_compile_s": sum(c["seconds"] for c in compiles if c["process"] == COMPILE_HELPER),
        "worker_compile_s": sum(c["seconds"] for c in compiles
                                if c["pid"] != parent and c["process"] != COMPILE_HELPER),
        "compiled": sorted({c["name"] for c in compiles}),
        "compiled_in_parent": sorted({c["name"] for c in compiles if c["pid"] == parent}),
        "compiled_in_helper": sorted({c["name"] for c in compiles if c["process"] == COMPILE_HELPER}),
        "cache_hits": summary["cache_hits"], "cache_misses": summary["cache_misses"],
        "loaded": summary["loaded"], "cache_files_written": len(written),
        "numba_imported": summary["numba_imported"],
    }


def load_average() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:  # pragma: no cover - not on Linux
        return "?"


def job(cache: Path, out: Path, log: Path, separate: bool = False) -> list[dict]:
    """The README's main job once, into a fresh folder: ``run --plot`` (or, ``separate``, run
    and then plot, each in its own process)."""
    shutil.rmtree(out, ignore_errors=True)
    if separate:
        return [measure(["run", str(CONFIG), "-o", str(out)], cache, log), measure(["plot", str(out)], cache, log)]
    return [measure(["run", str(CONFIG), "-o", str(out), "--plot"], cache, log)]


def show(phase: str, rows: list[dict]) -> float:
    total = sum(r["wall_s"] for r in rows)
    for r in rows:
        rest = r["command_s"] - r["compile_s"]
        print(f"  {phase:<5} {r['command']:<58} wall {r['wall_s']:6.2f} s (cpu {r['cpu_s']:6.2f} s): "
              f"imports {r['import_s']:5.2f} s, numba compile {r['compile_s']:5.2f} s, rest {rest:5.2f} s; "
              f"alongside, its compile helper {r['helper_compile_s']:.2f} s; workers compiled "
              f"{r['worker_compile_s']:.2f} s")
        print(f"        compiled in the parent: {', '.join(r['compiled_in_parent']) or 'nothing'}; in its helper: "
              f"{', '.join(r['compiled_in_helper']) or 'nothing'}; kernels cache hits {r['cache_hits']}, "
              f"misses {r['cache_misses']}; cache files written {r['cache_files_written']}; "
              f"numba imported: {'yes' if r['numba_imported'] else 'no'}")
    return total


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        child(argv[1], argv[3:])
        return 0
    if argv[:1] == ["--parts"]:
        parts()
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="warm jobs (the cold one runs once)")
    parser.add_argument("--json", type=Path, default=None, help="also write the raw numbers here")
    parser.add_argument("--separate", action="store_true",
                        help="time `drumsweep run` and `drumsweep plot` as two commands instead of `run --plot`")
    parser.add_argument("--breakdown", action="store_true",
                        help="after the jobs, time the warm job's parts one by one in a fresh process")
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="drumsweep-cold-") as tmp:
        cache, out, log = Path(tmp) / "numba_cache", Path(tmp) / "smoke", Path(tmp) / "events.jsonl"
        cache.mkdir()
        print(f"load average before: {load_average()}")
        cold = job(cache, out, log, args.separate)
        warm = [job(cache, out, log, args.separate) for _ in range(args.repeats)]
        print(f"load average after: {load_average()}")
    print("the main job: " + ("drumsweep run configs/smoke.yaml -o OUT && drumsweep plot OUT" if args.separate
                              else "drumsweep run configs/smoke.yaml -o OUT --plot (the README's)"))
    cold_total = show("cold", cold)
    warm_totals = [show("warm", rows) for rows in warm]
    warm_total = min(warm_totals)
    compiled_warm = [r["command"] for rows in warm for r in rows if r["compiled"] or r["cache_files_written"]]
    def compiling(rows: list[dict]) -> float:  # the helper's compiles run alongside: not in the wall time
        return sum(r["compile_s"] + r["worker_compile_s"] for r in rows)

    print(f"  cold job {cold_total:.2f} s (target < {TARGET_COLD_S:g} s: "
          f"{'met' if cold_total < TARGET_COLD_S else 'NOT met'}), of which numba compile {compiling(cold):.2f} s")
    print(f"  warm job {warm_total:.2f} s, min of {len(warm_totals)} (target < {TARGET_WARM_S:g} s: "
          f"{'met' if warm_total < TARGET_WARM_S else 'NOT met'}), of which numba compile "
          f"{min(compiling(rows) for rows in warm):.2f} s")
    if compiled_warm:
        print(f"  the cache did not hit in: {', '.join(compiled_warm)}")
    if args.json:
        args.json.write_text(json.dumps({"cold": cold, "warm": warm}, indent=1))
    if args.breakdown:
        print("what a warm job spends its time on (a fresh process, numba's cache warm):")
        subprocess.run([sys.executable, __file__, "--parts"], cwd=ROOT, check=True)
    return 0


def parts() -> None:
    """Time the warm job's parts one by one, in this process (numba's cache must be warm):
    the libraries' imports, numba's compiler registries, one run of the smoke sweep, encoding
    its run file, matplotlib's figure code, and that run's three figures (twice: the first
    figures a process draws also load the fonts, the mathtext parser and the renderer)."""
    def timed(label: str, action) -> object:
        began = time.perf_counter()
        value = action()
        print(f"  {label:<58} {time.perf_counter() - began:6.3f} s")
        return value

    import importlib

    for module in ("numpy", "numba", "pydantic", "pandas", "h5py"):
        timed(f"import {module}", lambda module=module: importlib.import_module(module))
    # the kernels' module loads scipy's cython_blas alone first (drumsweep.numba_startup), which
    # spares the registries numba's BLAS check importing all of scipy.linalg
    timed("import drumsweep.kernels", lambda: importlib.import_module("drumsweep.kernels"))
    timed("numba's compiler registries (once per process)",
          lambda: importlib.import_module("numba.core.registry").cpu_target.target_context.refresh())
    from drumsweep import engine, store
    from drumsweep.config import load_config, scene_with
    from drumsweep.scene import resolve

    scene = resolve(scene_with(load_config(CONFIG).scene, {"drum.omega": 20.0}))
    timed("load the one-particle kernels from the cache", lambda: engine.ensure_compiled([scene]))
    for _ in range(3):
        result = timed("one run of the smoke sweep (Omega = 20 rad/s)", lambda: engine.run_scene(scene))
    for _ in range(3):
        timed("encode its H5MD run file (store.encode_run)", lambda: store.encode_run(result))
    timed("import matplotlib.figure", lambda: importlib.import_module("matplotlib.figure"))
    from drumsweep import plot

    with tempfile.TemporaryDirectory() as scratch:
        run_file = Path(scratch) / "run.h5"
        run_file.write_bytes(store.encode_run(result))
        for when in ("the first in this process", "again"):
            timed(f"draw its angle, phase-space and snapshot figures ({when})",
                  lambda: plot.make_run_figures(run_file, scratch))


if __name__ == "__main__":
    sys.exit(main())
