"""Reading a sweep folder into tidy tables, the summary table as text, and per-run series.

Downstream of ``drumsweep.store`` (which owns the folder layout) and upstream of
``drumsweep.plot``.  Nothing here draws or writes files.

What a sweep folder holds (its layout: ``drumsweep.store``) and what this module makes of it:

- :func:`load_sweep` -> :class:`SweepData`: the sweep record (``sweep.yaml``: the resolved
  config under ``config``, the ``kind`` -- ``critical_omega``, ``critical_n``, ``grid``, or
  ``scene`` for a config without a ``sweep:`` block -- and the ``parameter_columns``),
  ``results.csv`` (one row per run) and ``summary.csv`` (one row per curve point).  Without
  a ``parameter_columns`` entry the swept columns are those of results.csv between
  ``run_id`` and the first outcome column (:data:`drumsweep.result.OUTCOME_COLUMNS`).
- :func:`format_summary`: the summary as an aligned text table, CSV or Markdown.  Numbers
  are printed exactly as summary.csv holds them (shortest text that reads back to the same
  float), unless a number of significant digits is asked for.
- :func:`load_run` -> :class:`RunData`: one ``runs/<id>.h5`` file with its scene, outcome and
  trajectory, and the derived series the figures need: orbital rate dphi/dt
  (:func:`orbital_rate`), the steady oscillation of <phi> (:func:`steady_oscillation`, the
  rule of the outcome columns: ``outcome.oscillation``).
- :meth:`SweepData.to_xarray`: a grid sweep as a labelled N-dimensional ``xarray.Dataset``
  (dimensions named by the swept dotted keys, outcomes as data variables).

Units: SI; angles in radians in arrays, degrees in columns ending in ``_deg``; Omega in rad/s.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from .result import MAIN_OUTCOMES, OUTCOME_COLUMNS, Trajectory, format_number
from .scene import ResolvedScene
from .store import OutputFolder, StoreError, load_results, load_summary, read_outcome, read_scene, read_trajectory

#: Sweep kinds a folder can hold; "scene" is a run of one scene (no ``sweep:`` block).
SWEEP_KINDS = ("critical_omega", "critical_n", "grid", "hysteresis", "scene")

#: Units of the columns of results.csv and summary.csv, for table headers and axis labels.
COLUMN_UNITS: dict[str, str] = {
    "omega": "rad/s", "drum.omega": "rad/s", "omega_c": "rad/s", "omega_low": "rad/s",
    "omega_high": "rad/s", "t_centrifugal_s": "s", "t_free_flight_s": "s",
    "first_turning_point_deg": "deg", "phi_max_deg": "deg", "phi_min_deg": "deg",
    "mean_phi_deg": "deg", "amplitude_deg": "deg", "oscillation_omega_rad_s": "rad/s",
    "simulated_time_s": "s", "wall_time_s": "s", "skipped_time_s": "s",
    "drum.diameter": "m", "particles.diameter": "m", "contact.stiffness": "N/m",
    "time.end": "s", "drum.spin_up_time": "s",
    "rate": "rad/s^2", "ramp_rate": "rad/s^2", "omega_up": "rad/s", "omega_down": "rad/s", "omega_down_bound": "rad/s",
    "omega_up_rad_s": "rad/s", "omega_down_rad_s": "rad/s",
}


class MissingData(StoreError):
    """A file holds less than what was asked of it (e.g. no trajectory); the message says what."""


# --------------------------------------------------------------------------- sweep folder
@dataclass
class SweepData:
    """One output folder read into tables.  ``summary`` is None when summary.csv is absent.

    ``record`` is sweep.yaml as a mapping, ``config`` the resolved config in it (name, scene,
    sweep, output), ``parameter_columns`` the swept columns of results.csv.
    """

    root: Path
    record: dict[str, Any]
    kind: str
    results: pd.DataFrame
    summary: pd.DataFrame | None
    parameter_columns: list[str]

    @property
    def config(self) -> dict[str, Any]:
        config = self.record.get("config")
        return config if isinstance(config, dict) else self.record

    @property
    def sweep(self) -> dict[str, Any]:
        return self.config.get("sweep") or {}

    @property
    def name(self) -> str:
        return str(self.config.get("name") or self.root.name)

    @property
    def geometry(self) -> dict[str, float]:
        """drum_diameter, particle_diameter [m] and gravity [m/s^2] of the swept scene."""
        return scene_geometry(self.config.get("scene") or {})

    def run_path(self, run_id: str) -> Path:
        return OutputFolder(self.root).run_path(run_id)

    def to_xarray(self):
        """A grid sweep as an ``xarray.Dataset``: one dimension per swept dotted key (named by it,
        e.g. ``"drum.omega"``, coordinates its sorted values), one data variable per outcome
        column of results.csv and ``run_id``; a grid point without a row (a sweep still running)
        is NaN.  Units (``COLUMN_UNITS``) are in each variable's ``attrs["units"]``; the sweep's
        name and kind in the Dataset's attrs.

        Needs xarray (``pip install drumsweep[xarray]``).  Only grid sweeps: the points of a
        critical search do not fill a grid (``summary`` holds their curves).
        """
        if self.kind != "grid":
            raise MissingData(f"{self.root}: to_xarray needs a grid sweep, this is a {self.kind} sweep; "
                              "its curves are in .summary")
        try:
            import xarray  # noqa: F401  (pandas' to_xarray needs it)
        except ImportError:
            raise MissingData("to_xarray needs xarray: pip install 'drumsweep[xarray]'") from None
        dims = list(self.parameter_columns)
        keep = dims + ["run_id"] + [c for c in self.results.columns if c in OUTCOME_COLUMNS and c not in dims]
        table = self.results[keep].drop_duplicates(subset=dims, keep="last").set_index(dims).sort_index()
        data = table.to_xarray()
        for name in list(data.coords) + list(data.data_vars):
            if name in COLUMN_UNITS:
                data[name].attrs["units"] = COLUMN_UNITS[name]
        data.attrs.update(name=self.name, kind=self.kind, source=str(self.root))
        return data


def parameter_columns(results: pd.DataFrame) -> list[str]:
    """Columns of a results table between ``run_id`` and the first outcome column."""
    columns = [c for c in results.columns if c != "run_id"]
    out = []
    for column in columns:
        if column in OUTCOME_COLUMNS:
            break
        out.append(column)
    return out


def scene_geometry(scene: dict[str, Any]) -> dict[str, float]:
    """Drum and particle diameter [m] and gravity [m/s^2] of a config-shaped scene mapping
    (as ``sweep.yaml`` stores it), validated as a ``config.Scene``."""
    from pydantic import ValidationError

    from .config import Scene, with_renamed_keys

    try:
        parsed = Scene.model_validate(with_renamed_keys(scene))
    except ValidationError as exc:
        raise StoreError(f"the stored scene is not a valid scene of this drumsweep: {exc.errors()[0]['msg']}") from None
    return {"drum_diameter": parsed.drum.diameter, "particle_diameter": parsed.particles.diameter,
            "gravity": parsed.gravity}


def read_record(folder: OutputFolder) -> dict[str, Any]:
    """``sweep.yaml`` of an output folder as a mapping (the resolved config is under ``config``)."""
    path = folder.sweep_yaml
    if not path.is_file():
        raise StoreError(f"{path}: not found; is {folder.root} a drumsweep output folder "
                         "(made by `drumsweep run CONFIG -o OUTDIR`)?")
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise StoreError(f"{path}: unreadable ({exc})") from None
    if not isinstance(data, dict):
        raise StoreError(f"{path}: not a mapping")
    return data


def sweep_kind(record: dict[str, Any]) -> str:
    """The sweep kind of a sweep.yaml record: its ``kind``, else ``config.sweep.kind``, else "scene"."""
    kind = record.get("kind")
    if kind is None:
        config = record.get("config") if isinstance(record.get("config"), dict) else record
        sweep = config.get("sweep")
        kind = sweep.get("kind") if isinstance(sweep, dict) else "scene"
    if kind not in SWEEP_KINDS:
        raise StoreError(f"sweep.yaml: unknown sweep kind {kind!r} "
                         "(expected grid, critical_omega, critical_n, hysteresis or scene)")
    return kind


def load_sweep(outdir: str | Path) -> SweepData:
    """Read an output folder: sweep.yaml, results.csv and (if present) summary.csv."""
    root = Path(outdir)
    if not root.is_dir():
        raise StoreError(f"{root}: no such output folder")
    folder = OutputFolder(root)
    record = read_record(folder)
    results = load_results(folder)
    summary = load_summary(folder) if folder.summary_csv.is_file() else None
    columns = record.get("parameter_columns")
    if not isinstance(columns, list) or not all(c in results for c in columns):
        columns = parameter_columns(results)
    return SweepData(root=root, record=record, kind=sweep_kind(record), results=results, summary=summary,
                     parameter_columns=[str(c) for c in columns])


# --------------------------------------------------------------------------- summary helpers
def parse_fractions(text: Any) -> list[tuple[int, float]]:
    """``"2:0;3:0.4;4:1"`` (summary.csv ``fractions``) -> [(2, 0.0), (3, 0.4), (4, 1.0)], sorted by N."""
    if text is None or (isinstance(text, float) and math.isnan(text)):
        return []
    pairs = []
    for item in str(text).split(";"):
        item = item.strip()
        if not item:
            continue
        count, _, fraction = item.partition(":")
        try:
            pairs.append((int(float(count)), float(fraction)))
        except ValueError:
            raise StoreError(f"summary.csv: cannot read fractions entry {item!r} (expected N:fraction)") from None
    return sorted(pairs)


def parse_fraction_bounds(text: Any) -> list[tuple[int, float, float]]:
    """``"2:0-0.4345;12:0.4385-1"`` (summary.csv ``fraction_bounds``) -> [(2, 0.0, 0.4345),
    (12, 0.4385, 1.0)], sorted by N: the 95 % interval of the centrifugal fraction per N."""
    if text is None or (isinstance(text, float) and math.isnan(text)):
        return []
    triples = []
    for item in str(text).split(";"):
        item = item.strip()
        if not item:
            continue
        count, _, bounds = item.partition(":")
        low, _, high = bounds.partition("-")
        try:
            triples.append((int(float(count)), float(low), float(high)))
        except ValueError:
            raise StoreError(f"summary.csv: cannot read fraction_bounds entry {item!r} (expected N:low-high)") from None
    return sorted(triples)


def parse_values(value: Any) -> list[float]:
    """A summary.csv cell holding numbers joined by ";" (e.g. ``non_monotone``) as floats; [] if empty."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return []
    if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
        return [float(value)]
    out = []
    for item in str(value).split(";"):
        item = item.strip()
        if item:
            try:
                out.append(float(item))
            except ValueError:
                raise StoreError(f"summary.csv: cannot read {item!r} as a number") from None
    return out


