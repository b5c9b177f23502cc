"""The output folder of a sweep: its layout, its atomic writes and its run files.

This is the one module that knows where things live on disk.  Only the
parent process calls it; workers hand their :class:`~drumsweep.result.RunResult` back and
the parent writes it here, so one process owns each folder (see :meth:`OutputFolder.lock`).

Layout of one output folder::

    OUTDIR/
        sweep.yaml            resolved config (every default filled in)
        results.csv           one row per run: run_id, swept parameters, outcome columns
        summary.csv           one row per curve point (Omega_c per mu_w, or N_c per (mu, mu_w))
        runs/<run_id>.h5      one run in H5MD 1.1 layout (below), when trajectories are stored
        runs.jsonl            the runs stored without a trajectory, one JSON line each (below)
        .drumsweep.lock       flock'ed by the process writing the folder; holds its pid

Atomicity: every file is written to a temporary file in the same folder (a name starting with
``.`` and ending in ``.tmp``), flushed and fsync'ed, then moved onto its name with
:func:`os.replace`.  A reader therefore sees the old file or the new one, never half of one; a
crash leaves at most a ``.…tmp`` file, which :meth:`OutputFolder.remove_stale_temp_files`
deletes and which never counts as a finished run.

Write errors: when the system refuses a write (disk full, a read-only folder, a folder removed
while the sweep runs) the writers raise :class:`WriteFailed` naming the path, never a bare
``OSError``; the files written before stay whole, and a folder removed under a sweep is not
silently made anew (:meth:`OutputFolder.check_present`).

``runs.jsonl`` (a sweep with ``output.trajectory: false``): one line per run, the JSON object
``{"run_id", "format_version", "drumsweep_version", "outcome", "scene"}`` (outcome None/NaN as
null; a ramping bed adds ``"riding_series"``, see ``/bed_observables`` below), made by
:func:`encode_run_record` in the worker and appended by the parent (:func:`append_run_records`:
one ``write`` with ``O_APPEND`` and an ``fsync`` per batch).  It
is append-only instead of written atomically: a line without its final newline (a crash in
the middle of an append) is no run, is skipped by readers and cut off by the next append.
A run's address is still ``runs/<run_id>.h5``: :func:`read_outcome`, :func:`read_scene` and
:func:`read_trajectory` (None) read its line when no such file exists, so callers need not
know which kind of folder they read; the last line of a run id counts.

Run file layout (H5MD 1.1, https://www.nongnu.org/h5md/h5md.html)::

    /h5md                     version = [1, 1]
        author                name = "drumsweep"
        creator               name = "drumsweep", version = package version
        modules/units         version = [1, 0], system = "SI"
    /particles/all            (only when a trajectory is stored)
        box                   dimension = 3, boundary = ["none", "none", "none"]  (no edges)
        position/{step,time,value}          value (S, N, 3) [m], z = 0, no unit attribute
        velocity/{step,time,value}          value (S, N, 3) [m s-1], z = 0
        angular_velocity/{step,time,value}  value (S, N) [rad s-1]
        mass                                (N,) [kg] ([kg m-1] for disks), time-independent
        radius                              (N,) [m], time-independent
    /observables              (only when a trajectory is stored)
        phi, phi_unwrapped    (S, N) [rad]     wall_contact (S, N) int8 [1]
        mean_phi              (S,) [rad]       wall_normal_force (S, N) [N]
        drum_angle            (S,) [rad]
    /bed_observables          (only for a bed whose drum ramps: its riding series, bed.RidingRecorder)
        riding_fraction/{step,time,value}           (P,) [1], every quarter revolution of the drum
        riding_omega/{step,time,value}              (P,) [rad s-1], Omega at each window's middle
        riding_omega_change/{step,time,value}       (P,) [rad s-1], Omega's change over each window
        riding_window_start/{step,time,value}       (P,) [s], the time of each window's first sample
        innermost_riding_radius/{step,time,value}   (P,) [m] (nan where none rides)
        innermost_riding_depth/{step,time,value}    (P,) [1], (R_drum - that radius) / d
    /parameters               run_id, scene_yaml, drumsweep_version, format_version, units_note
        scene/...             the scene as nested groups, one attribute per scalar key
        outcome               one attribute per outcome column (result.OUTCOME_COLUMNS)

All time-dependent elements share one ``step`` (int64) and one ``time`` (float64, unit "s")
dataset through HDF5 hard links, as H5MD allows; those of ``/bed_observables`` share their own
(the series is sampled by the drum's turn, not like the positions).  They are H5MD elements in
a group H5MD leaves unspecified, not in ``/observables``: MDAnalysis reads every observable at
the frame index of the particle data (below) and fails on one of another length.

What MDAnalysis' H5MD reader (2.11) needs, and why the layout looks like this:

- it reads the first group under ``/particles`` and requires ``box`` with ``dimension == 3``,
  so the 2D state is stored with z = 0; without ``box/edges`` it reports ``dimensions = None``,
  which is right for a drum (no periodic box);
- it looks ``unit`` attributes up in a fixed table: length "m" is not in it (so position has no
  unit attribute), "s" and "m s-1" are; a fixed-length byte-string unit would not be found
  either, so ``unit`` attributes are variable-length strings (the H5MD metadata strings
  ``boundary``, ``name``, ``version``, ``system`` are fixed-length, as H5MD asks);
- every ``/observables/<name>/value`` is read at the frame index of the particle data, so all
  observables are sampled exactly like the positions;
- open with ``convert_units=False``: with the default ``True`` the reader refuses a file whose
  position has no length unit.  Nothing is scaled then, but MDAnalysis keeps coordinates as
  float32 (about 7 significant digits, a few nm for a 0.05 m drum); the file holds float64.

``/parameters/scene_yaml`` is the authoritative copy of the scene (:func:`read_scene` reads it);
the nested groups are there for people browsing the file with h5ls or HDFView.
"""
from __future__ import annotations

