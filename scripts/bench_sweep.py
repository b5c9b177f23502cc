"""Benchmark of the sweep machinery (prints numbers, asserts nothing).

    python scripts/bench_sweep.py [--jobs 2] [--repeat 1] [--keep DIR] [--skip-critical-omega] [--per-run-only]
                                  [--out FILE.md]

1. configs/critical_omega.yaml (41 mu_w in [0.6, 1.0], Omega <= 80 rad/s, tolerance
   0.25 rad/s, time.end 10 s) with -j JOBS: wall time, runs, runs/s, disk size of the output
   folder, peak RSS of the parent and of the largest worker.  Target: < 60 s.
2. A grid of 200 short single-particle runs (10 mu_w x 20 Omega, the same physics as 1) with
   -j 1 and -j JOBS with each pool (fork: workers forked from the parent, the default on
   Linux; loky: fresh interpreters): runs/s and parallel efficiency
   = rate(JOBS) / (JOBS x rate(1)).  The RSS of a forked worker counts the pages it shares
   with the parent.
   Target: >= 80 %.  The same grid with early stop off (every run integrates the full 10 s)
   and 200 runs of 10 rotating particles show how the efficiency depends on the work per run.
3. The parent's own cost per run (resolve a scene, write one run file or append one line of
   runs.jsonl), which bounds how many runs per second any number of workers can deliver.
4. A worker's split of one run: kernel, the rest of ``run_scene`` (start state, outcomes,
   scene dict), and encoding what is stored (H5MD run file, or the runs.jsonl line of a run
   without a trajectory), against the target: work outside the kernel <= the kernel.

Every sweep runs as ``drumsweep run`` (``python -m drumsweep.cli run``) in a fresh folder and
is sampled with psutil every 20 ms (parent = that process, worker = any of its child
processes).  The wall time is the sweep's own, from the last line ``drumsweep run`` prints
(``SweepResult.wall_time_s``: planning, warm-up, pool start-up, runs, writes), without the
interpreter start-up.  Run it on a quiet machine (see the load
printed first).
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
import yaml

REPO = Path(__file__).resolve().parents[1]
#: The last line ``drumsweep run`` prints: runs, failed runs and the sweep's own wall time.
REPORT_LINE = re.compile(r"^drumsweep: (?P<runs>\d+) runs in .* \(\d+ computed, \d+ resumed, (?P<failed>\d+) failed\) "
                         r"in (?P<wall_s>[0-9.]+) s$", re.MULTILINE)
CRITICAL_OMEGA = REPO / "configs" / "critical_omega.yaml"

GRID = {
    "name": "bench-grid-200",
    "scene": {"time": {"end": 10.0}},
    "sweep": {"kind": "grid",
              "contact.wall_friction": {"start": 0.55, "stop": 1.0, "num": 10},
              "drum.omega": {"start": 5.0, "stop": 80.0, "num": 20}},
}


def folder_size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def run_sweep(config: Path, outdir: Path, jobs: int, repeat: int = 1, pool: str = "auto") -> dict:
    """Run one sweep ``repeat`` times in fresh folders; the fastest, with the peak memory of all."""
    best = None
    for _ in range(max(1, repeat)):
        shutil.rmtree(outdir, ignore_errors=True)
        m = _run_sweep_once(config, outdir, jobs, pool)
        if best is not None:
            m["peak_parent_mb"] = max(m["peak_parent_mb"], best["peak_parent_mb"])
            m["peak_worker_mb"] = max(m["peak_worker_mb"], best["peak_worker_mb"])
        if best is None or m["wall_s"] < best["wall_s"]:
            best = m
        else:
            best.update(peak_parent_mb=m["peak_parent_mb"], peak_worker_mb=m["peak_worker_mb"])
    return best


def _run_sweep_once(config: Path, outdir: Path, jobs: int, pool: str) -> dict:
    """Run one sweep in a subprocess; its report plus sampled peak memory."""
    cmd = [sys.executable, "-m", "drumsweep.cli", "run", str(config), "-o", str(outdir), "-j", str(jobs),
           "--no-progress", "--pool", pool]
    proc = psutil.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    peak_parent = peak_worker = 0
    workers_seen = set()
    while proc.poll() is None:
        try:
            peak_parent = max(peak_parent, proc.memory_info().rss)
            for child in proc.children(recursive=True):
                try:
                    peak_worker = max(peak_worker, child.memory_info().rss)
                    workers_seen.add(child.pid)
                except psutil.Error:
                    pass
        except psutil.Error:
            pass
        time.sleep(0.02)
    out, err = proc.communicate()
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{err.decode()}")
    report = REPORT_LINE.search(out.decode())
    if report is None:
        raise SystemExit(f"{' '.join(cmd)}: no report line in its output:\n{out.decode()}")
    return {
        "wall_s": float(report["wall_s"]),
        "runs": int(report["runs"]),
        "failed": int(report["failed"]),
        "peak_parent_mb": peak_parent / 2**20,
        "peak_worker_mb": peak_worker / 2**20,
        "processes": len(workers_seen),
        "disk_mb": folder_size(outdir) / 2**20,
    }


def parent_cost_per_run(samples: int = 60) -> dict:
    """Time the serial work per run: resolve one scene (parent), encode its stored form
    (worker), write the bytes (parent); and a worker's split of one run (medians)."""
    import statistics

    from drumsweep import store
    from drumsweep.compilation import warm_up
    from drumsweep.config import parse_config, scene_with
    from drumsweep.engine import run_scene
    from drumsweep.scene import resolve

    warm_up()
    base = parse_config({}).scene
    scenes = [scene_with(base, {"contact.wall_friction": 0.9, "drum.omega": 10.0 + 0.1 * i}) for i in range(samples)]
    began = time.perf_counter()
    resolved = [resolve(s) for s in scenes]
    resolve_ms = (time.perf_counter() - began) / samples * 1e3
    split = {}
    for keep in (True, False):  # a worker's run_scene as a sweep calls it, with and without a trajectory
        kernel, whole = [], []
        for scene in resolved[:20]:
            fresh = resolve(scene_with(base, {"contact.wall_friction": 0.9, "drum.omega": scene.omega}))  # no cached id
            began = time.perf_counter()
            result = run_scene(fresh, keep_trajectory=keep)
            whole.append((time.perf_counter() - began) * 1e3)
            kernel.append(result.outcome["wall_time_s"] * 1e3)
        split[keep] = (statistics.median(kernel), statistics.median(whole))
    result = run_scene(resolved[0])
    timings = {}
    for name, encode in (("encode_ms", lambda: store.encode_run(result, trajectory_stride=50)),
                         ("encode_record_ms", lambda: store.encode_run_record(result))):
        times = []
        for _ in range(samples):
            began = time.perf_counter()
            encoded = encode()
            times.append((time.perf_counter() - began) * 1e3)
        timings[name] = statistics.median(times)
    encoded = store.encode_run(result, trajectory_stride=50)
    record = store.encode_run_record(result)
    with tempfile.TemporaryDirectory() as tmp:
        folder = store.OutputFolder(tmp)
        folder.ensure()
        began = time.perf_counter()
        for i in range(samples):
            store.write_run_bytes(folder, f"bench{i:04d}", encoded)
        write_ms = (time.perf_counter() - began) / samples * 1e3
        began = time.perf_counter()
        for _ in range(0, samples, 8):  # the parent appends a task's records at once; tasks of 8 here
            store.append_run_records(folder, [record] * 8)
        append_ms = (time.perf_counter() - began) / samples * 1e3
    return {"resolve_ms": resolve_ms, "write_run_ms": write_ms, "append_record_ms": append_ms, **timings,
            "kernel_ms": split[True][0], "run_scene_ms": split[True][1],
            "kernel_ms_no_traj": split[False][0], "run_scene_ms_no_traj": split[False][1]}