def fraction_spread(text: Any) -> tuple[float, float]:
    """(lowest N at which any seed went centrifugal, lowest N at which every seed did), nan if none.

    Only the N the search evaluated count (a bisection skips most), so the second number is
    an upper bound of where the seeds stop mattering.  This is the seed spread of N_c drawn
    as an error bar.
    """
    pairs = parse_fractions(text)
    any_n = next((n for n, f in pairs if f > 0), math.nan)
    all_n = next((n for n, f in pairs if f >= 1.0), math.nan)
    return float(any_n), float(all_n)


def regime_spans(summary: pd.DataFrame, column: str = "wall_friction") -> list[tuple[float, float, str]]:
    """Contiguous runs of equal ``regime`` along mu_w: [(mu_from, mu_to, regime), ...].

    Boundaries lie half-way between neighbouring points of different regime; the outer
    spans reach half a spacing beyond the first and last point.
    """
    frame = summary.dropna(subset=[column]).sort_values(column)
    x = frame[column].to_numpy(dtype=float)
    regimes = frame["regime"].astype(str).to_numpy()
    if x.size == 0:
        return []
    half = 0.5 * (np.diff(x).min() if x.size > 1 else 0.05)
    spans = []
    start = x[0] - half
    for i in range(1, x.size + 1):
        if i == x.size or regimes[i] != regimes[i - 1]:
            stop = x[-1] + half if i == x.size else 0.5 * (x[i - 1] + x[i])
            spans.append((float(start), float(stop), str(regimes[i - 1])))
            start = stop
    return spans


