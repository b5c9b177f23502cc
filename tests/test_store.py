"""Tests of drumsweep.store: output-folder layout, atomic writes, H5MD run files, tables."""
from __future__ import annotations

import math
import os
import re
import time
import warnings

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from drumsweep import store
from drumsweep.config import Drum, Particles, Scene
from drumsweep.result import OUTCOME_COLUMNS, RunResult, Trajectory
from drumsweep.scene import ResolvedScene, resolve
from drumsweep.store import (
    FORMAT_VERSION,
    FolderLocked,
    OutputFolder,
    StoreError,
    atomic_write_text,
    load_results,
    read_outcome,
    read_scene,
    read_trajectory,
    results_table,
    write_csv,
    write_results,
    write_run,
    write_summary,
    write_yaml,
)

pytestmark = pytest.mark.unit

S, N = 50, 3
R_ORBIT = 0.045  # m

RESOLVED = resolve(Scene(drum=Drum(omega=20.0), particles=Particles(count=N, rotating=True), seed=7))
SCENE = RESOLVED.to_dict()

OUTCOME = {
    "status": "ok",
    "failure_reason": "",
    "centrifugal": True,
    "state": "centrifugal",
    "t_centrifugal_s": 1.25,
    "revolutions_to_centrifugal": 3.98,
    "regime": "II",
    "free_flight": False,
    "t_free_flight_s": float("nan"),
    "first_turning_point_deg": 61.2,
    "phi_max_deg": 1440.0,
    "phi_min_deg": -3.5,
    "mean_phi_deg": float("nan"),
    "amplitude_deg": None,
    "oscillation_omega_rad_s": 16.9,
    "orbit_rate": 1.11,
    "spin_rate": 0.0,
    "state_co_rotating": "not_centrifugal",
    "t_co_rotating_s": float("nan"),
    "omega_up_rad_s": float("nan"),
    "omega_down_rad_s": 15.3,
    "steps": 476190,
    "simulated_time_s": 5.0,
    "wall_time_s": 0.8,
    "stopped_early": True,
    "stop_reason": "centrifugal",
    "skipped_time_s": 5.0,
    "count": 3,
    "froude": 20.4,
    "form_of_motion": "",
    "dynamic_angle_deg": float("nan"),
    "centrifuged_fraction": float("nan"),
    "flight_fraction": float("nan"),
    "wall_speed_ratio": float("nan"),
    "flowing_fraction": float("nan"),
    "resting_fraction": float("nan"),
    "thrown_fraction": float("nan"),
    "bulk_rotation_ratio": float("nan"),
    "flowing_layer_d": float("nan"),
    "omega_riding_up_rad_s": float("nan"),
    "omega_riding_down_rad_s": float("nan"),
    "fraction_of_critical": 1.35,
    "shell_torque_n_m": 2.5e-4,
    "power_w": 5.0e-3,
    "energy_balance_error": -0.01,
    "torque_balance_error": float("nan"),
    "toe_angle_deg": float("nan"),
    "shoulder_angle_deg": float("nan"),
}


def make_trajectory(samples: int = S, n: int = N, seed: int = 0) -> Trajectory:
    rng = np.random.default_rng(seed)
    t = np.arange(samples) * 1e-3
    phi_u = 0.5 * np.sin(16.9 * t)[:, None] + np.linspace(-0.3, 0.3, n)[None, :]
    phi_u = phi_u + 1e-3 * rng.standard_normal((samples, n))
    phi = np.angle(np.exp(1j * phi_u))
    position = np.stack([R_ORBIT * np.sin(phi_u), -R_ORBIT * np.cos(phi_u)], axis=-1)
    velocity = np.gradient(position, t, axis=0) if samples > 1 else np.zeros_like(position)
    return Trajectory(
        time=t,
        step=np.arange(samples, dtype=np.int64) * 48,
        position=position,
        velocity=velocity,
        spin=rng.standard_normal((samples, n)),
        phi=phi,
        phi_unwrapped=phi_u,
        wall_contact=rng.random((samples, n)) > 0.2,
        wall_normal_force=np.abs(rng.standard_normal((samples, n))) * 0.1,
        drum_angle=20.0 * t,
    )


