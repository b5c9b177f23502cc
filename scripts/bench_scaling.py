#!/usr/bin/env python
"""The cost of a bed: drumsweep against LAMMPS per particle-step, the threads of one big run, cost
against N, and a 1-s run of N = 20,000 with its memory.

    python scripts/bench_scaling.py                      # every section, a Markdown report on stdout
    python scripts/bench_scaling.py --write              # and docs/scaling.md, docs/figures/bed_cost_vs_n.png,
                                                         # its summary in docs/benchmarks.md
    python scripts/bench_scaling.py --only lammps --repeats 3

Sections (``--only``, repeatable):

``lammps``
    The bed of ``configs/beds/bed_d80.yaml`` (D/d 80, fill 0.4, N = 2202 rotating spheres, mu =
    mu_w = 0.5, Froude 0.03), settled by drumsweep, then the same ``--steps`` steps from that
    state in both codes, one core each, in turns (``--repeats`` rounds): drumsweep's time loop
    (``engine.run_kernel`` on one thread: its samples and observers included, compile excluded:
    it is timed from a second call) and LAMMPS (``lmp``, one process, its ``Loop time``; the input
    is ``lammps_input``: ``pair_style granular`` hooke + linear_nohistory, the paper's laws as
    ``drumsweep.bench.lammps`` maps them, ``fix wall/gran/region`` on a turning cylinder, ``fix
    nve/sphere``, ``fix enforce2d``, the neighbour skin drumsweep's, r/2).  ns per particle-step of
    each, their ratio in each round, and how far apart the two codes' particles end.
``threads``
    ``drumsweep run configs/beds/bed_d80.yaml`` (1 s) with ``-j 1`` and ``-j 2`` in turns: the
    whole command's wall time and the run's own (``wall_time_s``: its time loop), and the ratio.
``count``
    ns per particle-step against N = 200 ... 20,000 (drums of D/d 24 ... 242 at fill 0.4, Froude
    0.03), on one thread and on two (forced below ``engine.THREADS_MIN_COUNT``, to show where
    threads pay); the figure ``bed_cost_vs_n.png``.
``big``
    ``drumsweep run configs/beds/bed_20000.yaml`` (N = 20,146, 1 s, its trajectory stored) under
    ``/usr/bin/time -v`` with ``-j 1`` and ``-j 2``: wall time, the run's own time, peak memory.

The machine is shared: the load average before and after each section is in the report, and
every timing is given as the median of its rounds with their range.
"""
from __future__ import annotations

import argparse
import csv
import datetime
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drumsweep import engine  # noqa: E402
from drumsweep import kernels as k  # noqa: E402
from drumsweep.bench.lammps import (  # noqa: E402
    Law,
    lammps_atoms,
    lammps_executable,
    lammps_header,
    lammps_version,
    turning_drum,
)
from drumsweep.bench.markdown import fmt, new_figure, save_figure, table, with_block, write_atomically  # noqa: E402
from drumsweep.config import Scene, load_config  # noqa: E402
from drumsweep.scene import resolve  # noqa: E402

DOC = ROOT / "docs" / "scaling.md"
#: The summary goes into docs/benchmarks.md as this generated block (``drumsweep bench`` keeps it).
SUMMARY = ROOT / "docs" / "benchmarks.md"
SUMMARY_BLOCK = "bed-scaling"
FIGURE = ROOT / "docs" / "figures" / "bed_cost_vs_n.png"
BED = ROOT / "configs" / "beds" / "bed_d80.yaml"
BIG = ROOT / "configs" / "beds" / "bed_20000.yaml"
SECTIONS = ("lammps", "threads", "count", "big")
#: Drum diameters over particle diameters of the cost-against-N beds (fill 0.4: N = 198 ... 20,146).
RATIOS = (24, 34, 54, 80, 120, 170, 242)
#: The targets the report states met or not: drumsweep per particle-step against LAMMPS, two threads against one.
TARGET_RATIO = 8.0
TARGET_SPEEDUP = 1.6


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def bed_scene(ratio: float) -> Scene:
    """The bed of ``configs/beds/bed_d80.yaml`` in a drum of D/d = ``ratio`` (Froude 0.03)."""
    config = load_config(BED)
    diameter = ratio * config.scene.particles.diameter
    omega = math.sqrt(0.03 * config.scene.gravity / (diameter / 2))
    data = config.scene.model_dump(exclude_none=True)
    data["drum"] = {**data["drum"], "diameter": diameter, "omega": omega}
    return Scene.model_validate(data)