def mean_worker_time_ms(outdir: Path) -> float:
    import pandas as pd

    return float(pd.read_csv(outdir / "results.csv")["wall_time_s"].mean() * 1e3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--keep", type=Path, default=None, help="keep the output folders here")
    parser.add_argument("--skip-critical-omega", action="store_true")
    parser.add_argument("--per-run-only", action="store_true", help="only sections 3 and 4 (a few seconds)")
    parser.add_argument("--repeat", type=int, default=1, help="run each sweep this often, keep the fastest")
    parser.add_argument("--out", type=Path, default=None, help="also write what is printed to this Markdown file")
    args = parser.parse_args()
    if args.out is not None:
        sys.stdout = _Tee(sys.stdout)
    try:
        _measure(args)
    finally:
        if args.out is not None:
            tee, sys.stdout = sys.stdout, sys.stdout.stream
            args.out.write_text(
                "# Sweep benchmark\n\nPrinted by `python scripts/bench_sweep.py --out "
                f"{args.out}` on {time.strftime('%Y-%m-%d %H:%M')} (a real run).\n\n```text\n"
                f"{tee.text().strip()}\n```\n")


class _Tee:
    """stdout that also keeps what was printed."""

    def __init__(self, stream):
        self.stream, self.parts = stream, []

    def write(self, text: str) -> int:
        self.parts.append(text)
        return self.stream.write(text)

    def flush(self) -> None:
        self.stream.flush()

    def text(self) -> str:
        return "".join(self.parts)


def _measure(args: argparse.Namespace) -> None:
    jobs = args.jobs

    load = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="drumsweep-bench-"))
    root.mkdir(parents=True, exist_ok=True)

    if not args.skip_critical_omega and not args.per_run_only:
        out = root / "critical_omega"
        shutil.rmtree(out, ignore_errors=True)
        m = run_sweep(CRITICAL_OMEGA, out, jobs, args.repeat)
        print(f"\n1. configs/critical_omega.yaml, -j {jobs}")
        print(f"   wall time        {m['wall_s']:.1f} s   (target < 60 s: {'met' if m['wall_s'] < 60 else 'NOT met'})")
        print(f"   runs             {m['runs']} ({m['failed']} failed), {m['runs'] / m['wall_s']:.1f} runs/s")
        print(f"   disk             {m['disk_mb']:.1f} MB ({m['disk_mb'] * 1024 / m['runs']:.0f} kB per run)")
        print(f"   peak RSS         parent {m['peak_parent_mb']:.0f} MB, largest worker {m['peak_worker_mb']:.0f} MB "
              f"(budgets 1000 / 500 MB)")
        print(f"   mean run compute {mean_worker_time_ms(out):.1f} ms (in the worker)")

    grid_path = root / "grid200.yaml"
    flat_path = root / "grid200_no_early_stop.yaml"
    grid_path.write_text(yaml.safe_dump(GRID, sort_keys=False))
    flat = {**GRID, "name": "bench-grid-200-full-length",
            "scene": {"time": {"end": 10.0}, "outcome": {"early_stop": False}}}
    flat_path.write_text(yaml.safe_dump(flat, sort_keys=False))
    ring_path = root / "grid200_ring.yaml"
    ring = {"name": "bench-grid-200-rings",
            "scene": {"drum": {"omega": 50.0}, "particles": {"count": 10, "rotating": True},
                      "time": {"end": 2.0, "settle_time": 0.2}, "outcome": {"early_stop": False}},
            "sweep": {"kind": "grid", "seed": {"start": 1, "stop": 200, "num": 200}}}
    ring_path.write_text(yaml.safe_dump(ring, sort_keys=False))
    big_path = root / "grid1000.yaml"
    big = {**GRID, "name": "bench-grid-1000",
           "sweep": {**GRID["sweep"], "contact.wall_friction": {"start": 0.5, "stop": 1.0, "num": 50}}}
    big_path.write_text(yaml.safe_dump(big, sort_keys=False))
    variants = (
        ("single particle, early stop on (as in 1.)", grid_path),
        ("the same physics, 1000 runs (50 mu_w x 20 Omega): process start-up amortised", big_path),
        ("single particle, early stop off (full 10 s per run)", flat_path),
        ("10 rotating particles, 2 s, early stop off (for contrast: compute-bound)", ring_path),
    )
    for label, path in variants if not args.per_run_only else ():
        settings = [(1, "auto"), (jobs, "fork"), (jobs, "loky")]
        measured = {}
        for j, pool in settings:
            out = root / f"{path.stem}_j{j}_{pool}"
            shutil.rmtree(out, ignore_errors=True)
            m = run_sweep(path, out, j, args.repeat, pool)
            measured[j, pool] = (m, m["runs"] / m["wall_s"], mean_worker_time_ms(out))
        print(f"\n2. grid of {measured[1, 'auto'][0]['runs']} runs: {label}")
        rate_one = measured[1, "auto"][1]
        for j, pool in settings:
            m, rate, compute = measured[j, pool]
            what = f"-j {j}" if j == 1 else f"-j {j} --pool {pool}"
            line = (f"   {what:<18} {m['wall_s']:6.2f} s, {rate:6.1f} runs/s, mean run compute {compute:.1f} ms, "
                    f"peak RSS parent {m['peak_parent_mb']:.0f} MB / worker {m['peak_worker_mb']:.0f} MB, "
                    f"disk {m['disk_mb']:.1f} MB")
            if j > 1:
                efficiency = rate / (j * rate_one)
                line += f"\n   {'':<18} parallel efficiency {efficiency:.0%} " \
                        f"(target >= 80 %: {'met' if efficiency >= 0.8 else 'NOT met'})"
            print(line)

    cost = parent_cost_per_run()
    serial = cost["resolve_ms"] + cost["write_run_ms"]
    serial_table = cost["resolve_ms"] + cost["append_record_ms"]
    print("\n3. parent's serial work per run (bounds runs/s whatever the number of workers)")
    print(f"   resolve a scene  {cost['resolve_ms']:.2f} ms")
    print(f"   write a run file {cost['write_run_ms']:.2f} ms (bytes encoded by the worker, fsync + rename)")
    print(f"   append a run-table line {cost['append_record_ms']:.3f} ms (output.trajectory: false; "
          "one append + fsync per task of 8)")
    print(f"   -> at most {1e3 / serial:.0f} runs/s from one parent with run files, "
          f"{1e3 / serial_table:.0f} runs/s without trajectories")
    print("\n4. a worker's work per run (mu_w 0.9, Omega 10; medians of 20 runs)")
    for label, kernel, whole, encode, name in (
        ("trajectory every 50th sample", cost["kernel_ms"], cost["run_scene_ms"], cost["encode_ms"],
         "encode its H5MD file"),
        ("no trajectory (output.trajectory: false)", cost["kernel_ms_no_traj"], cost["run_scene_ms_no_traj"],
         cost["encode_record_ms"], "encode its runs.jsonl line"),
    ):
        outside = whole - kernel + encode
        print(f"   {label}: kernel {kernel:.2f} ms, run_scene with outcomes {whole:.2f} ms "
              f"({whole - kernel:.2f} ms outside the kernel), {name} {encode:.2f} ms")
        print(f"      -> work outside the kernel {outside:.2f} ms = {outside / kernel:.2f} x the kernel "
              f"(target <= 1: {'met' if outside <= kernel else 'NOT met'})")
    if not args.keep:
        shutil.rmtree(root, ignore_errors=True)
    else:
        print(f"\noutput folders kept in {root}")


if __name__ == "__main__":
    main()