def make_result(run_id: str = "a1b2c3", trajectory: Trajectory | None = None) -> RunResult:
    return RunResult(run_id=run_id, scene=RESOLVED, outcome=dict(OUTCOME),
                     trajectory=make_trajectory() if trajectory is None else trajectory)


def same_value(a, b) -> bool:
    """Equal, with None/nan stored as nan."""
    if a is None or (isinstance(a, float) and math.isnan(a)):
        return isinstance(b, float) and math.isnan(b)
    return a == b and type(a) is type(b)


@pytest.fixture
def folder(tmp_path):
    out = OutputFolder(tmp_path / "out")
    out.ensure()
    return out


@pytest.fixture
def run_file(folder):
    return write_run(folder, make_result())


# ---------------------------------------------------------------- H5MD layout

def test_h5md_header(run_file):
    with h5py.File(run_file, "r") as f:
        version = f["h5md"].attrs["version"]
        assert version.dtype == np.int32 and list(version) == [1, 1]
        assert f["h5md/author"].attrs["name"] == b"drumsweep"
        assert f["h5md/creator"].attrs["name"] == b"drumsweep"
        assert f["h5md/creator"].attrs["version"]
        units = f["h5md/modules/units"]
        assert list(units.attrs["version"]) == [1, 0] and units.attrs["system"] == b"SI"


def test_box_and_particles(run_file):
    traj = make_trajectory()
    with h5py.File(run_file, "r") as f:
        box = f["particles/all/box"]
        assert box.attrs["dimension"] == 3
        boundary = box.attrs["boundary"]
        assert boundary.dtype.kind == "S" and list(boundary) == [b"none"] * 3
        assert "edges" not in box

        pos = f["particles/all/position"]
        assert pos["value"].shape == (S, N, 3)
        assert "unit" not in pos["value"].attrs  # MDAnalysis rejects "m"
        np.testing.assert_array_equal(pos["value"][..., :2], traj.position)
        np.testing.assert_array_equal(pos["value"][..., 2], 0.0)
        assert pos["step"].dtype == np.int64 and pos["time"].dtype == np.float64
        np.testing.assert_array_equal(pos["step"][()], traj.step)
        np.testing.assert_array_equal(pos["time"][()], traj.time)
        assert pos["time"].attrs["unit"] == "s"
        assert pos["value"].compression == "gzip" and pos["value"].shuffle

        vel = f["particles/all/velocity"]
        assert vel["value"].shape == (S, N, 3) and vel["value"].attrs["unit"] == "m s-1"
        np.testing.assert_array_equal(vel["value"][..., :2], traj.velocity)
        np.testing.assert_array_equal(vel["value"][..., 2], 0.0)
        np.testing.assert_array_equal(vel["step"][()], traj.step)

        spin = f["particles/all/angular_velocity/value"]
        assert spin.shape == (S, N) and spin.attrs["unit"] == "rad s-1"

        mass = f["particles/all/mass"]
        assert mass.shape == (N,) and mass.attrs["unit"] == "kg"
        np.testing.assert_allclose(mass[()], 2500.0 * 4 / 3 * np.pi * 0.005**3)


@pytest.mark.parametrize("shape, unit", [("sphere", "kg"), ("disk", "kg m-1")])
def test_mass_from_resolved_scene(folder, shape, unit):
    """particles/all/mass is the resolved scene's mass: kg for a sphere, kg per metre for a disk."""
    result = make_result()
    result.scene = resolve(Scene(particles=Particles(count=N, shape=shape)))
    path = write_run(folder, result)
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(f["particles/all/mass"][()], [result.scene.mass] * N)
        assert f["particles/all/mass"].attrs["unit"] == unit