def timed_loop(scene, start, steps: int, threads: int = 1, path: str | None = None) -> float:
    """Seconds of ``steps`` steps of the time loop (``engine.run_kernel``, no early stop) from ``start``
    (``path``: the step path, ``engine.step_path``'s by default)."""
    pos, vel, spin, contacts = (a.copy() for a in start)
    params, iparams = engine.kernel_parameters(scene, n_steps=steps, stop_on=0)
    began = time.perf_counter()
    engine.run_kernel(pos, vel, spin, params, iparams, engine.contact_laws(scene), engine.particle_sizes(scene),
                      ring_capacity=engine.ring_capacity(scene), chunk_samples=engine.chunk_samples(scene),
                      contacts=contacts, threads=threads, path=path)
    return time.perf_counter() - began


def final_positions(scene, start, steps: int) -> np.ndarray:
    pos, vel, spin, contacts = (a.copy() for a in start)
    params, iparams = engine.kernel_parameters(scene, n_steps=steps, stop_on=0)
    engine.run_kernel(pos, vel, spin, params, iparams, engine.contact_laws(scene), contacts=contacts)
    return pos


# --------------------------------------------------------------------------- LAMMPS
def lammps_input(scene, pos, vel, spin, steps: int, atoms: bool = True) -> str:
    """LAMMPS's input of the bed: the settled particles, the paper's laws, the turning drum; the
    positions dumped at the start and after ``steps`` steps.  ``atoms`` False: the atoms' lines
    left out (for the report)."""
    law = Law(stiffness=scene.stiffness, restitution=scene.restitution, friction=scene.friction,
              wall_friction=scene.wall_friction)
    drum = scene.drum_radius
    skin = k.NEIGHBOUR_SKIN * scene.radius
    header = lammps_header(1.02 * drum, scene.dt)
    header = re.sub(r"^neighbor .*$", f"neighbor {skin:.17g} bin", header, flags=re.M)
    first = 1  # the region's speed is its angle's change over a step: 0 at the first step, so count from 1
    body = lammps_atoms(scene, pos, vel, spin) if atoms else "# create_atoms and set: one line per particle\n"
    return (header + body + turning_drum(law, scene, first)
            + f"dump end all custom {steps} end.dump id x y\ndump_modify end sort id format float %.17g\n"
            + f"thermo 0\nrun {steps}\n")


def run_lammps_timed(script: str, executable: str) -> tuple[float, np.ndarray]:
    """(LAMMPS's loop time [s], positions at the end (atoms, 2)) of an input, in a temporary folder."""
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as folder:
        Path(folder, "in.lmp").write_text(script)
        env = {**os.environ, "OMP_NUM_THREADS": "1"}
        done = subprocess.run([executable, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"],
                              cwd=folder, capture_output=True, text=True, env=env, check=False)
        log = Path(folder, "log.lammps").read_text() if Path(folder, "log.lammps").exists() else done.stderr
        if done.returncode != 0:
            raise RuntimeError("LAMMPS failed: " + " / ".join(log.splitlines()[-5:]))
        loop = float(re.search(r"Loop time of ([\d.eE+-]+) on 1 procs", log).group(1))
        lines = Path(folder, "end.dump").read_text().splitlines()
    last = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    count = int(lines[last - 5])
    pos = np.array([[float(v) for v in row.split()[1:3]] for row in lines[last + 1:last + 1 + count]])
    return loop, pos


def section_lammps(repeats: int, steps: int, cpu: int) -> dict:
    executable = lammps_executable()
    if executable is None:
        return {"skipped": "no lmp on PATH"}
    cpus = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {cpu})  # both codes on one processor (LAMMPS inherits it): cores may differ
    try:
        return {**lammps_rounds(executable, repeats, steps), "cpu": cpu}
    finally:
        os.sched_setaffinity(0, cpus)