import contextlib
import copy
import fcntl
import io
import json
import math
import numbers
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pandas as pd
import yaml

from .bed import RIDING_SERIES_KEY
from .result import OUTCOME_COLUMNS, TEXT_OUTCOMES, RunResult, Trajectory, plain

#: Version of drumsweep's own conventions inside the H5MD run file (``/parameters``).
FORMAT_VERSION = 1

#: H5MD specification version written to ``/h5md/version``.
H5MD_VERSION = (1, 1)
#: H5MD units module version written to ``/h5md/modules/units/version``.
H5MD_UNITS_VERSION = (1, 0)

#: Outcome columns that hold text; results.csv keeps them as strings (a failure_reason
#: "nan" stays the string "nan", an empty one stays "").
TEXT_COLUMNS = ("run_id", *TEXT_OUTCOMES)

UNITS_NOTE = (
    "SI units throughout: lengths m, time s, velocities m/s, angular velocities rad/s, "
    "angles rad, forces N, masses kg (kg per metre of length for disks). "
    "particles/all/position carries no unit attribute "
    "because MDAnalysis' H5MD reader rejects the length unit 'm'; it is in metres. "
    "Positions and velocities are 2D (drum plane) stored with z = 0. Outcome attributes "
    "ending in _deg are degrees, as in results.csv."
)

#: The elements of ``/bed_observables`` (a ramping bed's riding series): (name, ``bed.RIDING_FIELDS``
#: field, unit); the first holds the series' clock.
RIDING_ELEMENTS = (
    ("riding_fraction", "fraction", "1"), ("riding_omega", "omega", "rad s-1"),
    ("riding_omega_change", "omega_change", "rad s-1"), ("riding_window_start", "window_start_time", "s"),
    ("innermost_riding_radius", "innermost_radius", "m"), ("innermost_riding_depth", "innermost_depth", "1"),
)

_TMP_SUFFIX = ".tmp"
#: The sweep-level table of runs stored without a trajectory, in the output folder.
RUN_TABLE = "runs.jsonl"
_CHUNK_BYTES = 128 * 1024  # target size of one compressed chunk (uncompressed bytes)
_GZIP_LEVEL = 4


class StoreError(Exception):
    """A file of the output folder is missing, unreadable or corrupt; the message names it."""


class FolderLocked(StoreError):
    """Another drumsweep process holds the output folder's lock."""


class WriteFailed(Exception):
    """A file of the output folder could not be written: the disk is full, the folder is
    read-only, or it was removed while a sweep wrote to it.  The message names the path;
    what was written before stays intact (every file is replaced atomically)."""


def _write_failed(path: str | os.PathLike, exc: OSError) -> WriteFailed:
    reason = exc.strerror or str(exc) or type(exc).__name__
    if isinstance(exc, FileNotFoundError) and not Path(path).parent.exists():
        reason = f"its folder was removed while drumsweep wrote to it ({reason})"
    return WriteFailed(f"{path}: cannot write: {reason}")


@lru_cache(maxsize=1)
def git_commit() -> str:
    """The short commit hash of the git checkout drumsweep is imported from; "" when it is
    not in one (an installed copy) or git is missing."""
    import subprocess

    with contextlib.suppress(OSError, subprocess.SubprocessError):
        done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=10,
                              cwd=Path(__file__).resolve().parent)
        if done.returncode == 0:
            return done.stdout.strip()
    return ""


@lru_cache(maxsize=1)
def package_version() -> str:
    """The installed drumsweep version, or "0+unknown" when running from a source tree."""
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover - Python < 3.8
        return "0+unknown"
    try:
        return version("drumsweep")
    except PackageNotFoundError:
        return "0+unknown"


# --------------------------------------------------------------------------------------
# Atomic writes
# --------------------------------------------------------------------------------------

