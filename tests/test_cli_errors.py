"""drumsweep.cli and drumsweep.store when writing fails, runs fail, or a Dask cluster is found
through a scheduler file.

Write failures are simulated where the bytes go (``store._write_file`` for every atomically
written file, ``store._append`` for runs.jsonl) raising the OSError the system would, and, when
this process may mount file systems (root in CI), on a real 300 kB tmpfs and a read-only one.
Each ends with exit 1 and one line naming the path and how many finished runs are stored;
those runs read back intact, and the same command resumes them.
"""
from __future__ import annotations

import errno
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import h5py
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from drumsweep import store
from drumsweep.cli import EXIT_BAD_INPUT, EXIT_FAILED, main

#: Six runs of one particle, 0.3 s each, every sample stored (files of ~10-20 kB).
GRID = {
    "name": "write-errors",
    "scene": {"time": {"end": 0.3}, "outcome": {"early_stop": False}},
    "sweep": {"kind": "grid", "drum.omega": [2.0, 4.0, 6.0, 8.0, 10.0, 12.0]},
    "output": {"trajectory": True, "trajectory_interval": 0.001},
}


def _config(tmp_path: Path, data: dict, name: str = "c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def _run(*args: str):
    return CliRunner().invoke(main, ["run", *map(str, args), "-j", "1", "--no-progress"])


def _error_line(output: str) -> str:
    lines = [line for line in output.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1, output
    assert "Traceback" not in output
    return lines[0]


def _stored(outdir: Path) -> list[Path]:
    """Run files that open cleanly and hold an outcome."""
    files = sorted((outdir / "runs").glob("*.h5")) if (outdir / "runs").is_dir() else []
    for path in files:
        with h5py.File(path) as f:
            assert "outcome" in f["parameters"]
    return files


def _fail_after(monkeypatch, name: str, writes: int, error: int, before=None) -> list[int]:
    """Let ``writes`` run files through ``store.<name>`` (every call for ``_append``), then raise
    OSError(error) on every write (after calling ``before``, if given, once instead)."""
    original = getattr(store, name)
    calls = [0]

    def failing(target, data):
        is_run_file = name == "_append" or ".h5." in Path(target).name  # temp files are .<name>.<random>.tmp
        if calls[0] >= writes:
            if before is not None and calls[0] == writes:
                calls[0] += 1
                before()
            else:
                raise OSError(error, os.strerror(error))
        calls[0] += is_run_file
        return original(target, data)

    monkeypatch.setattr(store, name, failing)
    return calls


def test_disk_full_names_the_path_counts_the_stored_runs_and_resumes(tmp_path, monkeypatch):
    config, outdir = _config(tmp_path, GRID), tmp_path / "out"
    _fail_after(monkeypatch, "_write_file", 3, errno.ENOSPC)  # three run files, then the disk is full
    result = _run(config, "-o", outdir)
    assert result.exit_code == EXIT_FAILED, result.output
    line = _error_line(result.output)
    stored = _stored(outdir)
    assert len(stored) == 3
    assert re.fullmatch(rf"error: {re.escape(str(outdir))}/\S+: cannot write: No space left on device; 3 finished "
                        rf"runs are stored in {re.escape(str(outdir))}; make room \(or fix the folder\) and run "
                        rf"`drumsweep run {re.escape(str(config))} -o {re.escape(str(outdir))}` again to resume",
                        line), line
    assert not list(outdir.rglob(".*.tmp"))  # the temp file of the failed write is gone
    monkeypatch.undo()
    again = _run(config, "-o", outdir)
    assert again.exit_code == 0, again.output
    assert "(3 computed, 3 resumed, 0 failed)" in again.output
    assert len(pd.read_csv(outdir / "results.csv")) == 6


def test_disk_full_while_appending_runs_jsonl(tmp_path, monkeypatch):
    data = {**GRID, "output": {"trajectory": False}}
    config, outdir = _config(tmp_path, data), tmp_path / "out"
    _fail_after(monkeypatch, "_append", 0, errno.ENOSPC)
    result = _run(config, "-o", outdir)
    assert result.exit_code == EXIT_FAILED, result.output
    line = _error_line(result.output)
    assert line.startswith(f"error: {outdir / 'runs.jsonl'}: cannot write: No space left on device; 0 finished runs")
    assert (outdir / "sweep.yaml").is_file()


def test_permission_denied_names_the_path(tmp_path, monkeypatch):
    config, outdir = _config(tmp_path, GRID), tmp_path / "out"
    _fail_after(monkeypatch, "_write_file", 1, errno.EACCES)
    result = _run(config, "-o", outdir)
    assert result.exit_code == EXIT_FAILED, result.output
    line = _error_line(result.output)
    assert re.match(rf"error: {re.escape(str(outdir))}/\S+: cannot write: Permission denied; 1 finished "
                    "runs are stored", line), line
    assert len(_stored(outdir)) == 1


def test_output_folder_removed_mid_sweep(tmp_path, monkeypatch):
    config, outdir = _config(tmp_path, GRID), tmp_path / "out"
    # after two run files the folder goes; the write under way then still lands in the removed folder
    _fail_after(monkeypatch, "_write_file", 2, errno.ENOENT, before=lambda: shutil.rmtree(outdir))
    result = _run(config, "-o", outdir)
    assert result.exit_code == EXIT_FAILED, result.output
    line = _error_line(result.output)
    assert re.match(rf"error: {re.escape(str(outdir))}\S*: cannot write: (the output|its) folder was removed while "
                    rf"drumsweep wrote to it.*; 0 finished runs are stored in {re.escape(str(outdir))}; the folder is "
                    "gone: check -o and run", line), line
    assert not outdir.exists()  # not made anew behind the user's back


@pytest.mark.unit
def test_read_only_output_folder(tmp_path, monkeypatch):
    """As root (CI) a chmod does not stop writes: a read-only tmpfs does; otherwise a chmod."""
    config = _config(tmp_path, GRID)
    target = tmp_path / "ro"
    target.mkdir()
    mounted = os.geteuid() == 0 and _mount(target, "ro,size=64k")
    if not mounted:
        if os.geteuid() == 0:
            pytest.skip("running as root without permission to mount a read-only tmpfs")
        target.chmod(0o500)
    try:
        result = _run(config, "-o", target / "out")
        assert result.exit_code == EXIT_FAILED, result.output
        line = _error_line(result.output)
        assert line.startswith(f"error: {target / 'out'}"), line
        assert re.search(r"cannot write: (Read-only file system|Permission denied); 0 finished runs", line), line
    finally:
        if mounted:
            subprocess.run(["umount", str(target)], check=True)
        else:
            target.chmod(0o700)


def _mount(target: Path, options: str) -> bool:
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(target)], capture_output=True)
    return done.returncode == 0