def lammps_rounds(executable: str, repeats: int, steps: int) -> dict:
    scene = resolve(load_config(BED).scene)
    start = engine.start_with_contacts(scene)
    timed_loop(scene, start, 10)  # compile (or load) first: not timed
    timed_loop(scene, start, 10, path="many")
    script = lammps_input(scene, *start[:3], steps)
    ours, many, theirs = [], [], []
    lammps_end = None
    for _ in range(repeats):  # in turns: a slow spell of the machine hits both
        ours.append(timed_loop(scene, start, steps))
        many.append(timed_loop(scene, start, steps, path="many"))
        loop, lammps_end = run_lammps_timed(script, executable)
        theirs.append(loop)
    apart = float(np.max(np.hypot(*(final_positions(scene, start, steps) - lammps_end).T)))
    per = 1e9 / (steps * scene.count)
    return {"count": scene.count, "steps": steps, "dt": scene.dt, "ours_ns": [t * per for t in ours],
            "lammps_ns": [t * per for t in theirs], "ratios": [b / a for a, b in zip(ours, theirs, strict=True)],
            "many_ns": [t * per for t in many], "many_ratios": [b / a for a, b in zip(many, theirs, strict=True)],
            "apart_m": apart, "radius": scene.radius, "version": lammps_version(executable),
            "input": lammps_input(scene, *start[:3], steps, atoms=False)}


# --------------------------------------------------------------------------- drumsweep run
def drumsweep_run(config: Path, jobs: int, folder: Path, timed: bool = False) -> dict:
    """``drumsweep run config -j jobs`` in a fresh process (this tree's drumsweep): wall time, the
    run's ``wall_time_s``, and with ``timed`` the peak memory by ``/usr/bin/time -v``."""
    out = folder / f"out-j{jobs}-{time.monotonic_ns()}"
    command = [sys.executable, "-c", "from drumsweep.cli import main; main()", "run", str(config), "-o", str(out),
               "-j", str(jobs)]
    if timed:
        command = [shutil.which("time") or "/usr/bin/time", "-v", *command]
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    began = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env, check=False)
    wall = time.perf_counter() - began
    if done.returncode != 0:
        raise RuntimeError(f"drumsweep run failed:\n{done.stderr[-2000:]}")
    row = next(csv.DictReader((out / "results.csv").open()))
    result = {"wall_s": wall, "run_s": float(row["wall_time_s"]), "count": int(row["count"]),
              "outcome": {key: row[key] for key in ("form_of_motion", "dynamic_angle_deg", "steps")}}
    if timed:
        rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr)
        result["peak_mb"] = int(rss.group(1)) / 1024.0
    shutil.rmtree(out, ignore_errors=True)
    return result