def regime_boundaries(summary: pd.DataFrame) -> dict[str, float]:
    """mu_w of the I/II and II/III boundaries (the first change between those regimes), nan if absent.

    A direct change from I to III counts as both boundaries.
    """
    out = {"I/II": math.nan, "II/III": math.nan}
    spans = regime_spans(summary)
    for (_, stop, left), (_, _, right) in zip(spans, spans[1:]):
        keys = {("I", "II"): ["I/II"], ("II", "III"): ["II/III"], ("I", "III"): ["I/II", "II/III"]}
        for key in keys.get((left, right), keys.get((right, left), [])):
            if math.isnan(out[key]):
                out[key] = stop
    return out


# --------------------------------------------------------------------------- summary as text
def summary_frame(data: SweepData) -> pd.DataFrame:
    """The table ``drumsweep summary`` prints: summary.csv as stored.

    A folder without summary.csv (one scene) shows its results.csv: swept parameters and the
    main outcomes.
    """
    if data.summary is not None:
        return data.summary
    keep = ["run_id", *data.parameter_columns, *[c for c in MAIN_OUTCOMES if c in data.results]]
    return data.results[[c for c in keep if c in data.results]]


def _header(column: str) -> str:
    unit = COLUMN_UNITS.get(column)
    return f"{column} [{unit}]" if unit else column