@pytest.mark.skipif(os.geteuid() != 0, reason="mounting a tmpfs needs root")
def test_a_real_full_disk(tmp_path):
    """A 300 kB tmpfs: the sweep fills it; one line, exit 1, what was written reads back."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if not _mount(disk, "size=300k"):
        pytest.skip("not permitted to mount a tmpfs here")
    try:
        data = {**GRID, "scene": {"time": {"end": 1.0}, "outcome": {"early_stop": False}}}
        config, outdir = _config(tmp_path, data), disk / "out"
        result = _run(config, "-o", outdir)
        assert result.exit_code == EXIT_FAILED, result.output
        line = _error_line(result.output)
        stored = _stored(outdir)
        assert 0 < len(stored) < 6
        assert "cannot write: No space left on device" in line
        assert f"; {len(stored)} finished runs are stored in {outdir}" in line, line
        assert yaml.safe_load((outdir / "sweep.yaml").read_text())["kind"] == "grid"
        if (outdir / "results.csv").is_file():  # written whole or not at all
            assert set(pd.read_csv(outdir / "results.csv", dtype={"run_id": str})["run_id"]) <= {
                p.stem for p in stored}
    finally:
        subprocess.run(["umount", str(disk)], check=True)


# --------------------------------------------------------------------------- failed runs

#: A start 1e5 rad/s fast: the stability guard stops the run at t = 0 (failed, speed).
FAILING = {"initial": {"orbital_rate": 1.0e5}, "time": {"end": 0.05}}


def test_a_single_run_that_fails_exits_1_with_its_reason(tmp_path):
    config, outdir = _config(tmp_path, {"name": "fails", "scene": FAILING}), tmp_path / "out"
    result = _run(config, "-o", outdir)
    assert result.exit_code == EXIT_FAILED, result.output
    line = _error_line(result.output)
    rows = pd.read_csv(outdir / "results.csv")
    assert rows.loc[0, "status"] == "failed"
    assert line == (f"error: the run failed: {rows.loc[0, 'failure_reason']} (status failed in "
                    f"{outdir / 'results.csv'})")
    assert "faster than the physical bound" in line


def test_a_sweep_with_failed_runs_exits_0_and_warns(tmp_path):
    data = {"name": "some-fail", "scene": {"time": {"end": 0.05}},
            "sweep": {"kind": "grid", "initial.orbital_rate": [0.0, 1.0e5]}, "output": {"trajectory": False}}
    config, outdir = _config(tmp_path, data), tmp_path / "out"
    result = _run(config, "-o", outdir)
    assert result.exit_code == 0, result.output
    assert (f"drumsweep: warning: 1 of 2 runs failed; results.csv lists them with status failed and "
            f"failure_reason (`drumsweep report {outdir}` shows them)") in result.output
    assert sorted(pd.read_csv(outdir / "results.csv")["status"]) == ["failed", "ok"]


# --------------------------------------------------------------------------- --scheduler-file

@pytest.mark.unit
def test_scheduler_file_bad_input_is_one_line(tmp_path):
    config = _config(tmp_path, GRID)
    missing = tmp_path / "none.json"
    result = _run(config, "-o", tmp_path / "out", "--scheduler-file", missing)
    assert result.exit_code == EXIT_BAD_INPUT, result.output
    assert _error_line(result.output) == (f"error: --scheduler-file: {missing}: no such file "
                                          "(has the scheduler started?)")
    garbage = tmp_path / "garbage.json"
    garbage.write_text(json.dumps({"type": "Scheduler"}))
    result = _run(config, "-o", tmp_path / "out", "--scheduler-file", garbage)
    assert result.exit_code == EXIT_BAD_INPUT
    assert "not a Dask scheduler file (no address in it)" in _error_line(result.output)
    both = _run(config, "-o", tmp_path / "out", "--scheduler-file", garbage, "--scheduler", "tcp://127.0.0.1:1")
    assert both.exit_code == EXIT_BAD_INPUT
    assert "give one of them" in _error_line(both.output)
    assert not (tmp_path / "out").exists()


def test_scheduler_file_runs_the_sweep_on_that_cluster(tmp_path):
    """A real scheduler file, written by a running scheduler (threads in this process)."""
    distributed = pytest.importorskip("distributed")
    data = {"name": "on-dask", "scene": {"time": {"end": 0.05}},
            "sweep": {"kind": "grid", "drum.omega": [5.0, 20.0]}, "output": {"trajectory": False}}
    config, outdir = _config(tmp_path, data), tmp_path / "out"
    scheduler_file = tmp_path / "scheduler.json"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
                                  protocol="tcp://", host="127.0.0.1") as cluster, \
            distributed.Client(cluster) as client:
        client.write_scheduler_file(str(scheduler_file))
        assert json.loads(scheduler_file.read_text())["address"] == cluster.scheduler_address
        result = _run(config, "-o", outdir, "--scheduler-file", scheduler_file)
        assert result.exit_code == 0, result.output
        ran = set(cluster.scheduler.task_prefixes)  # the tasks that cluster's scheduler saw
    assert "(2 computed, 0 resumed, 0 failed)" in result.output
    assert "run_task" in ran, ran
    assert len(pd.read_csv(outdir / "results.csv")) == 2