def section_threads(repeats: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as folder:
        drumsweep_run(BED, 2, Path(folder))  # the first run compiles (or loads) the kernels: not counted
        drumsweep_run(BED, 1, Path(folder))
        runs = {1: [], 2: []}
        for _ in range(repeats):
            for jobs in (1, 2):
                runs[jobs].append(drumsweep_run(BED, jobs, Path(folder)))
    same = all(r["outcome"] == runs[1][0]["outcome"] for r in runs[1] + runs[2])
    return {"count": runs[1][0]["count"], "runs": runs, "same_outcome": same, "cores": os.cpu_count()}


#: Rounds of the N = 20,000 runs, -j 1 then -j 2 in each.
BIG_ROUNDS = 2


def section_big() -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-scaling-") as folder:
        drumsweep_run(BED, 2, Path(folder))  # the kernels compiled (or loaded) before: not counted
        runs = {1: [], 2: []}
        for _ in range(BIG_ROUNDS):  # in turns: a slow spell of the machine hits both
            for jobs in (1, 2):
                runs[jobs].append(drumsweep_run(BIG, jobs, Path(folder), timed=True))
        return runs


# --------------------------------------------------------------------------- cost against N
def section_count(repeats: int) -> list[dict]:
    threads_min = engine.THREADS_MIN_COUNT
    rows = []
    try:
        engine.THREADS_MIN_COUNT = 0  # two threads at every N: where do they pay?
        beds = []
        for ratio in RATIOS:
            scene = resolve(bed_scene(ratio))
            start = engine.start_with_contacts(scene, threads=2)
            steps = max(200, math.ceil(3.0e7 / scene.count))
            timed_loop(scene, start, 10, 1)
            timed_loop(scene, start, 10, 2)
            beds.append((ratio, scene, start, steps))
        times = {(ratio, threads): [] for ratio, *_ in beds for threads in (1, 2)}
        for _ in range(repeats):  # rounds over every N: a slow spell hits every N alike
            for ratio, scene, start, steps in beds:
                for threads in (1, 2):
                    times[(ratio, threads)].append(timed_loop(scene, start, steps, threads))
        for ratio, scene, _, steps in beds:
            per = 1e9 / (steps * scene.count)
            one = [t * per for t in times[(ratio, 1)]]
            two = [t * per for t in times[(ratio, 2)]]
            rows.append({"ratio": ratio, "count": scene.count, "steps": steps, "one_ns": one, "two_ns": two})
    finally:
        engine.THREADS_MIN_COUNT = threads_min
    return rows


def count_figure(rows: list[dict], path: Path) -> None:
    fig, ax = new_figure((6.0, 3.6))
    n = [r["count"] for r in rows]
    for key, label, marker in (("one_ns", "one thread", "o"), ("two_ns", "two threads", "s")):
        median = [statistics.median(r[key]) for r in rows]
        low = [min(r[key]) for r in rows]
        high = [max(r[key]) for r in rows]
        ax.errorbar(n, median, yerr=[np.subtract(median, low), np.subtract(high, median)], marker=marker,
                    capsize=3, label=label)
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("particles N (fill 0.4, D/d 24 ... 242)")
    ax.set_ylabel("ns per particle-step (wall)")
    ax.set_title("drumsweep's bed path: cost per particle-step against N")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save_figure(fig, path, dpi=120)


# --------------------------------------------------------------------------- report
def median_range(values, spec: str = ".3g") -> str:
    return f"{fmt(statistics.median(values), spec)} ({fmt(min(values), spec)} - {fmt(max(values), spec)})"


def report_lammps(r: dict) -> list[str]:
    if "skipped" in r:
        return ["## drumsweep against LAMMPS", "", f"Skipped: {r['skipped']}.", ""]
    ratio = statistics.median(r["ratios"])
    lines = ["## drumsweep against LAMMPS, one core each", "",
             f"The bed of `{BED.relative_to(ROOT)}`: N = {r['count']} rotating spheres, D/d 80, fill 0.4, "
             f"settled by drumsweep, then {r['steps']} steps of dt = {r['dt']:.4g} s from that state in both codes "
             f"(LAMMPS {r['version']}, one process; drumsweep's time loop on one thread, its samples and "
             f"observers included, compile excluded), in turns, {len(r['ratios'])} rounds, both on processor "
             f"{r['cpu']}.  Median (range):", ""]
    lines += table(["code", "ns per particle-step"],
                   [("drumsweep (its bed path, `kernels.advance_bed`)", median_range(r["ours_ns"])),
                    ("drumsweep's many-particle path (`kernels.advance_many`, the bed path's reference)",
                     median_range(r["many_ns"])),
                    ("LAMMPS", median_range(r["lammps_ns"])),
                    ("LAMMPS / drumsweep, round by round", median_range(r["ratios"], ".3g")),
                    ("LAMMPS / the many-particle path, round by round", median_range(r["many_ratios"], ".3g"))])
    lines += [f"- **drumsweep is {ratio:.2f}x LAMMPS per particle-step (target: {TARGET_RATIO:g}x): "
              f"{'met' if ratio >= TARGET_RATIO else 'NOT met'}.**",
              f"- The two codes' particles end at most {r['apart_m']:.3g} m apart "
              f"({r['apart_m'] / r['radius']:.3g} r) after the {r['steps']} steps: the same physics.", "",
              "LAMMPS's input (`scripts/bench_scaling.py`, `lammps_input`; the particles' lines left out):", "",
              "```", r["input"].rstrip(), "```", ""]
    return lines


def report_threads(r: dict) -> list[str]:
    runs = r["runs"]
    run_ratio = [a["run_s"] / b["run_s"] for a, b in zip(runs[1], runs[2], strict=True)]
    wall_ratio = [a["wall_s"] / b["wall_s"] for a, b in zip(runs[1], runs[2], strict=True)]
    speed = statistics.median(run_ratio)
    lines = ["## One bed run on both cores", "",
             f"`drumsweep run {BED.relative_to(ROOT)} -j 1` and `-j 2` (N = {r['count']}, 1 s; {r['cores']} cores), "
             f"in turns, {len(run_ratio)} rounds after one of each that compiles; median (range):", ""]
    lines += table(["", "-j 1", "-j 2", "-j 1 / -j 2, round by round"],
                   [("the command's wall time [s]", median_range([x["wall_s"] for x in runs[1]]),
                     median_range([x["wall_s"] for x in runs[2]]), median_range(wall_ratio)),
                    ("the run's time loop, wall_time_s [s]", median_range([x["run_s"] for x in runs[1]]),
                     median_range([x["run_s"] for x in runs[2]]), median_range(run_ratio))])
    lines += [f"- **Two threads run the bed's time loop {speed:.2f}x as fast as one (target: "
              f"{TARGET_SPEEDUP:g}x at N >= 2000): {'met' if speed >= TARGET_SPEEDUP else 'NOT met'}.**",
              f"- Every run has the same outcome: {'yes' if r['same_outcome'] else '**no**'}.", ""]
    return lines


def report_count(rows: list[dict], figure: Path | None) -> list[str]:
    one = [statistics.median(r["one_ns"]) for r in rows]
    lines = ["## Cost against N", "",
             "The same bed in drums of D/d " + ", ".join(str(r["ratio"]) for r in rows) + " (fill 0.4), settled, "
             "then the time loop for about 3e7 particle-steps from the settled state, on one thread and on two "
             "(two forced at every N here: a run takes them from `engine.THREADS_MIN_COUNT` = "
             f"{engine.THREADS_MIN_COUNT} particles on); rounds over every N; median (range):", ""]
    lines += table(["N", "D/d", "steps", "one thread [ns/particle-step]", "two threads", "one / two"],
                   [(r["count"], r["ratio"], r["steps"], median_range(r["one_ns"]), median_range(r["two_ns"]),
                     fmt(statistics.median(r["one_ns"]) / statistics.median(r["two_ns"]), ".2f")) for r in rows])
    slope = np.polyfit(np.log([r["count"] for r in rows]), np.log(one), 1)[0]
    lines += [f"- One thread: ns per particle-step ~ N^{slope:.3f} over N = {rows[0]['count']} ... "
              f"{rows[-1]['count']}; the largest is {max(one) / min(one):.2f}x the smallest.", ""]
    if figure is not None:
        lines += [f"![cost against N](figures/{figure.name})", ""]
    return lines


def report_big(r: dict) -> list[str]:
    count = r[1][0]["count"]
    lines = ["## A 1-s run of N = 20,000", "",
             f"`/usr/bin/time -v drumsweep run {BIG.relative_to(ROOT)} -j 1` and `-j 2` (N = {count}, 1 s after "
             f"0.5 s of settling, its trajectory stored every 0.01 s), in turns, {len(r[1])} rounds:", ""]
    lines += table(["round", "", "wall time [s]", "the run's time loop [s]", "ns per particle-step (time loop)",
                    "peak memory [MB]"],
                   [(round_ + 1, f"-j {jobs}", fmt(x["wall_s"], ".3g"), fmt(x["run_s"], ".3g"),
                     fmt(1e9 * x["run_s"] / (int(x["outcome"]["steps"]) * count), ".3g"), fmt(x["peak_mb"], ".4g"))
                    for round_ in range(len(r[1])) for jobs in (1, 2) for x in [r[jobs][round_]]])
    return lines


def summary(found: dict) -> str:
    """docs/benchmarks.md's block: each section's headline number, the details in docs/scaling.md."""
    lines = ["### Beds: against LAMMPS, on both cores, up to N = 20,000", "",
             f"From `{DOC.relative_to(ROOT)}` (its sections give every round, the inputs and the load):", ""]
    rows = []
    lam = found["lammps"]
    if "skipped" not in lam:
        rows.append((f"drumsweep against LAMMPS, N = {lam['count']}, one core each",
                     f"{fmt(statistics.median(lam['ours_ns']), '.3g')} against "
                     f"{fmt(statistics.median(lam['lammps_ns']), '.3g')} ns per particle-step: "
                     f"{statistics.median(lam['ratios']):.2f}x (target {TARGET_RATIO:g}x)"))
    runs = found["threads"]["runs"]
    speed = statistics.median([a["run_s"] / b["run_s"] for a, b in zip(runs[1], runs[2], strict=True)])
    rows.append((f"one bed run (N = {found['threads']['count']}, 1 s), -j 1 / -j 2",
                 f"{fmt(statistics.median([x['run_s'] for x in runs[1]]), '.3g')} s / "
                 f"{fmt(statistics.median([x['run_s'] for x in runs[2]]), '.3g')} s: {speed:.2f}x "
                 f"(target {TARGET_SPEEDUP:g}x)"))
    one = [statistics.median(r["one_ns"]) for r in found["count"]]
    rows.append((f"ns per particle-step, N = {found['count'][0]['count']} ... {found['count'][-1]['count']}, "
                 "one thread", f"{fmt(min(one), '.3g')} ... {fmt(max(one), '.3g')}"))
    for jobs, runs_ in found["big"].items():
        rows.append((f"1-s run of N = {runs_[0]['count']}, -j {jobs} (median of {len(runs_)})",
                     f"{fmt(statistics.median(x['wall_s'] for x in runs_), '.3g')} s wall, its time loop "
                     f"{fmt(statistics.median(x['run_s'] for x in runs_), '.3g')} s, peak memory "
                     f"{fmt(max(x['peak_mb'] for x in runs_), '.4g')} MB"))
    lines += table(["", "measured"], rows)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", choices=SECTIONS, help="a section; repeatable [default: all]")
    parser.add_argument("--repeats", type=int, default=5, help="rounds of each timing (default 5)")
    parser.add_argument("--steps", type=int, default=10000, help="steps of the LAMMPS comparison (default 10000)")
    parser.add_argument("--write", action="store_true", help=f"write {DOC.relative_to(ROOT)} and the figure")
    parser.add_argument("--cpu", type=int, default=None,
                        help="run every timing on this processor (LAMMPS and drumsweep's runs inherit it): the "
                             "cores of a shared machine need not be equally fast [default: the last one]")
    args = parser.parse_args(argv)
    cpu = sorted(os.sched_getaffinity(0))[-1] if args.cpu is None else args.cpu
    sections = args.only or list(SECTIONS)
    began = time.perf_counter()
    lines = [f"# The cost of a bed (generated by `python scripts/bench_scaling.py"
             f"{'' if args.only is None else ' --only ' + ' --only '.join(args.only)} --write`)", "",
             f"{datetime.date.today().isoformat()}, {platform.node()}, {os.cpu_count()} cores, "
             f"{platform.processor() or platform.machine()}; do not edit by hand.  The machine is shared: "
             "each section gives the load average (1, 5, 15 min) before and after it.", ""]
    found: dict[str, object] = {}

    def measured(name, result):
        found[name] = result
        return result

    runs = {"lammps": lambda: report_lammps(measured("lammps", section_lammps(args.repeats, args.steps, cpu))),
            "threads": lambda: report_threads(measured("threads", section_threads(args.repeats))),
            "big": lambda: report_big(measured("big", section_big()))}
    for name in SECTIONS:
        if name not in sections:
            continue
        before = load_average()
        if name == "count":
            rows = measured("count", section_count(max(1, args.repeats // 2)))
            if args.write:
                count_figure(rows, FIGURE)
            part = report_count(rows, FIGURE if args.write else None)
        else:
            part = runs[name]()
        lines += part[:2] + [f"Load average before: {before}, after: {load_average()}.", ""] + part[2:]
        print("\n".join(part), flush=True)
    lines += [f"({time.perf_counter() - began:.0f} s in all.)", ""]
    if args.write:
        write_atomically(DOC, "\n".join(lines))
        print(f"wrote {DOC}")
        if set(found) == set(SECTIONS):
            source = "`python scripts/bench_scaling.py --write`"
            write_atomically(SUMMARY, with_block(SUMMARY.read_text(), SUMMARY_BLOCK, source, summary(found)))
            print(f"wrote the block {SUMMARY_BLOCK} of {SUMMARY}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