def _file_mode() -> int:
    """Permissions for new files: 0o666 minus the process umask (mkstemp would give 0o600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _temp_path(path: Path) -> Path:
    """A fresh, unused temporary path next to ``path``: ``.<name>.<random>.tmp``."""
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=_TMP_SUFFIX, dir=path.parent)
    os.close(fd)
    return Path(name)


def _fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (best effort: not every filesystem allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write_file(path: Path, data: bytes) -> None:
    """Put ``data`` into a new file and onto the disk (the one place the bytes of every
    atomically written file go through)."""
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def _append(fd: int, data: bytes) -> None:
    """Append ``data`` to an ``O_APPEND`` descriptor and onto the disk (runs.jsonl)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]
    os.fsync(fd)


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one, never half.

    The bytes go to ``.<name>.<random>.tmp`` in the same folder, are flushed and fsync'ed,
    then :func:`os.replace` moves the temp file onto ``path``.  On any error the temp file is
    removed and ``path`` is untouched;
    ``WriteFailed`` naming ``path`` when the system refuses (disk full, no permission, the
    folder gone).
    """
    path = Path(path)
    try:
        tmp = _temp_path(path)
    except OSError as exc:
        raise _write_failed(path, exc) from None
    try:
        _write_file(tmp, data)
        os.chmod(tmp, _file_mode())  # mkstemp makes it 0600
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise _write_failed(path, exc) from None
        raise


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_yaml(path: str | os.PathLike, data: Mapping[str, Any]) -> None:
    """Write ``data`` as YAML (``yaml.safe_dump``, keys in their given order), atomically."""
    atomic_write_text(path, yaml.safe_dump(plain(data), sort_keys=False, allow_unicode=True))


def write_csv(
    path: str | os.PathLike,
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[str] | None = None,
) -> None:
    """Write ``rows`` as CSV, atomically.

    ``columns`` fixes the column order (missing values become empty cells, keys not listed
    are dropped); without it the columns are the keys in order of first appearance.
    Floats are written with full precision; NaN as an empty cell.
    """
    frame = pd.DataFrame(list(rows), columns=list(columns) if columns is not None else None)
    atomic_write_text(path, frame.to_csv(index=False))


# --------------------------------------------------------------------------------------
# The output folder
# --------------------------------------------------------------------------------------

class OutputFolder:
    """One sweep's output folder (see the module docstring for its layout).

    Typical use by the parent process::

        folder = OutputFolder(outdir)
        with folder.lock():
            folder.ensure()
            done = folder.finished_run_ids()      # also clears a crashed run's temp files
            ...
            write_run(folder, result)
    """

    def __init__(self, root: str | os.PathLike):
        self.root = Path(root)
        self._lock_fd: int | None = None

    def __repr__(self) -> str:
        return f"OutputFolder({str(self.root)!r})"

    @property
    def sweep_yaml(self) -> Path:
        return self.root / "sweep.yaml"

    @property
    def results_csv(self) -> Path:
        return self.root / "results.csv"

    @property
    def summary_csv(self) -> Path:
        return self.root / "summary.csv"

    @property
    def runs_dir(self) -> Path:
        return self.root / "runs"

    @property
    def lock_path(self) -> Path:
        return self.root / ".drumsweep.lock"

    @property
    def run_table(self) -> Path:
        """``runs.jsonl``: the runs stored without a trajectory (see :func:`append_run_records`)."""
        return self.root / RUN_TABLE

    def run_path(self, run_id: str) -> Path:
        """``runs/<run_id>.h5``."""
        run_id = str(run_id)
        if not run_id or "/" in run_id or os.sep in run_id or run_id.startswith("."):
            raise ValueError(f"invalid run id {run_id!r}: must be a plain name not starting with '.'")
        return self.runs_dir / f"{run_id}.h5"

    def ensure(self, runs: bool = True) -> None:
        """Create the folder and, with ``runs``, ``runs/`` if they do not exist (a sweep that
        stores no trajectory writes ``runs.jsonl`` instead and needs no ``runs/``)."""
        folder = self.runs_dir if runs else self.root
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _write_failed(folder, exc) from None

    def check_present(self) -> None:
        """While this object holds the lock: ``WriteFailed`` if the folder was removed (its
        lock file has no name any more), instead of writing into a new, unlocked folder."""
        if self._lock_fd is not None and os.fstat(self._lock_fd).st_nlink == 0:
            raise WriteFailed(f"{self.root}: cannot write: the output folder was removed while drumsweep wrote "
                              "to it")

    @contextlib.contextmanager
    def lock(self) -> Iterator[OutputFolder]:
        """Hold an exclusive lock on the folder for the duration of the ``with`` block.

        A non-blocking ``fcntl.flock`` on ``.drumsweep.lock``; the holder's pid is written into
        the file.  Raises :class:`FolderLocked` at once if another process (or another open of
        the lock file) holds it.  The lock dies with the process, so a crash never leaves the
        folder locked.
        """
        if self._lock_fd is not None:
            raise RuntimeError(f"{self.root} is already locked by this OutputFolder")
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            # O_RDWR without O_TRUNC: the holder's pid must survive until we own the lock.
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise _write_failed(self.lock_path, exc) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise FolderLocked(
                f"{self.root} is in use by another drumsweep run (pid {holder}); "
                "wait for it or choose another -o"
            ) from None
        except BaseException:
            os.close(fd)
            raise
        try:
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
                os.fsync(fd)
                os.utime(fd)  # its mtime marks "now": older temp files are a crashed run's
            except OSError as exc:
                raise _write_failed(self.lock_path, exc) from None
            self._lock_fd = fd
            yield self
        finally:
            self._lock_fd = None
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
            os.close(fd)  # releases the flock

    def _temp_files(self) -> list[Path]:
        found: list[Path] = []
        for folder in (self.root, self.runs_dir):
            if folder.is_dir():
                found.extend(p for p in folder.glob(f".*{_TMP_SUFFIX}") if p.is_file())
        return found

    def remove_stale_temp_files(self) -> list[Path]:
        """Delete ``.…tmp`` files older than the lock file; return what was deleted.

        The lock file's mtime is set when a process takes the lock, and only the lock holder
        writes, so a temp file older than it was left by an earlier, interrupted process.
        Without a lock file nothing is deleted.
        """
        try:
            lock_mtime = self.lock_path.stat().st_mtime_ns
        except FileNotFoundError:
            return []
        removed = []
        for tmp in self._temp_files():
            try:
                if tmp.stat().st_mtime_ns < lock_mtime:
                    tmp.unlink()
                    removed.append(tmp)
            except FileNotFoundError:
                continue
        return removed

    def finished_run_ids(self) -> set[str]:
        """Ids of runs stored in the folder (a resumed sweep skips these): a run file that
        opens cleanly, or a complete record of ``runs.jsonl``.

        Temp files (``.…tmp``) are never counted, and stale ones are deleted first (see
        :meth:`remove_stale_temp_files`).  A truncated or corrupt ``.h5`` is not counted, so
        the run is redone and its file replaced; neither is a torn last line of the table.
        """
        self.remove_stale_temp_files()
        done = set(_table_records(self.run_table))
        if not self.runs_dir.is_dir():
            return done
        for path in self.runs_dir.glob("*.h5"):
            if path.name.startswith(".") or not path.is_file():
                continue
            try:
                with _open_run(path):
                    pass
            except StoreError:
                continue
            done.add(path.stem)
        return done


# --------------------------------------------------------------------------------------
# Run files (H5MD 1.1)
# --------------------------------------------------------------------------------------

def _fixed_str(text: str) -> np.bytes_:
    """A fixed-length ASCII string attribute value (as H5MD asks for its metadata)."""
    return np.bytes_(text.encode("ascii"))


def _set_unit(obj: h5py.HLObject, unit: str) -> None:
    # Variable-length str: MDAnalysis looks the unit up in a dict of str keys, a fixed-length
    # attribute would come back as bytes and not be found.
    obj.attrs["unit"] = unit


def _check_trajectory(traj: Trajectory) -> tuple[int, int]:
    """Shapes of a trajectory, (S, N); ValueError naming the first inconsistent array."""
    S = len(traj.time)
    N = traj.position.shape[1] if traj.position.ndim == 3 else -1
    expected = {
        "time": (S,), "step": (S,), "drum_angle": (S,),
        "position": (S, N, 2), "velocity": (S, N, 2),
        "spin": (S, N), "phi": (S, N), "phi_unwrapped": (S, N),
        "wall_contact": (S, N), "wall_normal_force": (S, N),
    }
    for name, shape in expected.items():
        actual = np.shape(getattr(traj, name))
        if actual != shape:
            raise ValueError(f"trajectory.{name} has shape {actual}, expected {shape} (S={S}, N={N})")
    return S, N


def _xyz(a: np.ndarray) -> np.ndarray:
    """(S, N, 2) → (S, N, 3) float64 with z = 0."""
    out = np.zeros((*a.shape[:2], 3), dtype=np.float64)
    out[..., :2] = a
    return out


def _scene_attr(value: Any) -> Any:
    """One scene value as an HDF5 attribute value (None → "null")."""
    value = plain(value)
    if value is None:
        return "null"
    if isinstance(value, bool):
        return np.bool_(value)
    if isinstance(value, int):
        return np.int64(value)
    if isinstance(value, float):
        return np.float64(value)
    if isinstance(value, str):
        return value
    if isinstance(value, list) and value:
        if all(isinstance(v, bool) for v in value):
            return np.array(value, dtype=np.bool_)
        if all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in value):
            return np.array(value)
        if all(isinstance(v, str) for v in value):
            return np.array(value, dtype=h5py.string_dtype())
    return yaml.safe_dump(value, default_flow_style=True).strip()


#: libyaml's safe dumper when PyYAML was built with it (the pure-Python one is far slower).
_FAST_SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _write_scene_groups(group: h5py.Group, scene: Mapping[str, Any]) -> None:
    for key, value in scene.items():
        name = str(key).replace("/", "_")
        if isinstance(value, Mapping):
            _write_scene_groups(group.create_group(name, track_order=True), value)
        else:
            group.attrs[name] = _scene_attr(value)


def _outcome_attr(key: str, value: Any) -> Any:
    """One outcome value as an attribute: None/nan → nan, bools → numpy bool, str → str."""
    if value is None:
        return np.float64(np.nan)
    if isinstance(value, (bool, np.bool_)):
        return np.bool_(value)
    if isinstance(value, numbers.Integral):
        return np.int64(value)
    if isinstance(value, numbers.Real):
        return np.float64(value)
    if isinstance(value, str):
        return value
    raise ValueError(f"outcome[{key!r}] = {value!r}: outcome values must be scalars")


def _ordered_outcome(outcome: Mapping[str, Any]) -> list[tuple[str, Any]]:
    keys = [k for k in OUTCOME_COLUMNS if k in outcome]
    keys += [k for k in outcome if k not in OUTCOME_COLUMNS]
    return [(k, outcome[k]) for k in keys]


def write_run(
    folder: OutputFolder,
    result: RunResult,
    trajectory_stride: int | None = 1,
    compression: str | None = "gzip",
) -> Path:
    """Write ``runs/<run_id>.h5`` (H5MD 1.1, see the module docstring) atomically.

    ``trajectory_stride`` k keeps every k-th sample; None (or ``result.trajectory is None``)
    stores outcomes only: ``/h5md`` and ``/parameters``, no particles or observables.
    ``compression`` is an h5py filter name ("gzip", "lzf") or None; data stay float64, in
    chunks of whole samples with the shuffle filter.  Returns the path written.
    """
    return write_run_bytes(folder, result.run_id, encode_run(result, trajectory_stride, compression))


def encode_run(result: RunResult, trajectory_stride: int | None = 1, compression: str | None = "gzip") -> bytes:
    """The bytes of a run file (layout as ``write_run``), built in memory; nothing is written.

    Sweep workers call this so that the parent only has to put the bytes on disk.
    """
    if trajectory_stride is not None and (
        not isinstance(trajectory_stride, numbers.Integral) or trajectory_stride < 1
    ):
        raise ValueError(f"trajectory_stride must be a positive integer or None, got {trajectory_stride!r}")
    writer = RunFileWriter(result.scene, compression)
    traj = result.trajectory
    if traj is not None and trajectory_stride is not None:
        writer.add(traj.every(int(trajectory_stride)) if trajectory_stride > 1 else traj)
    return writer.finish(result)


class RunFileWriter:
    """A run file built while its run goes: ``add`` appends trajectory frames as they come
    (H5MD time series are appendable: every time-dependent dataset has an unlimited first
    axis, chunks of whole samples, compressed), ``finish`` writes ``/parameters`` with the
    outcome last and returns the file's bytes.  Layout as ``write_run`` (the module docstring).

    The file is built in memory, compressed, and put on disk by the parent in one atomic
    write (``write_run_bytes``): a disk that fills up then fails that write, cleanly, instead
    of an HDF5 file half-written in place.
    """

    def __init__(self, scene, compression: str | None = "gzip"):
        self.scene, self.compression = scene, compression
        self.image = io.BytesIO()
        self.file = h5py.File(self.image, "w", libver=("v108", "v110"), track_order=True)
        _write_h5md_header(self.file)
        self.datasets: dict[str, h5py.Dataset] | None = None

    def add(self, traj: Trajectory) -> None:
        """Append trajectory frames (any number; their arrays are copied)."""
        _check_trajectory(traj)
        if self.datasets is None:
            self.datasets = self._create(traj.position.shape[1])
        values = self._values(traj)
        for name, dataset in self.datasets.items():
            start = dataset.shape[0]
            dataset.resize(start + traj.time.size, axis=0)
            dataset[start:] = values[name]

    @staticmethod
    def _values(traj: Trajectory) -> dict[str, np.ndarray]:
        return {
            "step": np.asarray(traj.step, dtype=np.int64), "time": np.asarray(traj.time, dtype=np.float64),
            "position": _xyz(traj.position), "velocity": _xyz(traj.velocity),
            "angular_velocity": np.asarray(traj.spin, dtype=np.float64),
            "phi": np.asarray(traj.phi, dtype=np.float64), "phi_unwrapped": np.asarray(traj.phi_unwrapped, np.float64),
            "mean_phi": np.asarray(traj.mean_phi, dtype=np.float64),
            "wall_contact": np.asarray(traj.wall_contact).astype(np.int8),
            "wall_normal_force": np.asarray(traj.wall_normal_force, dtype=np.float64),
            "drum_angle": np.asarray(traj.drum_angle, dtype=np.float64),
        }

    def _create(self, n: int) -> dict[str, h5py.Dataset]:
        """The groups and the empty, growable datasets of a trajectory of N = ``n`` particles."""
        f, scene = self.file, self.scene
        particles = f.create_group("particles").create_group("all")
        box = particles.create_group("box")
        box.attrs["dimension"] = np.int32(3)
        box.attrs["boundary"] = np.array([b"none"] * 3, dtype="S4")
        clock_group = particles.create_group("position")
        made = {"step": self._dataset(clock_group, "step", (), np.int64),
                "time": self._dataset(clock_group, "time", (), np.float64)}
        _set_unit(made["time"], "s")
        # No unit attribute on position/value: MDAnalysis rejects "m" (see UNITS_NOTE).
        made["position"] = self._dataset(clock_group, "value", (n, 3), np.float64)
        clock = (made["step"], made["time"])
        for group, name, shape, dtype, unit in (
            (particles, "velocity", (n, 3), np.float64, "m s-1"),
            (particles, "angular_velocity", (n,), np.float64, "rad s-1"),
        ):
            made[name] = self._element(group, name, shape, dtype, unit, clock)
        unit = "kg m-1" if scene.shape == "disk" else "kg"
        _set_unit(particles.create_dataset("mass", data=np.array(scene.particle_masses[:n], dtype=np.float64)), unit)
        _set_unit(particles.create_dataset("radius", data=np.array(scene.particle_radii, dtype=np.float64)), "m")
        obs = f.create_group("observables", track_order=True)
        for name, shape, dtype, unit in (
            ("phi", (n,), np.float64, "rad"), ("phi_unwrapped", (n,), np.float64, "rad"),
            ("mean_phi", (), np.float64, "rad"), ("wall_contact", (n,), np.int8, "1"),
            ("wall_normal_force", (n,), np.float64, "N"), ("drum_angle", (), np.float64, "rad"),
        ):
            made[name] = self._element(obs, name, shape, dtype, unit, clock)
        return made

    def _element(self, parent: h5py.Group, name: str, shape: tuple[int, ...], dtype, unit: str,
                 clock: tuple[h5py.Dataset, h5py.Dataset]) -> h5py.Dataset:
        """An H5MD time-dependent element ``name/{step,time,value}``: the clock's ``step`` and
        ``time`` hard-linked (every element has its own at no cost), an empty growable value."""
        group = parent.create_group(name)
        group["step"], group["time"] = clock
        dataset = self._dataset(group, "value", shape, dtype)
        _set_unit(dataset, unit)
        return dataset

    def _dataset(self, group: h5py.Group, name: str, shape: tuple[int, ...], dtype) -> h5py.Dataset:
        """An empty dataset of samples of ``shape`` that grows along its first axis, in chunks of
        whole samples of about ``_CHUNK_BYTES``, compressed with the shuffle filter."""
        per_sample = np.dtype(dtype).itemsize * int(np.prod(shape, dtype=np.int64))
        rows = max(1, _CHUNK_BYTES // max(per_sample, 1))
        options = {}
        if self.compression is not None:
            options = {"compression": self.compression, "shuffle": True,
                       "compression_opts": _GZIP_LEVEL if self.compression == "gzip" else None}
        return group.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape), chunks=(rows, *shape),
                                    dtype=dtype, **options)

    def finish(self, result: RunResult) -> bytes:
        """Write a ramping bed's riding series (``/bed_observables``), ``/parameters`` (the scene,
        the outcome) and close; the file's bytes."""
        series = result.extra.get(RIDING_SERIES_KEY)
        if series is not None:
            self._riding_series(series)
        _write_parameters(self.file, result)
        self.file.close()
        return self.image.getvalue()

    def _riding_series(self, series: Mapping[str, np.ndarray]) -> None:
        """``/bed_observables``: the riding series (``bed.RIDING_FIELDS``) as H5MD elements sharing one clock."""
        group = self.file.create_group("bed_observables", track_order=True)
        clock_group = group.create_group("riding_fraction")
        step = clock_group.create_dataset("step", data=np.asarray(series["step"], dtype=np.int64))
        time = clock_group.create_dataset("time", data=np.asarray(series["time"], dtype=np.float64))
        _set_unit(time, "s")
        _set_unit(clock_group.create_dataset("value", data=np.asarray(series["fraction"], np.float64)), "1")
        for name, field, unit in RIDING_ELEMENTS[1:]:
            element = group.create_group(name)
            element["step"], element["time"] = step, time
            _set_unit(element.create_dataset("value", data=np.asarray(series[field], dtype=np.float64)), unit)

    def abort(self) -> None:
        """Drop what was begun."""
        with contextlib.suppress(Exception):
            self.file.close()


