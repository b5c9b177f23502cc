"""Tests of drumsweep.search, drumsweep.sweep and drumsweep.executor.

Search bookkeeping on made-up outcomes first (no simulation), then the two adaptive searches
on the real model (Omega_c between the contact-over-the-top speed and the paper's values,
N_c against long runs), then the machinery: identical
results from -j 1, -j 2 and a Dask cluster, resume after SIGKILL, clean stop on SIGTERM, and
the folder lock.  The whole file takes about a minute on 2 cores.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from drumsweep import store
from drumsweep.config import ConfigError, parse_config
from drumsweep.executor import make_tasks
from drumsweep.scene import SceneError, resolve
from drumsweep.search import CountCurve, OmegaCurve, plan, trajectory_stride
from drumsweep.sweep import _Interrupts, execute

REPO = Path(__file__).resolve().parents[1]


def _cfg(data: dict):
    return parse_config(data)


def _results(outdir: Path) -> pd.DataFrame:
    """results.csv without the one column that differs between identical runs."""
    return store.load_results(store.OutputFolder(outdir)).drop(columns=["wall_time_s"])


def _write_config(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _sweep_subprocess(config: Path, outdir: Path, jobs: int, pool: str = "auto") -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "drumsweep.cli", "run", str(config), "-o", str(outdir), "-j", str(jobs),
         "--no-progress", "--pool", pool],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO,
    )


def _wait_for_run_files(outdir: Path, count: int, proc: subprocess.Popen, timeout: float = 60.0) -> list[Path]:
    deadline = time.monotonic() + timeout
    runs = outdir / "runs"
    while time.monotonic() < deadline:
        files = sorted(runs.glob("*.h5")) if runs.is_dir() else []
        if len(files) >= count:
            return files
        if proc.poll() is not None:
            pytest.fail(f"sweep ended before {count} run files existed: {proc.stderr.read().decode()}")
        time.sleep(0.005)
    pytest.fail(f"no {count} run files within {timeout} s")


# --------------------------------------------------------------------------- bookkeeping
def _omega_outcome(centrifugal: bool, regime: str = "III") -> dict:
    return {"status": "ok", "centrifugal": centrifugal, "regime": regime if centrifugal else "I",
            "t_centrifugal_s": 0.0 if centrifugal else math.nan, "revolutions_to_centrifugal": 0.0}


def _drive(curve: OmegaCurve, centrifugal_at) -> int:
    rounds = 0
    curve.advance()
    while curve.pending():
        for omega in curve.pending():
            curve.record(omega, _omega_outcome(centrifugal_at(omega)))
        curve.advance()
        rounds += 1
    return rounds


COARSE = [5.0 + 5.0 * i for i in range(16)]  # 5 .. 80 rad/s


def test_omega_curve_bisects_the_lowest_bracket_to_the_tolerance():
    curve = OmegaCurve(0.9, COARSE, tolerance=0.25)
    rounds = _drive(curve, lambda om: om >= 14.8)
    row = curve.summary_row()
    assert rounds == 1 + 5  # coarse scan, then 5 halvings of 5 rad/s to 0.156 rad/s
    assert row["runs"] == 16 + 5
    assert row["omega_low"] < 14.8 <= row["omega_c"] == row["omega_high"]
    assert row["omega_high"] - row["omega_low"] <= 0.25
    assert row["omega_c"] == pytest.approx(14.84375)
    assert row["regime"] == "III" and row["non_monotone"] == "" and row["complete"]


def test_omega_curve_regime_one_two_and_edge_cases():
    never = OmegaCurve(0.5, COARSE, 0.25)
    _drive(never, lambda om: False)
    row = never.summary_row()
    assert row["regime"] == "I" and math.isnan(row["omega_c"]) and row["omega_low"] == 80.0 and row["runs"] == 16

    at_min = OmegaCurve(1.0, COARSE, 0.25)
    _drive(at_min, lambda om: True)
    row = at_min.summary_row()
    assert row["omega_c"] == 5.0 and math.isnan(row["omega_low"]) and row["runs"] == 16
    assert "omega.min" in row["notes"]

    late = OmegaCurve(0.68, COARSE, 0.25)
    late.advance()
    while late.pending():
        for om in late.pending():
            late.record(om, _omega_outcome(om >= 30.0 and om != 45.0, regime="II"))
        late.advance()
    row = late.summary_row()
    assert row["regime"] == "II" and row["omega_c"] == 30.0  # 30 is a coarse point: no bisection below 25
    assert row["non_monotone"] == "45"  # reported, not hidden


def test_count_curve_finds_the_smallest_successful_count():
    seeds = [1, 2, 3]

    def drive(curve, fraction_at):
        curve.advance()
        while curve.pending():
            for n, seed in curve.pending():
                state = "centrifugal" if seed <= 3 * fraction_at(n) else "not_centrifugal"
                curve.record(n, seed, {"state": state, "orbit_rate": 1.0})
            curve.advance()
        return curve.summary_row(0.10, 0.01)

    row = drive(CountCurve(0.25, 0.5, 2, 28, seeds, 0.5), lambda n: 1.0 if n >= 12 else (1 / 3 if n >= 9 else 0.0))
    assert row["n_c"] == 12 and row["n_c_analytic"] == 12 and row["n_c_bound"] == pytest.approx(11.57, abs=0.01)
    fractions = dict(item.split(":") for item in row["fractions"].split(";"))
    assert fractions["28"] == "1" and fractions["11"] == "0.3333" and row["runs"] == 3 * len(fractions)

    none = drive(CountCurve(0.0, 0.2, 2, 28, seeds, 0.5), lambda n: 0.0)
    assert none["n_c"] is pd.NA and none["n_c_high"] is pd.NA and none["complete"]
    # 0 of 3 still has a Wilson upper bound of 0.56: no N is excluded, so n_c_low goes down to
    # count.min, bisecting 28 -> 14 -> 7 -> 4 -> 2
    assert none["n_c_low"] == 2 and none["runs"] == 3 * 5

    low = drive(CountCurve(0.5, 0.9, 2, 28, seeds, 0.5), lambda n: 1.0)
    assert low["n_c"] == 2


def test_tasks_cover_every_scene_once_and_batch_short_runs():
    base = _cfg({"scene": {"time": {"end": 1.0}}}).scene
    scenes = [resolve(base.model_copy(update={"seed": s})) for s in range(100)]
    tasks = make_tasks(scenes, workers=2)
    flat = [s for task in tasks for s in task]
    assert sorted(s.seed for s in flat) == list(range(100))
    assert 8 <= len(tasks) < 100  # batched, and enough tasks to balance two workers
    assert [len(t) for t in make_tasks(scenes[:5], workers=1)] == [1] * 5


def test_pool_choice():
    import threading

    from drumsweep.cli import run
    from drumsweep.executor import POOLS, ForkExecutor, InProcessExecutor, LokyExecutor, open_executor

    assert tuple(next(p for p in run.params if p.name == "pool").type.choices) == POOLS  # kept in step

    assert isinstance(open_executor(1), InProcessExecutor)
    assert isinstance(open_executor(2, pool="fork"), ForkExecutor)  # not started: nothing forked
    assert isinstance(open_executor(2, pool="loky"), LokyExecutor)
    with pytest.raises(ConfigError, match="--pool"):
        open_executor(2, pool="threads")
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:  # another thread might hold a lock at fork time: auto does not fork
        assert isinstance(open_executor(2), LokyExecutor)
    finally:
        stop.set()
        other.join()


def test_trajectory_stride_defaults():
    sweep = {"kind": "grid", "drum.omega": [10.0]}
    assert trajectory_stride(_cfg({})) == 1  # one scene: every sample
    assert trajectory_stride(_cfg({"sweep": sweep})) == 50  # sweeps: 0.05 s / 1 ms
    assert trajectory_stride(_cfg({"sweep": sweep, "output": {"trajectory_interval": 0.01}})) == 10
    assert trajectory_stride(_cfg({"sweep": sweep, "output": {"trajectory": False}})) is None
    with pytest.raises(ConfigError, match="output.trajectory_interval"):
        trajectory_stride(_cfg({"sweep": sweep, "output": {"trajectory_interval": 1e-4}}))


def test_bad_input_raises_before_anything_is_written(tmp_path):
    out = tmp_path / "out"
    bad_value = _cfg({"sweep": {"kind": "critical_omega", "wall_friction": [0.5, -0.1]}})
    with pytest.raises(ConfigError, match="wall_friction"):
        execute(bad_value, out, jobs=1, progress=False)
    bad_dt = _cfg({"scene": {"time": {"dt": 1e-3}}, "sweep": {"kind": "grid", "drum.omega": [10.0, 20.0]}})
    with pytest.raises(SceneError, match="scene.time.dt"):
        execute(bad_dt, out, jobs=1, progress=False)
    bad_count = _cfg({"sweep": {"kind": "critical_n", "wall_friction": [0.5], "count": {"min": 9, "max": 4}}})
    with pytest.raises(ConfigError, match="sweep.count"):
        execute(bad_count, out, jobs=1, progress=False)
    with pytest.raises(ConfigError, match="jobs"):
        execute(_cfg({}), out, jobs=0, progress=False)
    assert not out.exists()


# --------------------------------------------------------------------------- the searches on the model
@pytest.fixture(scope="module")
def critical_omega(tmp_path_factory):
    config = _cfg({
        "name": "test-critical-omega",
        "sweep": {"kind": "critical_omega", "wall_friction": [0.5, 0.9, 1.0],
                  "omega": {"min": 5.0, "max": 80.0, "tolerance": 0.25}},
    })
    out = tmp_path_factory.mktemp("critical_omega")
    report = execute(config, out, jobs=2, progress=False)
    return report, store.load_summary(store.OutputFolder(out)).set_index("wall_friction"), out


def test_critical_omega_regimes_match_the_paper(critical_omega):
    # Measured (model version 2, default criterion): mu_w 0.9 and 1.0 centrifugal from the
    # start (regime III) at about 15.6 and 15.3 rad/s; 0.5 never (regime I).
    report, summary, _ = critical_omega
    assert summary.loc[0.5, "regime"] == "I" and math.isnan(summary.loc[0.5, "omega_c"])
    for mu_w in (0.9, 1.0):
        row = summary.loc[mu_w]
        assert row["regime"] == "III"
        assert 13.3 <= row["omega_c"] <= 16.5
        assert row["omega_high"] - row["omega_low"] <= 0.25
        assert row["revolutions_to_centrifugal"] <= 1.0
    assert summary.loc[0.9, "omega_c"] >= summary.loc[1.0, "omega_c"]  # more friction, earlier
    assert report.runs_total == summary["runs"].sum() == 16 + 2 * (16 + 5)
    assert report.runs_failed == 0


def test_critical_omega_files(critical_omega):
    report, summary, out = critical_omega
    folder = store.OutputFolder(out)
    results = store.load_results(folder)
    assert len(results) == report.runs_total == len(list(folder.runs_dir.glob("*.h5")))
    assert list(results.columns[:5]) == ["run_id", "protocol", "ramp_rate", "wall_friction", "omega"]
    assert set(results["protocol"]) == {"impulsive"} and results["ramp_rate"].isna().all()
    assert results[["wall_friction", "omega"]].apply(tuple, axis=1).is_monotonic_increasing
    record = yaml.safe_load(folder.sweep_yaml.read_text())
    assert record["scene_overrides"] == {"particles.count": 1, "particles.rotating": False}
    assert record["resolved_scene"]["time"]["dt"] > 0 and "dt_stability_normal" in record["resolved_scene"]["limits"]
    assert record["config"]["sweep"]["kind"] == "critical_omega"
    # a sweep stores every 50th sample (0.05 s)
    traj = store.read_trajectory(folder.run_path(results.run_id[0]))
    assert traj.time[1] - traj.time[0] == pytest.approx(0.05)


def _critical_n_config(**outcome):
    scene = {
        "drum": {"diameter": 0.10, "omega": 50.0},
        "particles": {"diameter": 0.01, "rotating": True},
        "time": {"end": 10.0},
    }
    if outcome:
        scene["outcome"] = outcome
    return _cfg({
        "name": "test-critical-n",
        "scene": scene,
        "sweep": {"kind": "critical_n", "wall_friction": [0.5, 0.6], "friction": [0.25], "seeds": [1, 2, 3, 4, 5],
                  "count": {"min": 2, "max": 20}},
    })


@pytest.mark.slow
def test_critical_n_at_10_s_contains_the_long_run_answer(tmp_path):
    # The ring criterion (default min_orbit_rate 0.5, held 4 revolutions): runs of 100 s give
    # N_c = 6 at mu = 0.25 for mu_w 0.5 and 0.6, intervals [6, 7] and [5, 7]
    # (scripts/nc_convergence.py, docs/thresholds.md).  The default 10 s runs must agree.
    execute(_critical_n_config(), tmp_path, jobs=2, progress=False)
    summary = store.load_summary(store.OutputFolder(tmp_path)).set_index("wall_friction")
    assert summary.loc[0.5, "n_c_analytic"] == 12 and summary.loc[0.6, "n_c_analytic"] == 11
    for mu_w in (0.5, 0.6):
        row = summary.loc[mu_w]
        assert row["n_c_low"] <= 6 <= row["n_c_high"]
        assert row["n_c_high"] - row["n_c_low"] <= 3
        assert row["n_c_low"] <= row["n_c"] <= row["n_c_high"]
    assert summary["complete"].all()


@pytest.mark.slow
def test_critical_n_depends_on_the_centrifugal_criterion(tmp_path):
    # Co-rotation (min_orbit_rate 0.9): a ring rolling along the wall does not count until its
    # spin has decayed, which takes tens of seconds; at 10 s N_c is 10 for both mu_w (measured,
    # scripts/nc_convergence.py), against 6 for the ring criterion and after 100 s.
    execute(_critical_n_config(min_orbit_rate=0.9), tmp_path, jobs=2, progress=False)
    summary = store.load_summary(store.OutputFolder(tmp_path)).set_index("wall_friction")
    assert summary.loc[0.5, "n_c"] >= 8 and summary.loc[0.6, "n_c"] >= 8


# --------------------------------------------------------------------------- fan-out, resume, interrupts
GRID = {
    "name": "test-grid",
    "scene": {"time": {"end": 3.0}},
    "sweep": {"kind": "grid", "contact.wall_friction": [0.5, 0.7, 0.9],
              "drum.omega": {"start": 10.0, "stop": 30.0, "num": 4}},
}


@pytest.mark.slow
def test_grid_results_identical_with_one_two_jobs_both_pools_and_dask(tmp_path):
    from distributed import LocalCluster

    config = _cfg(GRID)
    execute(config, tmp_path / "j1", jobs=1, progress=False)
    execute(config, tmp_path / "j2", jobs=2, progress=False, pool="fork")
    execute(config, tmp_path / "j2-loky", jobs=2, progress=False, pool="loky")
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        report = execute(config, tmp_path / "dask", scheduler=cluster.scheduler_address, progress=False)
    assert report.runs_done == 12
    one, two, loky, dask = (_results(tmp_path / name) for name in ("j1", "j2", "j2-loky", "dask"))
    assert len(one) == 12 and list(one.columns[:3]) == ["run_id", "contact.wall_friction", "drum.omega"]
    pd.testing.assert_frame_equal(one, two)
    pd.testing.assert_frame_equal(one, loky)
    pd.testing.assert_frame_equal(one, dask)
    for name in ("j1", "j2", "j2-loky", "dask"):
        summary = (tmp_path / name / "summary.csv").read_text()
        assert summary == (tmp_path / "j1" / "summary.csv").read_text()
    assert one.centrifugal.any() and not one.centrifugal.all()


def test_single_scene_stores_every_sample(tmp_path):
    config = _cfg({"scene": {"drum": {"omega": 10.0}, "time": {"end": 0.5}, "outcome": {"early_stop": False}}})
    report = execute(config, tmp_path, jobs=2, progress=False)
    assert (report.runs_total, report.runs_done) == (1, 1)
    folder = store.OutputFolder(tmp_path)
    results = store.load_results(folder)
    traj = store.read_trajectory(folder.run_path(results.run_id[0]))
    assert len(traj.time) == 501  # t = 0 .. 0.5 s every 1 ms
    assert len(store.load_summary(folder)) == 1


def test_locked_folder_refuses_and_rerun_skips_everything(tmp_path):
    config = _cfg(GRID)
    with store.OutputFolder(tmp_path).lock():
        with pytest.raises(store.FolderLocked):
            execute(config, tmp_path, jobs=1, progress=False)
    first = execute(config, tmp_path, jobs=1, progress=False)
    again = execute(config, tmp_path, jobs=2, progress=False)
    assert (first.runs_done, first.runs_skipped) == (12, 0)
    assert (again.runs_total, again.runs_done, again.runs_skipped) == (12, 0, 12)
    redo = execute(config, tmp_path, jobs=2, progress=False, resume=False)
    assert (redo.runs_done, redo.runs_skipped) == (12, 0)


SLOW_GRID = {  # 40 runs of ~0.1 s each: long enough to interrupt halfway
    "name": "test-interrupt",
    "scene": {"drum": {"omega": 20.0}, "particles": {"count": 10, "rotating": True},
              "time": {"end": 4.0, "settle_time": 0.2}, "outcome": {"early_stop": False}},
    "sweep": {"kind": "grid", "seed": {"start": 1, "stop": 40, "num": 40}},
}


@pytest.mark.parametrize("jobs", [1, 2])
@pytest.mark.slow
def test_sigkill_then_rerun_recomputes_nothing_finished(tmp_path, jobs):
    psutil = pytest.importorskip("psutil")
    config_path = _write_config(tmp_path / "grid.yaml", SLOW_GRID)
    out = tmp_path / "killed"
    proc = _sweep_subprocess(config_path, out, jobs=jobs)
    try:
        _wait_for_run_files(out, 8, proc)
        workers = psutil.Process(proc.pid).children(recursive=True)
    finally:
        proc.kill()
        proc.wait()
    assert bool(workers) == (jobs > 1)
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"workers outlived their killed parent: {alive}"  # they would hold the lock
    finished = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "runs").glob("*.h5")}
    assert 8 <= len(finished) < 40

    config = _cfg(SLOW_GRID)
    report = execute(config, out, jobs=2, progress=False)
    assert report.runs_skipped == len(finished)
    assert report.runs_done == 40 - len(finished)
    for name, stamp in finished.items():
        path = out / "runs" / name
        assert (path.stat().st_ino, path.stat().st_mtime_ns) == stamp, f"{name} was rewritten"
    assert not list((out / "runs").glob(".*tmp"))

    execute(config, tmp_path / "whole", jobs=2, progress=False)
    pd.testing.assert_frame_equal(_results(out), _results(tmp_path / "whole"))
    assert (out / "summary.csv").read_text() == (tmp_path / "whole" / "summary.csv").read_text()


def _table_ids(outdir: Path) -> list[str]:
    """Run ids of the complete lines of runs.jsonl (a sweep without trajectories)."""
    path = outdir / store.RUN_TABLE
    if not path.is_file():
        return []
    data = path.read_bytes()
    return [json.loads(line)["run_id"] for line in data[: data.rfind(b"\n") + 1].splitlines()]


def test_sweep_without_trajectories_writes_one_run_table_and_resumes(tmp_path):
    config = _cfg({**GRID, "output": {"trajectory": False}})
    first = execute(config, tmp_path, jobs=2, progress=False)
    assert (first.runs_total, first.runs_done) == (12, 12)
    assert not (tmp_path / "runs").exists()  # no per-run file
    results = store.load_results(store.OutputFolder(tmp_path))
    assert sorted(_table_ids(tmp_path)) == sorted(results.run_id)
    again = execute(config, tmp_path, jobs=2, progress=False)
    assert (again.runs_done, again.runs_skipped) == (0, 12)
    row = store.read_outcome(store.OutputFolder(tmp_path).run_path(results.run_id[0]))
    assert row["state"] == results.state[0] and row["wall_time_s"] == results.wall_time_s[0]
    with_files = execute(_cfg(GRID), tmp_path / "files", jobs=2, progress=False)
    assert with_files.runs_done == 12
    pd.testing.assert_frame_equal(_results(tmp_path), _results(tmp_path / "files"))


def test_sigkill_without_trajectories_keeps_every_finished_run(tmp_path):
    psutil = pytest.importorskip("psutil")
    data = {**SLOW_GRID, "output": {"trajectory": False}}
    config_path = _write_config(tmp_path / "grid.yaml", data)
    out = tmp_path / "killed"
    proc = _sweep_subprocess(config_path, out, jobs=2)
    try:
        deadline = time.monotonic() + 60
        while len(_table_ids(out)) < 8 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.005)
        workers = psutil.Process(proc.pid).children(recursive=True)
    finally:
        proc.kill()
        proc.wait()
    psutil.wait_procs(workers, timeout=10)
    finished = _table_ids(out)
    assert 8 <= len(finished) < 40
    assert store.OutputFolder(out).finished_run_ids() == set(finished)
    report = execute(_cfg(data), out, jobs=2, progress=False)
    assert (report.runs_skipped, report.runs_done) == (len(finished), 40 - len(finished))
    assert sorted(_table_ids(out)) == sorted(store.load_results(store.OutputFolder(out)).run_id)
    execute(_cfg(data), tmp_path / "whole", jobs=2, progress=False)
    pd.testing.assert_frame_equal(_results(out), _results(tmp_path / "whole"))


@pytest.mark.parametrize("pool", ["fork", "loky"])
@pytest.mark.slow
def test_sigterm_stops_workers_and_keeps_finished_runs(tmp_path, pool):
    psutil = pytest.importorskip("psutil")
    config_path = _write_config(tmp_path / "grid.yaml", SLOW_GRID)
    out = tmp_path / "terminated"
    proc = _sweep_subprocess(config_path, out, jobs=2, pool=pool)
    try:
        _wait_for_run_files(out, 4, proc)
        workers = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr.decode()
    assert workers, "the pool had no worker processes"
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"workers still running after SIGTERM: {alive}"
    files = sorted(p.stem for p in (out / "runs").glob("*.h5"))
    assert 4 <= len(files) < 40
    assert not list((out / "runs").glob(".*tmp"))
    results = store.load_results(store.OutputFolder(out))
    assert sorted(results.run_id) == files  # results.csv holds exactly the finished runs
    # and the lock went with the process
    with store.OutputFolder(out).lock():
        pass


@pytest.mark.parametrize("pool", ["fork", "loky"])
@pytest.mark.slow
def test_a_killed_worker_ends_the_sweep_with_a_message_and_a_rerun_resumes(tmp_path, pool):
    psutil = pytest.importorskip("psutil")
    config_path = _write_config(tmp_path / "grid.yaml", SLOW_GRID)
    out = tmp_path / "lost"
    proc = subprocess.Popen(
        [sys.executable, "-m", "drumsweep.cli", "run", str(config_path), "-o", str(out), "--pool", pool,
         "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO)
    try:
        _wait_for_run_files(out, 4, proc)
        workers = [p for p in psutil.Process(proc.pid).children(recursive=True)
                   if "resource_tracker" not in " ".join(p.cmdline())]
        workers[0].kill()  # as the out-of-memory killer would
        _, stderr = proc.communicate(timeout=30)  # a pool left waiting for the lost task would hang here
    finally:
        if proc.poll() is None:
            proc.kill()
    lines = stderr.decode().strip().splitlines()
    assert proc.returncode == 1, stderr.decode()
    assert len(lines) == 1 and lines[0].startswith("error: a worker process died"), lines
    files = sorted(p.stem for p in (out / "runs").glob("*.h5"))
    assert 4 <= len(files) < 40
    assert sorted(store.load_results(store.OutputFolder(out)).run_id) == files
    report = execute(_cfg(SLOW_GRID), out, jobs=2, progress=False)
    assert (report.runs_skipped, report.runs_done) == (len(files), 40 - len(files))


def test_describe_lists_the_plan():
    config = _cfg({"sweep": {"kind": "critical_omega", "wall_friction": {"start": 0.6, "stop": 1.0, "num": 41}}})
    lines = plan(config).describe()
    assert "41 wall_friction values" in lines[0] and "at most 861 runs" in lines[0]


def test_interrupt_inside_a_deferred_section_waits_for_its_end():
    """SIGTERM or Ctrl-C between writing a run file and recording its row is held back until
    the row is recorded (the CI race this guards against: a file that results.csv missed)."""
    interrupts = _Interrupts()
    steps = []
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN in a process started in the background by a shell
    with interrupts.installed():
        with pytest.raises(KeyboardInterrupt):
            with interrupts.deferred():
                steps.append("file written")
                os.kill(os.getpid(), signal.SIGTERM)
                os.kill(os.getpid(), signal.SIGINT)
                steps.append("row recorded")
        with pytest.raises(KeyboardInterrupt):  # outside a section it is immediate
            os.kill(os.getpid(), signal.SIGTERM)
            steps.append("never")
    assert steps == ["file written", "row recorded"]
    assert signal.getsignal(signal.SIGINT) is before