def _is_numeric(series: pd.Series) -> bool:
    return pd.api.types.is_numeric_dtype(series) and not pd.api.types.is_bool_dtype(series)


def format_summary(frame: pd.DataFrame, fmt: str = "table", digits: int | None = None) -> str:
    """The summary as text: ``table`` (aligned columns, units in the header), ``csv`` or ``markdown``.

    With ``digits`` None every number is printed exactly as summary.csv holds it, so a number
    read back from the printed table equals the one in the file.
    """
    if fmt == "csv":
        if digits is None:
            return frame.to_csv(index=False)
        return frame.map(lambda v: format_number(v, digits) if isinstance(v, (float, np.floating)) else v) \
            .to_csv(index=False)
    headers = [_header(c) for c in frame.columns]
    rows = [[format_number(v, digits) for v in row] for row in frame.itertuples(index=False, name=None)]
    numeric = [_is_numeric(frame[c]) for c in frame.columns]
    if fmt == "markdown":
        lines = ["| " + " | ".join(headers) + " |",
                 "|" + "|".join("---:" if n else ":---" for n in numeric) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        return "\n".join(lines) + "\n"
    if fmt != "table":
        raise ValueError(f"unknown format {fmt!r}: use table, csv or markdown")
    widths = [max([len(h)] + [len(r[i]) for r in rows]) for i, h in enumerate(headers)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w) if n else c.ljust(w) for c, w, n in zip(cells, widths, numeric)).rstrip()

    out = [line(headers), "  ".join("-" * w for w in widths)]
    out += [line(row) for row in rows]
    return "\n".join(out) + "\n"


def summary_text(data: SweepData, fmt: str = "table", digits: int | None = None) -> str:
    """What ``drumsweep summary`` prints: a title line and the table, or, for ``csv`` without
    rounding, summary.csv itself (byte for byte)."""
    if fmt == "csv" and digits is None and data.summary is not None:
        return OutputFolder(data.root).summary_csv.read_text()
    text = format_summary(summary_frame(data), fmt, digits)
    return f"{summary_title(data)}\n{text}" if fmt == "table" else text


def summary_title(data: SweepData) -> str:
    """One line naming the study, its kind and its size."""
    runs = len(data.results)
    points = len(data.summary) if data.summary is not None else runs
    what = {"critical_omega": "Omega_c per mu_w", "critical_n": "N_c per (mu, mu_w)",
            "grid": "grid", "hysteresis": "omega_up / omega_down per (mu_w, rate)",
            "scene": "one scene"}[data.kind]
    failed = int((data.results.get("status", pd.Series(dtype=str)) == "failed").sum())
    tail = f", {failed} failed" if failed else ""
    return f"{data.name}: {what}, {points} rows from {runs} runs{tail} ({data.root})"