def write_run_bytes(folder: OutputFolder, run_id: str, data: bytes) -> Path:
    """Put a run file made by ``encode_run`` in place, atomically; returns its path."""
    path = folder.run_path(run_id)
    folder.check_present()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _write_failed(path.parent, exc) from None
    atomic_write_bytes(path, data)
    return path


# --------------------------------------------------------------------------------------
# The run table: runs without a trajectory
# --------------------------------------------------------------------------------------

def encode_run_record(result: RunResult) -> bytes:
    """One line of ``runs.jsonl`` for a run stored without its trajectory; nothing is written.

    A JSON object ``{"run_id", "format_version", "drumsweep_version", "outcome", "scene"}``
    (and ``"riding_series"`` for a ramping bed: ``bed.RIDING_FIELDS`` -> list) and a newline;
    outcome values that are None or NaN are written as null (read back as nan, as from a run
    file).  Sweep workers call this; the parent appends the bytes.
    """
    outcome = {}
    for key, value in _ordered_outcome(result.outcome):
        value = plain(_outcome_attr(key, value))
        outcome[key] = None if isinstance(value, float) and math.isnan(value) else value
    record = {"run_id": str(result.run_id), "format_version": FORMAT_VERSION,
              "drumsweep_version": package_version(), "outcome": outcome, "scene": result.scene.to_dict()}
    series = result.extra.get(RIDING_SERIES_KEY)
    if series is not None:  # a ramping bed: its riding series, nan as null
        record["riding_series"] = {key: [None if isinstance(v, float) and math.isnan(v) else v
                                         for v in np.asarray(values).tolist()] for key, values in series.items()}
    return (json.dumps(record, ensure_ascii=False, separators=(",", ":")) + "\n").encode("utf-8")