def test_observables(run_file):
    traj = make_trajectory()
    expected = {
        "phi": ((S, N), "rad", traj.phi),
        "phi_unwrapped": ((S, N), "rad", traj.phi_unwrapped),
        "mean_phi": ((S,), "rad", traj.mean_phi),
        "wall_contact": ((S, N), "1", traj.wall_contact.astype(np.int8)),
        "wall_normal_force": ((S, N), "N", traj.wall_normal_force),
        "drum_angle": ((S,), "rad", traj.drum_angle),
    }
    with h5py.File(run_file, "r") as f:
        for name, (shape, unit, values) in expected.items():
            group = f["observables"][name]
            assert set(group) == {"step", "time", "value"}, name
            assert group["value"].shape == shape, name
            assert group["value"].attrs["unit"] == unit, name
            np.testing.assert_array_equal(group["value"][()], values, err_msg=name)
            np.testing.assert_array_equal(group["time"][()], traj.time)
        assert f["observables/wall_contact/value"].dtype == np.int8


def test_parameters(run_file):
    with h5py.File(run_file, "r") as f:
        params = f["parameters"]
        assert params.attrs["run_id"] == "a1b2c3"
        assert yaml.safe_load(params.attrs["scene_yaml"]) == SCENE
        assert params.attrs["drumsweep_version"]
        assert params.attrs["format_version"] == FORMAT_VERSION
        assert "SI" in params.attrs["units_note"]
        scene = params["scene"]
        assert scene["drum"].attrs["omega"] == 20.0
        assert scene["particles"].attrs["count"] == N
        assert scene["particles"].attrs["rotating"] is np.True_
        assert scene["initial"].attrs["seed"] == 7
        assert scene["contact"].attrs["tangential_damping"] == RESOLVED.tangential_damping
        assert scene.attrs["model_version"] == SCENE["model_version"]
        assert set(scene["limits"].attrs) == set(RESOLVED.limits)
        outcome = params["outcome"]
        assert list(outcome.attrs) == list(OUTCOME_COLUMNS)
        assert isinstance(outcome.attrs["centrifugal"], np.bool_)
        assert np.isnan(outcome.attrs["amplitude_deg"])


# ---------------------------------------------------------------- round trips

def test_read_outcome_round_trip(run_file):
    row = read_outcome(run_file)
    assert row["run_id"] == "a1b2c3"
    assert list(row) == ["run_id", *OUTCOME_COLUMNS]
    for key, value in OUTCOME.items():
        assert same_value(value, row[key]), (key, value, row[key])
    assert type(row["steps"]) is int and type(row["centrifugal"]) is bool
    assert row["failure_reason"] == ""


def test_read_scene_round_trip(run_file):
    assert read_scene(run_file) == SCENE
    assert ResolvedScene.from_dict(read_scene(run_file)) == RESOLVED


def test_a_scene_written_before_a_rename_reads_back():
    data = RESOLVED.to_dict()
    data["initial"]["initial_angular_velocity"] = data["initial"].pop("initial_orbital_rate")
    assert ResolvedScene.from_dict(data) == RESOLVED


def test_a_scene_without_a_field_is_refused_naming_it():
    data = RESOLVED.to_dict()
    del data["contact"]["friction"]
    with pytest.raises(ValueError, match="contact.friction"):
        ResolvedScene.from_dict(data)


def test_read_trajectory_round_trip(run_file):
    traj = make_trajectory()
    back = read_trajectory(run_file)
    for name in traj.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(back, name), getattr(traj, name), err_msg=name)
    assert back.wall_contact.dtype == bool
    assert back.position.shape == (S, N, 2)


def test_stride(folder):
    path = write_run(folder, make_result(), trajectory_stride=5)
    back = read_trajectory(path)
    full = make_trajectory()
    assert len(back.time) == 10
    np.testing.assert_array_equal(back.step, full.step[::5])
    np.testing.assert_array_equal(back.position, full.position[::5])
    with h5py.File(path, "r") as f:
        assert f["observables/mean_phi/value"].shape == (10,)


@pytest.mark.parametrize("how", ["stride_none", "no_trajectory"])
def test_trajectory_off(folder, how):
    if how == "stride_none":
        path = write_run(folder, make_result(), trajectory_stride=None)
    else:
        result = make_result()
        result.trajectory = None
        path = write_run(folder, result)
    with h5py.File(path, "r") as f:
        assert "h5md" in f and "parameters/outcome" in f
        assert "particles/all/position" not in f and "observables" not in f
    assert read_trajectory(path) is None
    assert read_outcome(path)["regime"] == "II"
    assert read_scene(path) == SCENE
    assert folder.finished_run_ids() == {"a1b2c3"}