# --------------------------------------------------------------------------- runs
@dataclass
class RunData:
    """One run file: its resolved scene, outcome and trajectory."""

    path: Path
    run_id: str
    scene: ResolvedScene
    outcome: dict[str, Any]
    trajectory: Trajectory | None

    @property
    def omega(self) -> float:
        """Drum angular velocity Omega [rad/s] (the plateau of its profile)."""
        return self.scene.omega

    @property
    def wall_friction(self) -> float:
        return self.scene.wall_friction

    @property
    def friction(self) -> float:
        return self.scene.friction

    @property
    def count(self) -> int:
        return self.scene.count

    @property
    def rotating(self) -> bool:
        return self.scene.rotating

    @property
    def drum_radius(self) -> float:
        return self.scene.drum_radius

    @property
    def particle_radius(self) -> float:
        """r [m] (with a size distribution: of its centre diameter)."""
        return self.scene.radius

    @property
    def particle_radii(self) -> np.ndarray:
        """The N radii [m]."""
        return self.scene.particle_radii

    @property
    def centre_radius(self) -> float:
        """R = D/2 - d/2 [m]."""
        return self.scene.centre_radius

    @property
    def gravity(self) -> float:
        return self.scene.gravity

    @property
    def label(self) -> str:
        """Short description for titles (matplotlib mathtext): N, rotating, mu_w, mu, Omega."""
        parts = [f"$N$ = {self.count}" + (" rotating" if self.rotating else ""),
                 f"$\\mu_w$ = {self.wall_friction:g}"]
        if self.count > 1:
            parts.append(f"$\\mu$ = {self.friction:g}")
        parts.append(f"$\\Omega$ = {self.omega:g} rad/s")
        return ", ".join(parts)

    def require_trajectory(self) -> Trajectory:
        if self.trajectory is None or len(self.trajectory.time) == 0:
            raise MissingData(f"{self.path}: no trajectory stored (the run was made with "
                              "output.trajectory: false); rerun it with output.trajectory: true")
        return self.trajectory


def load_run(path: str | Path) -> RunData:
    """Read one ``runs/<id>.h5`` file (StoreError naming the file if it is missing or bad)."""
    path = Path(path)
    outcome = read_outcome(path)
    try:
        scene = ResolvedScene.from_dict(read_scene(path))
    except (TypeError, ValueError) as exc:
        raise StoreError(f"{path}: {exc}") from None
    return RunData(path=path, run_id=str(outcome.pop("run_id")), scene=scene, outcome=outcome,
                   trajectory=read_trajectory(path))


def has_trajectory(path: str | Path) -> bool:
    try:
        return read_trajectory(path) is not None
    except StoreError:
        return False


def orbital_rate(traj: Trajectory) -> np.ndarray:
    """dphi/dt (S, N) [rad/s] from positions and velocities: (x v_y - y v_x) / |x|^2.

    phi = atan2(x, -y) grows counter-clockwise, the drum's sense of rotation for Omega > 0.
    """
    x, y = traj.position[..., 0], traj.position[..., 1]
    vx, vy = traj.velocity[..., 0], traj.velocity[..., 1]
    r2 = np.maximum(x * x + y * y, 1e-30)
    return (x * vy - y * vx) / r2


def drum_omega_series(run: RunData) -> np.ndarray:
    """Omega(t) [rad/s] at the stored samples, from the run's drum profile (``kernels.drum_omegas``)."""
    from .kernels import drum_omegas  # numba, imported only by the figures that need it
    from .outcome import profile

    return drum_omegas(np.asarray(run.require_trajectory().time, dtype=float), profile(run.scene))


def revolution_rate(traj: Trajectory, revolutions: float = 1.0) -> np.ndarray:
    """Mean orbital advance over the last ``revolutions`` drum revolutions / drum turn (S,).

    At sample j: (<phi>(j) - <phi>(i)) / (drum(j) - drum(i)) with i the latest sample at
    least ``revolutions`` drum revolutions behind; about (D/2)/R = 1.1 for a particle riding
    with the wall, about 0 for one oscillating at the bottom; NaN before the drum turned that
    far.  Smoother than dphi/dt / Omega, which swings with every oscillation.
    """
    drum = np.asarray(traj.drum_angle, dtype=float)
    direction = 1.0 if drum.size and drum[-1] >= drum[0] else -1.0
    turned = direction * (drum - drum[0])
    behind = np.searchsorted(turned, turned - 2.0 * math.pi * revolutions, side="right") - 1
    phi = traj.mean_phi
    out = np.full(drum.size, np.nan)
    ok = (behind >= 0) & (turned >= 2.0 * math.pi * revolutions)
    j = np.nonzero(ok)[0]
    i = behind[ok]
    out[j] = direction * (phi[j] - phi[i]) / (turned[j] - turned[i])
    return out