def append_run_records(folder: OutputFolder, records: Sequence[bytes]) -> None:
    """Append lines made by :func:`encode_run_record` to ``runs.jsonl`` (only the lock holder).

    One ``write`` on a descriptor opened with ``O_APPEND``, then ``fsync``: a reader sees a
    line once it is complete.  A line torn by a crash (no final newline) is cut off first, so
    every line of the file stays a whole record; readers skip a torn last line in any case.
    A run recorded twice (a rerun with ``resume=False``) counts with its last record.
    """
    if not records:
        return
    folder.check_present()
    try:
        folder.root.mkdir(parents=True, exist_ok=True)
        fd = os.open(folder.run_table, os.O_RDWR | os.O_APPEND | os.O_CREAT, _file_mode())
    except OSError as exc:
        raise _write_failed(folder.run_table, exc) from None
    try:
        size = os.fstat(fd).st_size
        if size and os.pread(fd, 1, size - 1) != b"\n":  # torn by a crash: cut back to the last newline
            data = os.pread(fd, size, 0)
            os.ftruncate(fd, data.rfind(b"\n") + 1)
        _append(fd, b"".join(records))
    except OSError as exc:  # a part written before the disk filled is a torn line: no run, cut off next time
        raise _write_failed(folder.run_table, exc) from None
    finally:
        os.close(fd)