def test_bad_stride(folder):
    with pytest.raises(ValueError, match="trajectory_stride"):
        write_run(folder, make_result(), trajectory_stride=0)


def test_inconsistent_trajectory_is_refused(folder):
    traj = make_trajectory()
    traj.phi = traj.phi[:-1]
    with pytest.raises(ValueError, match="trajectory.phi"):
        write_run(folder, make_result(trajectory=traj))
    assert not list(folder.runs_dir.iterdir())  # no file, no temp file


def test_uncompressed(folder):
    path = write_run(folder, make_result(), compression=None)
    with h5py.File(path, "r") as f:
        assert f["particles/all/position/value"].compression is None
    np.testing.assert_array_equal(read_trajectory(path).position, make_trajectory().position)


# ---------------------------------------------------------------- MDAnalysis

def test_mdanalysis_reads_run_file(run_file):
    mda = pytest.importorskip("MDAnalysis")
    traj = make_trajectory()
    u = mda.Universe.empty(N).load_new(str(run_file), format="H5MD", convert_units=False)
    assert u.trajectory.n_frames == S
    assert u.trajectory.units["time"] == "s" and u.trajectory.units["velocity"] == "m/s"
    assert u.trajectory.units["length"] is None
    for frame in (0, 17, S - 1):
        ts = u.trajectory[frame]
        assert ts.dimensions is None  # no periodic box
        assert ts.time == pytest.approx(traj.time[frame])
        assert ts.data["step"] == traj.step[frame]
        # No scaling with convert_units=False, but MDAnalysis holds float32 coordinates.
        assert u.atoms.positions.dtype == np.float32
        np.testing.assert_allclose(u.atoms.positions[:, :2], traj.position[frame], rtol=0, atol=1e-8)
        np.testing.assert_array_equal(u.atoms.positions[:, 2], 0.0)
        np.testing.assert_allclose(u.atoms.velocities[:, :2], traj.velocity[frame], rtol=1e-6)
        np.testing.assert_allclose(ts.data["phi"], traj.phi[frame])
        assert ts.data["mean_phi"] == pytest.approx(traj.mean_phi[frame])


def test_mdanalysis_default_unit_conversion_is_refused(run_file):
    """MDAnalysis' default convert_units=True needs a length unit, which it cannot have."""
    mda = pytest.importorskip("MDAnalysis")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="convert_units"):
            mda.Universe.empty(N).load_new(str(run_file), format="H5MD")


# ---------------------------------------------------------------- atomicity and resume

def test_finished_ids_ignore_temp_and_garbage(folder, run_file):
    (folder.runs_dir / ".x.tmp").write_bytes(b"partial")
    (folder.runs_dir / ".deadbeef.h5.abc.tmp").write_bytes(b"\x89HDF\r\n")
    garbage = folder.runs_dir / "garbage.h5"
    garbage.write_bytes(b"this is not an HDF5 file")
    truncated = folder.runs_dir / "truncated.h5"
    truncated.write_bytes(run_file.read_bytes()[:2000])
    assert folder.finished_run_ids() == {"a1b2c3"}
    for bad in (garbage, truncated):
        with pytest.raises(StoreError, match=bad.name):
            read_outcome(bad)
        with pytest.raises(StoreError, match=bad.name):
            read_trajectory(bad)


def test_hdf5_that_is_not_a_run_file(folder):
    other = folder.runs_dir / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = 1
    assert folder.finished_run_ids() == set()
    with pytest.raises(StoreError, match="other.h5"):
        read_outcome(other)
    with pytest.raises(StoreError, match="missing.h5"):
        read_scene(folder.runs_dir / "missing.h5")


def test_write_run_failure_leaves_nothing(folder, monkeypatch):
    path = write_run(folder, make_result())
    before = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(os, "replace", broken_replace)
    changed = make_result()
    changed.outcome["regime"] = "III"
    # the system's refusal becomes one WriteFailed naming the file (the CLI's exit 1 line)
    with pytest.raises(store.WriteFailed, match=rf"^{re.escape(str(path))}: cannot write: disk full \(simulated\)$"):
        write_run(folder, changed)
    assert path.read_bytes() == before
    assert sorted(p.name for p in folder.runs_dir.iterdir()) == [path.name]