def steady_oscillation(run: RunData, since: float | None = None, until: float | None = None) -> dict[str, float]:
    """The oscillation of <phi>(t) of the stored trajectory in [``since``, ``until``] [s]:
    ``outcome.oscillation`` (the rule of the outcome columns) in degrees.

    Defaults: after the transient, the second half of the stored time (the outcome columns
    of a run stopped as periodic use its last cycles instead).  Keys: ``mean_deg`` (time
    average over whole cycles), ``amplitude_deg``, ``max_deg`` and ``min_deg`` (means of
    the maxima and of the minima), ``omega_rad_s`` (2 pi / period); nan where <phi> does not
    oscillate (see ``outcome.oscillation``).
    """
    from .outcome import oscillation  # numba, imported only by the figures that need it

    traj = run.require_trajectory()
    return oscillation(traj.time, traj.mean_phi, since=since, until=until).degrees()


def rate_on_first_rise(run: RunData, angle: float, particle: int = 0) -> float:
    """dphi/dt [rad/s] of one particle when phi first reaches ``angle`` [rad] (linear interpolation).

    nan if phi never gets there.
    """
    traj = run.require_trajectory()
    phi = traj.phi_unwrapped[:, particle]
    rate = orbital_rate(traj)[:, particle]
    above = np.nonzero(phi >= angle)[0]
    if above.size == 0 or above[0] == 0:
        return math.nan
    i = int(above[0])
    w = (angle - phi[i - 1]) / (phi[i] - phi[i - 1]) if phi[i] != phi[i - 1] else 0.0
    return float(rate[i - 1] + w * (rate[i] - rate[i - 1]))


def nearest_sample(traj: Trajectory, times: Iterable[float]) -> list[int]:
    """Indices of the stored samples closest to the given times [s] (clipped to the run)."""
    t = traj.time
    return [int(np.clip(np.searchsorted(t, x), 0, t.size - 1)) if x <= t[-1] else t.size - 1 for x in times]


# --------------------------------------------------------------------------- representative runs
def representative_runs(data: SweepData, limit: int = 4) -> list[str]:
    """Up to ``limit`` run ids worth a per-run figure, only runs whose file holds a trajectory.

    critical_omega: per regime found, the mu_w in its middle at the first centrifugal Omega
    (regime I: the highest Omega run).  critical_n: the middle (mu, mu_w) point at N_c and
    N_c - 1.  grid and scene: every run if they are few, else the first, middle and last.
    """
    results = data.results
    if "status" in results:
        results = results[results["status"] == "ok"]
    if results.empty:
        return []
    chosen: list[str] = []
    summary = data.summary
    if data.kind == "critical_omega" and summary is not None and {"wall_friction", "omega"} <= set(results):
        for regime in ("I", "II", "III"):
            rows = summary[summary["regime"].astype(str) == regime].sort_values("wall_friction")
            if rows.empty:
                continue
            row = rows.iloc[len(rows) // 2]
            runs = results[np.isclose(results["wall_friction"], row["wall_friction"])]
            if regime != "I" and "centrifugal" in runs:
                hit = runs[runs["centrifugal"].astype(bool)]
                runs = hit if not hit.empty else runs
                runs = runs.sort_values("omega")
                chosen.extend(runs["run_id"].iloc[:1])
            else:
                chosen.extend(runs.sort_values("omega")["run_id"].iloc[-1:])
    elif data.kind == "critical_n" and summary is not None and {"count", "wall_friction"} <= set(results):
        rows = summary.dropna(subset=["n_c"]) if "n_c" in summary else summary.iloc[0:0]
        if not rows.empty:
            row = rows.iloc[len(rows) // 2]
            runs = results[np.isclose(results["wall_friction"], row["wall_friction"])]
            if "friction" in runs and "friction" in row:
                runs = runs[np.isclose(runs["friction"], row["friction"])]
            for n in (int(row["n_c"]), int(row["n_c"]) - 1):
                hit = runs[runs["count"] == n]
                if "seed" in hit:
                    hit = hit.sort_values("seed")
                chosen.extend(hit["run_id"].iloc[:1])
    if not chosen:
        ids = list(results["run_id"])
        chosen = ids if len(ids) <= limit else [ids[0], ids[len(ids) // 2], ids[-1]]
    unique = list(dict.fromkeys(str(i) for i in chosen))
    return [i for i in unique if has_trajectory(data.run_path(i))][:limit]


def runs_with_trajectories(data: SweepData, limit: int = 8) -> list[str]:
    """Ids of all runs with a stored trajectory when there are at most ``limit`` runs, else []."""
    if len(data.results) > limit:
        return []
    ids = [str(i) for i in data.results["run_id"]]
    return [i for i in ids if has_trajectory(data.run_path(i))]