#: Parsed ``runs.jsonl`` files: path -> (inode, bytes parsed, {run_id: record}); appends are
#: parsed incrementally.
_TABLE_CACHE: dict[str, tuple[int, int, dict[str, dict[str, Any]]]] = {}


def _table_records(path: Path) -> dict[str, dict[str, Any]]:
    """The complete records of a ``runs.jsonl`` by run id (the last record of an id wins)."""
    key = os.path.abspath(path)
    try:
        stat = os.stat(key)
    except FileNotFoundError:
        _TABLE_CACHE.pop(key, None)
        return {}
    except OSError as exc:
        raise StoreError(f"{path}: unreadable run table ({exc})") from None
    inode, offset, records = _TABLE_CACHE.get(key, (None, 0, {}))
    if inode != stat.st_ino or stat.st_size < offset:
        offset, records = 0, {}
    if stat.st_size > offset:
        with open(key, "rb") as fh:
            fh.seek(offset)
            data = fh.read()
        end = data.rfind(b"\n") + 1  # a torn last line is left for later (or for ever)
        for line in data[:end].splitlines():
            try:
                record = json.loads(line)
                run_id = record["run_id"]
                if isinstance(record["outcome"], dict) and isinstance(record["scene"], dict):
                    records[str(run_id)] = record
            except (ValueError, KeyError, TypeError):
                continue  # not a whole record: never counts as a finished run
        offset += end
    _TABLE_CACHE[key] = (stat.st_ino, offset, records)
    return records