def test_stale_temp_files_removed_under_lock(folder):
    stale = folder.runs_dir / ".old.h5.123.tmp"
    stale.write_bytes(b"left by a crash")
    long_ago = time.time() - 3600
    os.utime(stale, (long_ago, long_ago))
    with folder.lock():
        fresh = folder.runs_dir / ".new.h5.456.tmp"
        fresh.write_bytes(b"being written now")
        folder.finished_run_ids()
        assert not stale.exists()
        assert fresh.exists()  # not older than the lock: may belong to the lock holder


def test_no_lock_file_means_no_deletion(tmp_path):
    out = OutputFolder(tmp_path / "fresh")
    out.ensure()
    tmp = out.runs_dir / ".x.tmp"
    tmp.write_bytes(b"")
    os.utime(tmp, (0, 0))
    assert out.remove_stale_temp_files() == []
    assert tmp.exists()


def test_run_path_rejects_odd_ids(folder):
    assert folder.run_path("abc") == folder.runs_dir / "abc.h5"
    for bad in ("", ".hidden", "a/b"):
        with pytest.raises(ValueError):
            folder.run_path(bad)


# ---------------------------------------------------------------- lock

def test_lock_is_exclusive(tmp_path):
    first = OutputFolder(tmp_path / "out")
    with first.lock():
        assert first.lock_path.read_text().strip() == str(os.getpid())
        # flock locks belong to the open file description: a second open conflicts.
        with pytest.raises(FolderLocked, match=rf"in use by another drumsweep run \(pid {os.getpid()}\)"):
            with OutputFolder(tmp_path / "out").lock():
                pass
        with pytest.raises(FolderLocked, match="choose another -o"):
            with OutputFolder(tmp_path / "out").lock():
                pass
    with OutputFolder(tmp_path / "out").lock():  # released on exit
        pass
    assert issubclass(FolderLocked, StoreError)


def test_lock_released_on_error(tmp_path):
    out = OutputFolder(tmp_path / "out")
    with pytest.raises(RuntimeError):
        with out.lock():
            raise RuntimeError("boom")
    with out.lock():
        pass


# ---------------------------------------------------------------- YAML and CSV

def test_write_yaml(tmp_path):
    path = tmp_path / "sweep.yaml"
    data = {"name": "x", "scene": {"drum": {"omega": np.float64(20.0)}, "seeds": np.arange(3)}}
    write_yaml(path, data)
    assert yaml.safe_load(path.read_text()) == {"name": "x", "scene": {"drum": {"omega": 20.0}, "seeds": [0, 1, 2]}}
    assert list(yaml.safe_load(path.read_text())) == ["name", "scene"]
    assert not list(tmp_path.glob(".*.tmp"))


def test_write_csv_atomic(tmp_path, monkeypatch):
    path = tmp_path / "table.csv"
    rows = [{"a": 1, "b": 0.1}, {"a": 2, "b": float("nan")}]
    write_csv(path, rows, ["b", "a"])
    assert not list(tmp_path.glob(".*"))
    frame = pd.read_csv(path)
    assert list(frame.columns) == ["b", "a"]
    assert frame["a"].tolist() == [1, 2] and frame["b"][0] == 0.1 and np.isnan(frame["b"][1])
    before = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError("crash before rename (simulated)")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(store.WriteFailed, match=rf"^{re.escape(str(path))}: cannot write: .*\(simulated\)$"):
        write_csv(path, [{"a": 3, "b": 3.0}] * 1000, ["a", "b"])
    assert path.read_bytes() == before  # the target was never partially written
    assert not list(tmp_path.glob(".*"))  # and the temp file is gone


def test_atomic_write_keeps_normal_permissions(tmp_path):
    path = tmp_path / "x.txt"
    atomic_write_text(path, "hello")
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask
    assert path.read_text() == "hello"