def _table_record(path: Path) -> dict[str, Any] | None:
    """The ``runs.jsonl`` record a run address ``OUTDIR/runs/<id>.h5`` stands for, if any."""
    path = Path(path)
    if path.suffix != ".h5" or path.parent.name != "runs":
        return None
    record = _table_records(path.parent.parent / RUN_TABLE).get(path.stem)
    if record is not None and int(record.get("format_version", 0)) > FORMAT_VERSION:
        raise StoreError(f"{path.parent.parent / RUN_TABLE}: run {path.stem} written by a newer drumsweep "
                         f"(format {record['format_version']} > {FORMAT_VERSION}); upgrade drumsweep")
    return record


def _record_outcome(record: Mapping[str, Any]) -> dict[str, Any]:
    row = {"run_id": str(record["run_id"])}
    for key, value in record["outcome"].items():
        row[key] = float("nan") if value is None else value
    return row


def _write_h5md_header(f: h5py.File) -> None:
    h5md = f.create_group("h5md")
    h5md.attrs["version"] = np.array(H5MD_VERSION, dtype=np.int32)
    h5md.create_group("author").attrs["name"] = _fixed_str("drumsweep")
    creator = h5md.create_group("creator")
    creator.attrs["name"] = _fixed_str("drumsweep")
    creator.attrs["version"] = _fixed_str(package_version())
    units = h5md.create_group("modules").create_group("units")
    units.attrs["version"] = np.array(H5MD_UNITS_VERSION, dtype=np.int32)
    units.attrs["system"] = _fixed_str("SI")


def _write_parameters(f: h5py.File, result: RunResult) -> None:
    params = f.create_group("parameters", track_order=True)
    params.attrs["run_id"] = str(result.run_id)
    scene = result.scene.to_dict()
    params.attrs["scene_yaml"] = yaml.dump(scene, Dumper=_FAST_SAFE_DUMPER, sort_keys=False,
                                           allow_unicode=True)
    params.attrs["drumsweep_version"] = package_version()
    params.attrs["format_version"] = np.int32(FORMAT_VERSION)
    params.attrs["units_note"] = UNITS_NOTE
    _write_scene_groups(params.create_group("scene", track_order=True), scene)
    outcome = params.create_group("outcome", track_order=True)
    for key, value in _ordered_outcome(result.outcome):
        outcome.attrs[key] = _outcome_attr(key, value)


@contextlib.contextmanager
def _open_run(path: str | os.PathLike) -> Iterator[h5py.File]:
    """Open a run file for reading; StoreError naming the file if it is not a good one."""
    path = Path(path)
    hint = "rerunning the sweep redoes that run and replaces the file"
    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise StoreError(f"{path}: run file not found") from None
    except OSError as exc:
        raise StoreError(f"{path}: not a readable HDF5 run file ({exc}); {hint}") from None
    try:
        try:
            version = f["h5md"].attrs["version"]
            fmt = int(f["parameters"].attrs["format_version"])
            f["parameters/outcome"]
        except (KeyError, OSError, TypeError, ValueError) as exc:
            raise StoreError(f"{path}: not a complete drumsweep H5MD run file ({exc}); {hint}") from None
        if tuple(int(v) for v in version) != H5MD_VERSION:
            raise StoreError(f"{path}: H5MD version {tuple(version)} is not {H5MD_VERSION}")
        if fmt > FORMAT_VERSION:
            raise StoreError(
                f"{path}: written by a newer drumsweep (format {fmt} > {FORMAT_VERSION}); upgrade drumsweep"
            )
        yield f
    finally:
        f.close()


def read_outcome(path: str | os.PathLike) -> dict[str, Any]:
    """``{"run_id": ..., **outcome}`` of a run file, types restored (bool, int, float, str).

    Outcome values written as None come back as nan.  ``path`` may also be the address
    ``OUTDIR/runs/<id>.h5`` of a run stored without a trajectory in ``OUTDIR/runs.jsonl``.
    """
    if not os.path.exists(path) and (record := _table_record(path)) is not None:
        return _record_outcome(record)
    with _open_run(path) as f:
        try:
            row = {"run_id": plain(f["parameters"].attrs["run_id"])}
            for key, value in f["parameters/outcome"].attrs.items():
                row[key] = plain(value)
        except (KeyError, OSError) as exc:
            raise StoreError(f"{path}: cannot read the outcome ({exc})") from None
    return row


def read_scene(path: str | os.PathLike) -> dict[str, Any]:
    """The resolved scene a run file was written from (from ``/parameters/scene_yaml``), or
    that of a run of ``runs.jsonl`` (see :func:`read_outcome`)."""
    if not os.path.exists(path) and (record := _table_record(path)) is not None:
        return copy.deepcopy(record["scene"])
    with _open_run(path) as f:
        try:
            text = plain(f["parameters"].attrs["scene_yaml"])
            scene = yaml.safe_load(text)
        except (KeyError, OSError, yaml.YAMLError) as exc:
            raise StoreError(f"{path}: cannot read the scene ({exc})") from None
    if not isinstance(scene, dict):
        raise StoreError(f"{path}: /parameters/scene_yaml is not a mapping")
    return scene


def read_trajectory(path: str | os.PathLike) -> Trajectory | None:
    """The stored (possibly decimated) trajectory of a run file, or None if none was stored
    (always None for a run of ``runs.jsonl``, see :func:`read_outcome`)."""
    if not os.path.exists(path) and _table_record(path) is not None:
        return None
    with _open_run(path) as f:
        if "particles/all/position" not in f:
            return None
        try:
            p = f["particles/all"]
            o = f["observables"]
            return Trajectory(
                time=p["position/time"][()],
                step=p["position/step"][()],
                position=p["position/value"][..., :2],
                velocity=p["velocity/value"][..., :2],
                spin=p["angular_velocity/value"][()],
                phi=o["phi/value"][()],
                phi_unwrapped=o["phi_unwrapped/value"][()],
                wall_contact=o["wall_contact/value"][()].astype(bool),
                wall_normal_force=o["wall_normal_force/value"][()],
                drum_angle=o["drum_angle/value"][()],
            )
        except (KeyError, OSError) as exc:
            raise StoreError(f"{path}: incomplete trajectory ({exc})") from None


def read_riding_series(path: str | os.PathLike) -> dict[str, np.ndarray] | None:
    """A ramping bed's riding series from its run file or its line of ``runs.jsonl``
    (``bed.RIDING_FIELDS``: step, time and one array per field), or None if it has none (no
    bed, or no ramp)."""
    if not os.path.exists(path) and (record := _table_record(path)) is not None:
        if record.get("riding_series") is None:
            return None
        return {key: np.array([math.nan if v is None else v for v in values],
                              dtype=np.int64 if key == "step" else np.float64)
                for key, values in record["riding_series"].items()}
    with _open_run(path) as f:
        if "bed_observables" not in f:
            return None
        try:
            group = f["bed_observables"]
            series = {"step": group["riding_fraction/step"][()], "time": group["riding_fraction/time"][()]}
            for name, field, _ in RIDING_ELEMENTS:
                series[field] = group[f"{name}/value"][()]
        except (KeyError, OSError) as exc:
            raise StoreError(f"{path}: incomplete riding series ({exc})") from None
    return series


# --------------------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------------------

def results_table(
    rows: Sequence[Mapping[str, Any]], parameter_columns: Sequence[str] = ()
) -> pd.DataFrame:
    """results.csv as a DataFrame: run_id, the swept parameters, then OUTCOME_COLUMNS.

    Keys of ``rows`` outside those come last, in order of first appearance (nothing is
    dropped); missing values are NaN.
    """
    columns = ["run_id", *[c for c in parameter_columns if c != "run_id"]]
    columns += [c for c in OUTCOME_COLUMNS if c not in columns]
    seen = set(columns)
    for row in rows:
        for key in row:
            if key not in seen:
                columns.append(key)
                seen.add(key)
    return pd.DataFrame(list(rows), columns=columns)


def write_results(
    folder: OutputFolder, rows: Sequence[Mapping[str, Any]], parameter_columns: Sequence[str]
) -> None:
    """Write results.csv (one row per run, see :func:`results_table`) atomically."""
    folder.check_present()
    _make_root(folder)
    atomic_write_text(folder.results_csv, results_table(rows, parameter_columns).to_csv(index=False))


def write_summary(folder: OutputFolder, rows: Sequence[Mapping[str, Any]]) -> None:
    """Write summary.csv (one row per curve point; columns in order of first appearance)."""
    folder.check_present()
    _make_root(folder)
    write_csv(folder.summary_csv, rows)


def _make_root(folder: OutputFolder) -> None:
    try:
        folder.root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _write_failed(folder.root, exc) from None


def _read_table(path: Path, what: str) -> pd.DataFrame:
    if not path.is_file():
        raise StoreError(f"{path}: no {what} here; run `drumsweep run CONFIG -o OUTDIR` first")
    try:
        # Only empty cells are missing values: a failure_reason "nan" or a regime "NA" is text.
        frame = pd.read_csv(path, keep_default_na=False, na_values=[""],
                            dtype={c: str for c in TEXT_COLUMNS})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError) as exc:
        raise StoreError(f"{path}: unreadable {what} ({exc}); rerun `drumsweep run CONFIG -o OUTDIR`") from None
    for column in TEXT_COLUMNS:
        if column in frame:
            frame[column] = frame[column].fillna("")
    return frame


def load_results(folder: OutputFolder) -> pd.DataFrame:
    """results.csv of ``folder`` (StoreError naming the file if it is missing or unreadable)."""
    return _read_table(folder.results_csv, "results.csv")


def load_summary(folder: OutputFolder) -> pd.DataFrame:
    """summary.csv of ``folder`` (StoreError naming the file if it is missing or unreadable)."""
    return _read_table(folder.summary_csv, "summary.csv")