def test_results_table_column_order():
    rows = [
        {**OUTCOME, "omega": 20.0, "run_id": "r1", "wall_friction": 0.5, "seed_used": 1},
        {"run_id": "r2", "omega": 21.0, "wall_friction": 0.5, "status": "failed", "failure_reason": "nan"},
    ]
    table = results_table(rows, ["wall_friction", "omega"])
    assert list(table.columns) == ["run_id", "wall_friction", "omega", *OUTCOME_COLUMNS, "seed_used"]
    assert np.isnan(table.loc[1, "steps"])


def test_results_csv_round_trip(folder):
    rows = [
        {"run_id": "0123e4", "omega": 20.0, **OUTCOME},
        {"run_id": "ffff", "omega": 21.0, **OUTCOME, "status": "failed", "failure_reason": "nan",
         "centrifugal": False},
    ]
    write_results(folder, rows, ["omega"])
    table = load_results(folder)
    assert list(table.columns) == ["run_id", "omega", *OUTCOME_COLUMNS]
    assert table["run_id"].tolist() == ["0123e4", "ffff"]  # a hex id that looks like a number
    assert table["failure_reason"].tolist() == ["", "nan"]  # the reason "nan" stays text
    assert table["centrifugal"].tolist() == [True, False]
    assert table["steps"].tolist() == [476190, 476190]
    assert np.isnan(table.loc[0, "t_free_flight_s"]) and np.isnan(table.loc[0, "amplitude_deg"])
    assert table.loc[0, "revolutions_to_centrifugal"] == 3.98
    assert table["regime"].tolist() == ["II", "II"]


def test_write_summary(folder):
    write_summary(folder, [{"wall_friction": 0.7, "omega_c": 15.2, "regime": "III"}])
    frame = pd.read_csv(folder.summary_csv)
    assert list(frame.columns) == ["wall_friction", "omega_c", "regime"]


def test_load_results_missing(tmp_path):
    with pytest.raises(StoreError) as info:
        load_results(OutputFolder(tmp_path / "nothing"))
    message = str(info.value)
    assert "results.csv" in message and "drumsweep run CONFIG -o OUTDIR" in message


def test_load_results_corrupt(folder):
    folder.results_csv.write_bytes(b"")
    with pytest.raises(StoreError, match="results.csv"):
        load_results(folder)


# ---------------------------------------------------------------- runs.jsonl: runs without a trajectory

def test_run_table_round_trip(folder):
    from drumsweep.store import append_run_records, encode_run_record

    result = make_result()
    append_run_records(folder, [encode_run_record(result)])
    address = folder.run_path("a1b2c3")
    assert not address.exists() and folder.run_table.is_file()
    row = read_outcome(address)
    assert row["run_id"] == "a1b2c3"
    for key, value in OUTCOME.items():
        assert same_value(value, row[key]), key
    assert read_scene(address) == SCENE
    assert read_trajectory(address) is None
    assert folder.finished_run_ids() == {"a1b2c3"}
    with pytest.raises(StoreError, match="other.h5"):
        read_outcome(folder.run_path("other"))  # not in the table: a missing run


def test_run_table_torn_line_is_ignored_and_cut_off(folder):
    from drumsweep.store import append_run_records, encode_run_record

    first, second = make_result(), make_result("d4e5f6")
    append_run_records(folder, [encode_run_record(first)])
    line = encode_run_record(second)
    with open(folder.run_table, "ab") as fh:  # a crash in the middle of an append
        fh.write(line[: len(line) // 2])
    assert folder.finished_run_ids() == {"a1b2c3"}
    with pytest.raises(StoreError):
        read_outcome(folder.run_path("d4e5f6"))
    changed = make_result("d4e5f6")
    changed.outcome["regime"] = "III"
    append_run_records(folder, [line, encode_run_record(changed)])  # the torn half goes, the last record wins
    lines = folder.run_table.read_bytes().splitlines(keepends=True)
    assert len(lines) == 3 and all(x.endswith(b"\n") for x in lines)
    assert folder.finished_run_ids() == {"a1b2c3", "d4e5f6"}
    assert read_outcome(folder.run_path("d4e5f6"))["regime"] == "III"
