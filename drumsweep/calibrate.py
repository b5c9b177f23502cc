"""Calibration: fit scene parameters so that drumsweep's runs reproduce target data.

``drumsweep calibrate CONFIG`` reads the config's ``calibrate:`` block (``config.Calibrate``)
and a target table, and searches the parameters that minimise the loss

    L(p) = sum_i w_i (s_i(p) - y_i)^2

over the target's rows i: y_i the observed value, s_i(p) the value the runs give with the
candidate parameters p, w_i = 1 / sigma_i^2 from an ``uncertainty`` column (or that column
itself if it is named ``weight``; 1 without one).  A point whose run failed, ended
undecided, or gives no value (e.g. no oscillation to measure, Omega_c beyond omega.max)
counts with the residual ``missing_residual`` (default 10 standard deviations of the
observed values), so a candidate cannot improve its loss by losing points and a fit that
loses none is always preferred.

Contract.  This module plans and bookkeeps; runs go through ``sweep.execute`` (the same
workers, pools and Dask as ``drumsweep run``), one sweep per evaluation into
``OUTDIR/evaluations/<NNNN>/``:

* an outcome column of results.csv (``observe: mean_phi_deg``): a grid sweep over the
  target's key columns (the product of their distinct values; no sweep block in the config,
  and without key columns the one scene), the value read from that point's row;
* ``observe: omega_c`` / ``n_c``: the config's critical_omega / critical_n sweep with its
  ``wall_friction`` (and ``friction``) values replaced by the target's, the value read from
  summary.csv.

The search (:func:`search`) works in coordinates scaled to [0, 1] per parameter:
``bounded`` (Brent's bounded minimiser, ``scipy.optimize.minimize_scalar``) for one
continuous parameter; for several ``differential_evolution+nelder-mead``: seeded
differential evolution for half the budget, then Nelder-Mead with bounds from its best point
(``auto`` picks these two); or ``nelder-mead``, ``powell`` (with bounds) or
``differential_evolution`` alone.  Each
combination of categorical ``choices`` is fitted on its own and the best kept.  Candidates
are rounded to 12 significant digits, every distinct candidate is one evaluation, and the
search stops after ``max_evaluations`` of them (per combination) or when the candidates
agree within ``tolerance`` of each range.

Resume: every evaluation is a row of ``calibration.csv`` (rewritten atomically after each);
a rerun replays the deterministic search and takes the loss of every candidate it finds
there instead of running it, so it continues where it stopped and ends where an
uninterrupted run would.  Inside an evaluation, finished runs are reused by run id.

Uncertainty (:func:`gauss_newton`): at the optimum, the Jacobian J of the residuals by
central differences (step ``step`` x range; one-sided at a bound) gives the covariance
C = (J^T W J)^-1, scaled by s^2 = L / (n - p) when the weights are not absolute (no sigma
column).  These 2 evaluations per continuous parameter are rows of calibration.csv too.

Output folder (``OUTDIR``)::

    calibration.yaml   the record: config, target, method, best parameters, their
                       standard errors and correlations, loss, per-point residuals
    calibration.csv    one row per evaluation: evaluation, purpose, parameters, loss,
                       points_missing, wall_time_s
    fit.csv            per target point: keys, observed, weight, simulated, residual
    target.csv         a copy of the target table
    best.yaml          the config with the best parameters filled in and the sweep of the
                       target's points (``drumsweep run best.yaml`` reruns the best fit)
    evaluations/NNNN/  the sweep folder of each evaluation
    figures/           calibration_fit and calibration_loss (``drumsweep plot OUTDIR``)
"""
from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import io
import itertools
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd
import yaml
from pydantic import BaseModel

from . import store
from .config import (
    Calibrate,
    Config,
    ConfigError,
    CriticalNSweep,
    CriticalOmegaSweep,
    ParameterChoices,
    ParameterRange,
    dotted_get,
    parse_config,
    scene_with,
    value_list,
)
from .result import OUTCOME_COLUMNS, format_number, plain

if TYPE_CHECKING:  # executor imports numba: only when calibrating
    from .executor import SchedulerFile

#: Outcome columns of results.csv that hold text, not a value to fit.
TEXT_OUTCOMES = ("status", "failure_reason", "state", "regime", "stop_reason")
#: Observables read from a critical sweep's summary.csv, with the sweep kind they need.
CRITICAL_OBSERVABLES = {"omega_c": "critical_omega", "n_c": "critical_n"}
#: Key columns a critical sweep's target may have (dotted aliases map to the summary name).
CRITICAL_KEYS = {
    "critical_omega": {"wall_friction": "wall_friction", "contact.wall_friction": "wall_friction"},
    "critical_n": {"wall_friction": "wall_friction", "contact.wall_friction": "wall_friction",
                   "friction": "friction", "contact.friction": "friction"},
}
#: Scene keys a critical sweep sets itself (they cannot be fitted).
CRITICAL_FIXED = {
    "critical_omega": ("contact.wall_friction", "drum.omega", "particles.count", "particles.rotating"),
    "critical_n": ("contact.wall_friction", "contact.friction", "particles.count", "seed"),
}
#: Significant digits of a candidate parameter value (so it reads back from calibration.csv unchanged).
CANDIDATE_DIGITS = 12
#: Without a TTY, a progress line per evaluation goes to stderr at most this often [s].
PLAIN_PROGRESS_S = 5.0
#: Files of a calibration folder.
RECORD, TABLE, FIT, TARGET_COPY, BEST = "calibration.yaml", "calibration.csv", "fit.csv", "target.csv", "best.yaml"


def is_calibration_folder(path: str | Path) -> bool:
    """Whether ``path`` is the output folder of ``drumsweep calibrate`` (it holds calibration.yaml)."""
    return (Path(path) / RECORD).is_file()


# =========================================================================== target
@dataclass(frozen=True)
class Target:
    """The validated target table of a calibration.

    ``keys`` are its key columns as the target names them, ``sweep_keys`` the same as the
    evaluation's sweep names them (a dotted scene key for a grid; ``wall_friction`` /
    ``friction`` for a critical sweep); ``points`` the key values per row; ``observed`` and
    ``weights`` per row; ``kind`` the sweep of an evaluation (grid, scene, critical_omega,
    critical_n).
    """

    path: Path
    frame: pd.DataFrame
    observe: str
    keys: tuple[str, ...]
    sweep_keys: tuple[str, ...]
    points: list[tuple]
    observed: np.ndarray
    weights: np.ndarray
    absolute_weights: bool  # sigma given: the covariance is not rescaled by the residual scatter
    kind: str
    sha256: str

    @property
    def size(self) -> int:
        return len(self.observed)

    def axes(self) -> dict[str, list]:
        """The distinct values of each key column, in order of first appearance."""
        return {key: list(dict.fromkeys(point[i] for point in self.points)) for i, key in enumerate(self.sweep_keys)}


def _observable_kind(config: Config) -> str:
    calibrate = config.calibrate
    observe = calibrate.observe
    if observe in CRITICAL_OBSERVABLES:
        needed = CRITICAL_OBSERVABLES[observe]
        kinds = {"critical_omega": CriticalOmegaSweep, "critical_n": CriticalNSweep}
        if not isinstance(config.sweep, kinds[needed]):
            raise ConfigError(f"calibrate.observe: {observe} needs a sweep block of kind {needed} "
                              f"(its omega / count search); add one, e.g. sweep: {{kind: {needed}, ...}}")
        return needed
    if observe not in OUTCOME_COLUMNS or observe in TEXT_OUTCOMES:
        numeric = [c for c in OUTCOME_COLUMNS if c not in TEXT_OUTCOMES]
        raise ConfigError(f"calibrate.observe: {observe!r} is not a numeric outcome; use a results.csv column "
                          f"({', '.join(numeric[:6])}, ...) or omega_c / n_c with a critical sweep block")
    if config.sweep is not None:
        raise ConfigError(f"sweep: calibrating {observe} runs the target's points as a grid of their key "
                          "columns; remove the sweep block (it is only used with omega_c / n_c)")
    return "grid"


def _cell_number(value: Any) -> float:
    if isinstance(value, str):
        lowered = value.strip().lower()
        if lowered in ("true", "false"):
            return 1.0 if lowered == "true" else 0.0
    return float(value)


def load_target(config: Config, config_dir: str | Path = ".") -> Target:
    """Read and validate the target table of ``config.calibrate`` (path relative to ``config_dir``).

    ``ConfigError`` with one line naming the file, the column or the key: a missing, empty or
    unreadable file, a missing observe / uncertainty column, a column that is neither a scene
    key nor the observed one (or that is an outcome), an empty or NaN cell, a sigma <= 0 or
    weight < 0, a fitted parameter that is no scene key, not a number, or also a target column.
    """
    calibrate = config.calibrate
    if calibrate is None:
        raise ConfigError("calibrate: the config has no calibrate block; add calibrate: {target, observe, "
                          "parameters}")
    kind = _observable_kind(config)
    path = Path(config_dir) / calibrate.target
    if not path.is_file():
        raise ConfigError(f"{path}: no such target file (calibrate.target, relative to the config file)")
    try:
        raw = path.read_bytes()
        frame = pd.read_csv(io.BytesIO(raw), keep_default_na=False, na_values=[""], dtype=str,
                            skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise ConfigError(f"{path}: the target file is empty; give a header line and at least one row") from None
    except (OSError, pd.errors.ParserError, UnicodeDecodeError, ValueError) as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise ConfigError(f"{path}: not a readable CSV target ({first})") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    if frame.empty:
        raise ConfigError(f"{path}: the target file has a header but no rows; give at least one target point")
    columns = list(frame.columns)
    if len(set(columns)) != len(columns):
        raise ConfigError(f"{path}: a column name appears twice ({', '.join(columns)})")
    observe = calibrate.observe
    if observe not in columns:
        raise ConfigError(f"{path}: no column {observe!r} (calibrate.observe); the columns are {', '.join(columns)}")
    sigma = calibrate.uncertainty
    if sigma is not None and sigma not in columns:
        raise ConfigError(f"{path}: no column {sigma!r} (calibrate.uncertainty); the columns are "
                          f"{', '.join(columns)}")
    keys = [c for c in columns if c not in (observe, sigma)]
    for column in columns:
        for row, cell in enumerate(frame[column]):
            if pd.isna(cell) or str(cell).strip().lower() in ("nan", "-nan", "+nan"):
                raise ConfigError(f"{path}: row {row + 1}, column {column}: empty or NaN; every target cell "
                                  "needs a value")

    def numbers(column: str) -> np.ndarray:
        try:
            values = np.array([_cell_number(v) for v in frame[column]], dtype=float)
        except ValueError:
            bad = next(v for v in frame[column] if not _is_number(v))
            raise ConfigError(f"{path}: column {column}: {bad!r} is not a number") from None
        if not np.all(np.isfinite(values)):
            row = int(np.flatnonzero(~np.isfinite(values))[0])
            raise ConfigError(f"{path}: row {row + 1}, column {column}: not a finite number")
        return values

    observed = numbers(observe)
    if sigma is None:
        weights, absolute = np.ones_like(observed), False
    elif sigma == "weight":
        weights, absolute = numbers(sigma), False
        if np.any(weights < 0) or not np.any(weights > 0):
            raise ConfigError(f"{path}: column weight: weights must be >= 0 and not all 0")
    else:
        spread = numbers(sigma)
        if np.any(spread <= 0):
            raise ConfigError(f"{path}: column {sigma}: every uncertainty (sigma) must be > 0")
        weights, absolute = 1.0 / spread**2, True

    scene = config.scene
    if kind == "grid":
        sweep_keys = []
        for key in keys:
            if key in OUTCOME_COLUMNS or key in CRITICAL_OBSERVABLES:
                raise ConfigError(f"{path}: column {key} is an outcome, not a scene key; only calibrate.observe "
                                  f"({observe}) is fitted, remove the column or observe it instead")
            if dotted_get(scene, key, _ABSENT) is _ABSENT or isinstance(dotted_get(scene, key), BaseModel):
                raise ConfigError(f"{path}: column {key} is neither a scene key (scene.{key}) nor "
                                  f"calibrate.observe / calibrate.uncertainty")
            sweep_keys.append(key)
        if not keys:
            kind = "scene"
    else:
        aliases = CRITICAL_KEYS[kind]
        sweep_keys = []
        for key in keys:
            if key not in aliases:
                raise ConfigError(f"{path}: column {key}: a {kind} target has the columns "
                                  f"{' and '.join(sorted(set(aliases.values())))}, {observe} and optionally the "
                                  "uncertainty column")
            sweep_keys.append(aliases[key])
        if len(set(sweep_keys)) != len(sweep_keys):
            raise ConfigError(f"{path}: columns {', '.join(keys)} name the same quantity twice")
        if "wall_friction" not in sweep_keys:
            raise ConfigError(f"{path}: a {kind} target needs a wall_friction column (one row per mu_w)")
        if kind == "critical_n" and "friction" not in sweep_keys and len(value_list(config.sweep.friction)) != 1:
            raise ConfigError(f"{path}: the sweep has several friction values; give a friction column, or one "
                              "value in sweep.friction")

    points: list[tuple] = []
    for row in range(len(frame)):
        point = []
        for key, sweep_key in zip(keys, sweep_keys, strict=True):
            cell = frame[key].iloc[row]
            value: Any = float(cell) if _is_number(cell) else str(cell).strip()
            if kind == "grid":
                try:
                    changed = scene_with(scene, {sweep_key: value})
                except ValueError as err:
                    raise ConfigError(f"{path}: row {row + 1}, column {key}: {err}") from None
                value = dotted_get(changed, sweep_key)  # the validated value (3.0 -> 3 for an integer key)
            elif not isinstance(value, float):
                raise ConfigError(f"{path}: row {row + 1}, column {key}: {value!r} is not a number")
            point.append(value)
        points.append(tuple(point))

    _check_parameters(config, kind, sweep_keys, path)
    return Target(path=path, frame=frame, observe=observe, keys=tuple(keys), sweep_keys=tuple(sweep_keys),
                  points=points, observed=observed, weights=weights, absolute_weights=absolute, kind=kind,
                  sha256=hashlib.sha256(raw).hexdigest())


_ABSENT = object()


def _is_number(value: Any) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _check_parameters(config: Config, kind: str, sweep_keys: Sequence[str], path: Path) -> None:
    """Every fitted key is a scene key that takes the bounds or choices, and is not swept."""
    from .scene import resolve

    scene = config.scene
    fixed = set(CRITICAL_FIXED.get(kind, ())) | set(sweep_keys)
    for key, spec in config.calibrate.parameters.items():
        where = f"calibrate.parameters.{key}"
        if key in fixed:
            what = "a column of the target" if key in sweep_keys else f"set by the {kind} sweep itself"
            raise ConfigError(f"{where}: is {what}; a key is either swept or fitted, not both")
        current = dotted_get(scene, key, _ABSENT)
        if current is _ABSENT or isinstance(current, BaseModel):
            raise ConfigError(f"{where}: no such scene key (scene.{key}); fit a dotted key such as "
                              "contact.wall_friction")
        values = spec.choices if isinstance(spec, ParameterChoices) else [spec.min, spec.max]
        for value in values:
            try:
                changed = scene_with(scene, {key: value})
                resolve(changed)
            except ValueError as err:  # SceneError too: a bound the scene cannot run
                raise ConfigError(f"{where}: {value!r} cannot be run: {err}") from None
            if isinstance(spec, ParameterRange) and not isinstance(dotted_get(changed, key), float):
                raise ConfigError(f"{where}: scene.{key} is not a real number; fit it with {{choices: [...]}}")


# =========================================================================== evaluations
@dataclass
class Evaluation:
    """One candidate and its loss: ``values`` every fitted parameter, ``simulated`` per target
    row (NaN where missing), ``purpose`` search or uncertainty."""

    index: int
    values: dict[str, Any]
    loss: float
    points_missing: int
    purpose: str
    wall_time_s: float
    simulated: np.ndarray | None = None
    note: str = ""


def evaluation_config(config: Config, target: Target, values: dict[str, Any]) -> Config:
    """The config of one evaluation: the scene with ``values`` set and the sweep of the
    target's points (see the module docstring); no calibrate block."""
    data = config.model_dump()
    data.pop("calibrate", None)
    data["scene"] = scene_with(config.scene, values).model_dump()
    axes = target.axes()
    if target.kind == "grid":
        data["sweep"] = {"kind": "grid", **{key: list(v) for key, v in axes.items()}}
    elif target.kind == "scene":
        data["sweep"] = None
    else:
        data["sweep"] = {**data["sweep"], **{key: list(v) for key, v in axes.items()}}
    return parse_config(data, source="calibration evaluation")


def _matches(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float, np.number)) and isinstance(b, (int, float, np.number)):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    return str(a).strip().lower() == str(b).strip().lower()


def simulated_values(target: Target, folder: Path) -> np.ndarray:
    """The observed quantity per target row as the evaluation folder holds it; NaN where the
    run failed, ended undecided or has no value, or the point is not in the folder."""
    out = store.OutputFolder(folder)
    values = np.full(target.size, np.nan)
    if target.kind in ("grid", "scene"):
        frame = store.load_results(out)
    else:
        frame = store.load_summary(out)
    for i, point in enumerate(target.points):
        rows = frame
        for key, value in zip(target.sweep_keys, point, strict=True):
            if key not in rows:
                return values
            rows = rows[[_matches(cell, value) for cell in rows[key]]]
        if rows.empty:
            continue
        row = rows.iloc[0]
        if target.kind in ("grid", "scene"):
            if row.get("status") != "ok" or row.get("state") == "undecided":
                continue
        elif not _truthy(row.get("complete", True)):
            continue
        cell = row.get(target.observe)
        try:
            number = _cell_number(cell)
        except (TypeError, ValueError):
            continue
        if math.isfinite(number):
            values[i] = number
    return values


def _truthy(value: Any) -> bool:
    return str(value).strip().lower() in ("true", "1", "1.0")


def missing_residual(calibrate: Calibrate, target: Target) -> float:
    """The residual of a missing point: ``missing_residual``, else 10 x the standard deviation
    of the observed values (1 where they are all equal)."""
    if calibrate.missing_residual is not None:
        return calibrate.missing_residual
    spread = float(np.std(target.observed))
    return 10.0 * spread if spread > 0 else 1.0


def loss_of(simulated: np.ndarray, target: Target, penalty: float) -> tuple[float, int]:
    """The weighted sum of squared residuals and the number of missing points."""
    residual = simulated - target.observed
    missing = ~np.isfinite(residual)
    residual = np.where(missing, penalty, residual)
    return float(np.sum(target.weights * residual**2)), int(missing.sum())


# =========================================================================== the search
class _BudgetSpent(Exception):
    """The search has used its ``max_evaluations``."""


@dataclass
class Bounds:
    """The continuous parameters: names, lower and upper bounds; maps [0, 1]^d to values."""

    names: list[str]
    low: np.ndarray
    high: np.ndarray

    def values(self, unit: Sequence[float]) -> list[float]:
        u = np.clip(np.asarray(unit, dtype=float), 0.0, 1.0)
        return [_round(v) for v in self.low + u * (self.high - self.low)]

    def unit(self, values: Sequence[float]) -> np.ndarray:
        return (np.asarray(values, dtype=float) - self.low) / (self.high - self.low)


def _round(value: float) -> float:
    return float(f"{float(value):.{CANDIDATE_DIGITS}g}")


class _PhaseDone(Exception):
    """The global phase of the hybrid search has used its share of the budget."""


#: Share of the budget the global phase (differential evolution) of the default search of
#: several parameters gets; the Nelder-Mead polish from its best point gets the rest.
GLOBAL_SHARE = 0.5
#: Initial simplex of a Nelder-Mead search, in units of each range: from the start point (a
#: quarter range) and from the global phase's best point (a twentieth).
SIMPLEX_START, SIMPLEX_POLISH = 0.25, 0.05
#: Differential evolution: population = this x number of parameters (scipy's popsize).
POPULATION_PER_PARAMETER = 5


def search(objective: Callable[[list[float]], float], bounds: Bounds, start: Sequence[float], method: str,
           budget: int, tolerance: float, seed: int) -> None:
    """Minimise ``objective`` (parameter values -> loss) within ``bounds`` with ``method``,
    starting at ``start`` (values); returns when converged or when the objective raises
    ``_BudgetSpent``.  Works in unit coordinates; the caller keeps the evaluations.

    ``auto``: ``bounded`` for one parameter; for several ``differential_evolution+nelder-mead``:
    differential evolution (seeded, population 5 per parameter, ``GLOBAL_SHARE`` of the budget)
    finds the basin, then Nelder-Mead polishes from its best point.
    """
    from scipy import optimize

    d = len(bounds.names)
    x0 = np.clip(bounds.unit(start), 0.0, 1.0)
    best: list[Any] = [math.inf, x0]

    def f(u) -> float:
        u = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), 0.0, 1.0)
        loss = objective(bounds.values(u))
        if loss < best[0]:
            best[0], best[1] = loss, u.copy()
        return loss

    def nelder_mead(x_start: np.ndarray, size: float) -> None:
        simplex = [x_start]
        for j in range(d):  # one step along each axis, turned inwards at an upper bound
            vertex = x_start.copy()
            vertex[j] += size if x_start[j] + size <= 1.0 else -size
            simplex.append(vertex)
        optimize.minimize(f, x_start, method="Nelder-Mead", bounds=[(0.0, 1.0)] * d,
                          options={"xatol": tolerance, "fatol": math.inf, "maxfev": budget,
                                   "initial_simplex": np.array(simplex)})

    def evolve(share: int) -> None:
        calls = [0]

        def limited(u) -> float:
            if calls[0] >= share:
                raise _PhaseDone
            calls[0] += 1
            return f(u)

        with contextlib.suppress(_PhaseDone):
            optimize.differential_evolution(limited, [(0.0, 1.0)] * d, seed=seed, popsize=POPULATION_PER_PARAMETER,
                                            maxiter=share, tol=tolerance, atol=0.0, polish=False, x0=x0,
                                            updating="immediate")

    if method == "auto":
        method = "bounded" if d == 1 else "differential_evolution+nelder-mead"
    with contextlib.suppress(_BudgetSpent):
        if method == "bounded":
            if d != 1:
                raise ConfigError(f"calibrate.method: bounded fits one continuous parameter, not {d}; use "
                                  "nelder-mead, powell or differential_evolution")
            optimize.minimize_scalar(lambda u: f([u]), bounds=(0.0, 1.0), method="bounded",
                                     options={"xatol": tolerance, "maxiter": budget})
        elif method == "nelder-mead":
            nelder_mead(x0, SIMPLEX_START)
        elif method == "powell":
            optimize.minimize(f, x0, method="Powell", bounds=[(0.0, 1.0)] * d,
                              options={"xtol": tolerance, "ftol": 1e-12, "maxfev": budget})
        elif method == "differential_evolution":
            evolve(budget)
        elif method == "differential_evolution+nelder-mead":
            evolve(max(1, int(GLOBAL_SHARE * budget)))
            nelder_mead(best[1], SIMPLEX_POLISH)
        else:  # pragma: no cover - the schema has no other methods
            raise ConfigError(f"calibrate.method: unknown method {method!r}")


def gauss_newton(target: Target, penalty: float, best: Evaluation, bounds: Bounds, step: float,
                 evaluate: Callable[[list[float]], Evaluation]) -> dict[str, Any]:
    """Standard errors and correlations of the continuous parameters at ``best`` from the
    curvature of the weighted least-squares loss: C = (J^T W J)^-1, times L / (n - p) when the
    weights are relative.  J by central differences of ``step`` x range (one-sided at a bound).
    """
    names = bounds.names
    p, n = len(names), target.size
    centre = [float(best.values[name]) for name in names]
    jacobian = np.full((n, p), np.nan)
    notes = []
    for j in range(p):
        h = step * (bounds.high[j] - bounds.low[j])
        lo, hi = max(centre[j] - h, bounds.low[j]), min(centre[j] + h, bounds.high[j])
        ends = []
        for value in (lo, hi):
            if value == centre[j]:
                ends.append((centre[j], best.simulated))
                continue
            probe = list(centre)
            probe[j] = _round(value)
            ends.append((probe[j], evaluate(probe).simulated))
        (x_lo, s_lo), (x_hi, s_hi) = ends
        jacobian[:, j] = (s_hi - s_lo) / (x_hi - x_lo)
    result: dict[str, Any] = {"method": "gauss-newton", "step_fraction": step,
                              "scale": "absolute (sigma given)" if target.absolute_weights else "L / (n - p)"}
    finite = np.all(np.isfinite(jacobian), axis=1) & np.isfinite(best.simulated)
    if not finite.all():
        notes.append(f"{int((~finite).sum())} points missing at the optimum or a probe are left out")
    J, w = jacobian[finite], target.weights[finite]
    residual = best.simulated[finite] - target.observed[finite]
    errors = {name: math.nan for name in names}
    correlation = [[math.nan] * p for _ in range(p)]
    curvature = J.T @ (w[:, None] * J)
    dof = len(w) - p
    if len(w) == 0 or not np.all(np.isfinite(curvature)) or np.linalg.matrix_rank(curvature) < p:
        notes.append("the residuals do not change with every parameter near the optimum: not identifiable")
    elif not target.absolute_weights and dof <= 0:
        notes.append(f"{len(w)} points for {p} parameters: no scatter left to scale the covariance")
    else:
        cov = np.linalg.inv(curvature)
        if not target.absolute_weights:
            cov = cov * float(np.sum(w * residual**2)) / dof
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        errors = {name: float(s) for name, s in zip(names, sd, strict=True)}
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(sd, sd)
        correlation = [[float(c) for c in row] for row in corr]
    result.update({"standard_error": errors, "correlation": correlation, "jacobian_points": int(len(w)),
                   "notes": "; ".join(notes)})
    return result


# =========================================================================== running
@dataclass
class CalibrationResult:
    """What one :func:`calibrate` did."""

    outdir: Path
    best: dict[str, Any]
    loss: float
    standard_error: dict[str, float]
    evaluations: int
    computed: int
    reused: int
    wall_time_s: float
    notes: list[str] = field(default_factory=list)


class _Progress:
    """A tqdm bar with the best loss on a TTY; otherwise a stderr line at most every few seconds."""

    def __init__(self, total: int, enabled: bool | None):
        tty = sys.stderr.isatty()
        self.mode = "off" if enabled is False else ("bar" if enabled or tty else "plain")
        self.total, self.done, self.last = total, 0, -math.inf
        self.bar = None
        if self.mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="eval", desc="calibrate", file=sys.stderr, dynamic_ncols=True)

    def update(self, evaluation: Evaluation, best: float) -> None:
        self.done += 1
        text = f"best loss {best:.6g}"
        if self.bar is not None:
            self.bar.total = max(self.bar.total, self.done)
            self.bar.set_postfix_str(text, refresh=False)
            self.bar.update(1)
        elif self.mode == "plain" and time.monotonic() - self.last >= PLAIN_PROGRESS_S:
            values = ", ".join(f"{k} = {format_number(v, 6)}" for k, v in evaluation.values.items())
            print(f"calibrate: evaluation {evaluation.index} ({evaluation.purpose}): {values}: loss "
                  f"{evaluation.loss:.6g}; {text}", file=sys.stderr, flush=True)
            self.last = time.monotonic()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def fingerprint(config: Config, target: Target) -> str:
    """What a resumed calibration must share with the first one: the config (the search
    budget aside) and the target's bytes."""
    data = config.model_dump()
    data["calibrate"].pop("max_evaluations", None)
    text = yaml.safe_dump(plain(data), sort_keys=True) + target.sha256
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_table(path: Path, names: Sequence[str]) -> list[dict[str, Any]]:
    """calibration.csv as rows (numbers exactly as written); [] if there is none."""
    if not path.is_file():
        return []
    rows = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            out: dict[str, Any] = dict(row)
            for key in ("loss", "wall_time_s", *names):
                if key in out and _is_number(out[key]):
                    out[key] = float(out[key])
            out["evaluation"] = int(out["evaluation"])
            out["points_missing"] = int(out["points_missing"])
            rows.append(out)
    return rows


def _write_table(path: Path, evaluations: Sequence[Evaluation], names: Sequence[str]) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["evaluation", "purpose", *names, "loss", "points_missing", "wall_time_s", "note"])
    for e in evaluations:
        writer.writerow([e.index, e.purpose, *[_text(e.values[n]) for n in names], repr(float(e.loss)),
                         e.points_missing, f"{e.wall_time_s:.3f}", e.note])
    store.atomic_write_text(path, buffer.getvalue())


def _text(value: Any) -> str:
    return repr(float(value)) if isinstance(value, float) else str(value)


def _key(values: dict[str, Any], names: Sequence[str]) -> tuple:
    return tuple(_text(values[n]) for n in names)


def calibrate(config: Config, config_dir: str | Path, outdir: str | Path, jobs: int = 2,
              scheduler: str | SchedulerFile | None = None, progress: bool | None = None,
              pool: str = "auto") -> CalibrationResult:
    """Run the calibration of ``config`` (its ``calibrate:`` block) into ``outdir``.

    Raises ``ConfigError`` for a bad target or parameter (before anything is written, or
    when ``outdir`` holds a calibration of another config or target), ``store.FolderLocked``
    if another process holds the folder; a KeyboardInterrupt leaves calibration.csv with
    every finished evaluation (a rerun continues).
    """
    from .executor import open_executor
    from .sweep import execute

    began = time.perf_counter()
    outdir = Path(outdir)
    target = load_target(config, config_dir)
    calibrate_block = config.calibrate
    penalty = missing_residual(calibrate_block, target)
    parameters = calibrate_block.parameters
    names = list(parameters)
    continuous = [n for n in names if isinstance(parameters[n], ParameterRange)]
    categorical = [n for n in names if isinstance(parameters[n], ParameterChoices)]
    bounds = Bounds(continuous, np.array([parameters[n].min for n in continuous], dtype=float),
                    np.array([parameters[n].max for n in continuous], dtype=float))
    if calibrate_block.method == "bounded" and len(continuous) != 1:
        raise ConfigError(f"calibrate.method: bounded fits one continuous parameter, not {len(continuous)}; use "
                          "nelder-mead, powell or differential_evolution")
    print_ = fingerprint(config, target)
    folder = store.OutputFolder(outdir)
    with contextlib.ExitStack() as stack:
        record_path = outdir / RECORD
        if record_path.is_file():
            try:
                previous = yaml.safe_load(record_path.read_text()) or {}
            except (OSError, yaml.YAMLError):
                previous = {}
            if previous.get("fingerprint") != print_:
                raise ConfigError(f"{outdir}: holds a calibration of another config or target; choose another -o "
                                  "or remove the folder")
        stack.enter_context(folder.lock())
        evaluation_folder(outdir, 0).parent.mkdir(parents=True, exist_ok=True)
        store.atomic_write_bytes(outdir / TARGET_COPY, target.path.read_bytes())
        record = _record(config, target, print_, penalty, status="running")
        store.write_yaml(record_path, record)
        stored = {(row["purpose"], _key(row, names)): row for row in read_table(outdir / TABLE, names)}
        evaluations: list[Evaluation] = []
        seen: dict[tuple, Evaluation] = {}
        counts = {"computed": 0, "reused": 0}
        combos = list(itertools.product(*[parameters[n].choices for n in categorical])) or [()]
        # one pool for every evaluation: an evaluation is a small sweep, and starting workers
        # for each cost more than its runs
        executor = open_executor(jobs, scheduler, pool)
        stack.callback(executor.close)
        bar = _Progress(calibrate_block.max_evaluations * len(combos) + 2 * len(continuous), progress)
        stack.callback(bar.close)

        def run(values: dict[str, Any], purpose: str) -> Evaluation:
            key = _key(values, names)
            if key in seen:
                return seen[key]
            index = len(evaluations)
            sub = evaluation_folder(outdir, index)
            row = stored.get((purpose, key))
            if row is not None and int(row["evaluation"]) == index:
                evaluation = Evaluation(index, values, float(row["loss"]), int(row["points_missing"]), purpose,
                                        float(row["wall_time_s"]), note=row.get("note", ""))
                evaluation.simulated = _stored_simulated(target, sub)
                counts["reused"] += 1
            else:
                t0 = time.perf_counter()
                note = ""
                try:
                    sweep_config = evaluation_config(config, target, values)
                    execute(sweep_config, sub, progress=False, resume=True, executor=executor)
                    simulated = simulated_values(target, sub)
                except (ConfigError, ValueError) as err:  # SceneError: a candidate the scene cannot run
                    simulated = np.full(target.size, np.nan)
                    note = str(err).splitlines()[0]
                loss, missing = loss_of(simulated, target, penalty)
                evaluation = Evaluation(index, values, loss, missing, purpose, time.perf_counter() - t0,
                                        simulated, note)
                counts["computed"] += 1
            evaluations.append(evaluation)
            seen[key] = evaluation
            _write_table(outdir / TABLE, evaluations, names)
            bar.update(evaluation, min(e.loss for e in evaluations))
            return evaluation

        start = [_start_value(config, n, parameters[n]) for n in continuous]
        for combo in combos:
            fixed = dict(zip(categorical, combo, strict=True))
            used = [0]

            def objective(values: list[float], fixed=fixed, used=used) -> float:
                candidate = {**fixed, **dict(zip(continuous, values, strict=True))}
                candidate = {n: candidate[n] for n in names}
                if _key(candidate, names) not in seen:
                    if used[0] >= calibrate_block.max_evaluations:
                        raise _BudgetSpent
                    used[0] += 1
                return run(candidate, "search").loss

            if continuous:
                search(objective, bounds, start, calibrate_block.method, calibrate_block.max_evaluations,
                       calibrate_block.tolerance, calibrate_block.seed)
            else:
                objective([])
        searched = [e for e in evaluations if e.purpose == "search"]
        best = min(searched, key=lambda e: (e.loss, e.index))
        uncertainty: dict[str, Any] = {"standard_error": {}, "correlation": [], "notes": ""}
        notes = []
        if continuous and best.simulated is not None:
            uncertainty = gauss_newton(target, penalty, best, bounds, calibrate_block.step,
                                       lambda vals: run({**best.values, **dict(zip(continuous, vals, strict=True))},
                                                        "uncertainty"))
        lower = [e for e in evaluations if e.purpose == "uncertainty" and e.loss < best.loss]
        if lower:
            notes.append(f"an uncertainty probe (evaluation {lower[0].index}) has a lower loss than the best "
                         "search point: the search stopped before the optimum")
        if best.points_missing:
            notes.append(f"{best.points_missing} target points missing at the best fit (counted with residual "
                         f"{penalty:g})")
        for name in continuous:
            i = continuous.index(name)
            if math.isclose(best.values[name], bounds.low[i]) or math.isclose(best.values[name], bounds.high[i]):
                notes.append(f"{name} is at a bound of its range: widen it")
        searched_combos = len(combos)
        if sum(1 for e in searched) >= calibrate_block.max_evaluations * searched_combos:
            notes.append(f"the search used all max_evaluations ({calibrate_block.max_evaluations}"
                         + (" per choice" if categorical else "") + ")")
        _finish(outdir, config, target, print_, penalty, best, evaluations, uncertainty, notes, names,
                time.perf_counter() - began)
    return CalibrationResult(outdir=outdir, best=dict(best.values), loss=best.loss,
                             standard_error=dict(uncertainty.get("standard_error", {})),
                             evaluations=len(evaluations), computed=counts["computed"], reused=counts["reused"],
                             wall_time_s=time.perf_counter() - began, notes=notes)


def _stored_simulated(target: Target, folder: Path) -> np.ndarray | None:
    try:
        return simulated_values(target, folder)
    except store.StoreError:
        return None


def _start_value(config: Config, name: str, spec: ParameterRange) -> float:
    """The config's own value if it lies within the bounds, else the middle of the range."""
    value = dotted_get(config.scene, name)
    if isinstance(value, (int, float)) and not isinstance(value, bool) and spec.min <= value <= spec.max:
        return float(value)
    return 0.5 * (spec.min + spec.max)


def _record(config: Config, target: Target, print_: str, penalty: float, status: str) -> dict[str, Any]:
    return {
        "drumsweep_version": store.package_version(),
        "kind": "calibration",
        "status": status,
        "fingerprint": print_,
        "config": config.model_dump(),
        "target": {"file": str(target.path), "copy": TARGET_COPY, "sha256": target.sha256, "rows": target.size,
                   "keys": list(target.keys), "observe": target.observe, "evaluation_sweep": target.kind},
        "loss": "sum_i w_i (simulated_i - observed_i)^2; w_i = 1/sigma_i^2, the weight column, or 1",
        "missing_residual": penalty,
    }


def _finish(outdir: Path, config: Config, target: Target, print_: str, penalty: float, best: Evaluation,
            evaluations: Sequence[Evaluation], uncertainty: dict[str, Any], notes: list[str], names: list[str],
            wall_time_s: float) -> None:
    simulated = best.simulated if best.simulated is not None else np.full(target.size, np.nan)
    residual = simulated - target.observed
    points = []
    for i, point in enumerate(target.points):
        row = dict(zip(target.keys, point, strict=True))
        contribution = target.weights[i] * (residual[i] if np.isfinite(residual[i]) else penalty) ** 2
        row.update({"observed": float(target.observed[i]), "weight": float(target.weights[i]),
                    "simulated": float(simulated[i]), "residual": float(residual[i]),
                    "loss_contribution": float(contribution)})
        points.append(row)
    store.write_csv(outdir / FIT, points)
    record = _record(config, target, print_, penalty, status="done")
    record.update({
        "method": _method_name(config.calibrate.method, sum(isinstance(config.calibrate.parameters[n], ParameterRange)
                                                            for n in names)),
        "evaluations": len(evaluations),
        "search_evaluations": sum(e.purpose == "search" for e in evaluations),
        "best_evaluation": best.index,
        "best": {n: best.values[n] for n in names},
        "best_loss": best.loss,
        "points_missing": best.points_missing,
        "uncertainty": uncertainty,
        "notes": notes,
        "wall_time_s": round(wall_time_s, 3),
    })
    store.write_yaml(outdir / RECORD, record)
    store.write_yaml(outdir / BEST, best_config(config, target, best.values))


def _method_name(method: str, continuous: int) -> str:
    if method != "auto":
        return method
    return "bounded" if continuous == 1 else ("differential_evolution+nelder-mead" if continuous else "enumeration")


def best_config(config: Config, target: Target, values: dict[str, Any]) -> dict[str, Any]:
    """The config with ``values`` filled in and the sweep of the target's points, as a plain
    mapping that ``drumsweep run`` loads."""
    evaluated = evaluation_config(config, target, values).model_dump()
    evaluated.pop("calibrate", None)
    evaluated["name"] = f"{config.name}-best"
    return copy.deepcopy(plain(evaluated))


def evaluation_folder(outdir: str | Path, index: int) -> Path:
    """The sweep folder of evaluation ``index`` of the calibration in ``outdir``."""
    return Path(outdir) / "evaluations" / f"{index:04d}"


# =========================================================================== reading back
@dataclass
class CalibrationData:
    """A calibration folder read back: ``record`` (calibration.yaml), ``table`` (calibration.csv),
    ``fit`` (fit.csv, None while running)."""

    root: Path
    record: dict[str, Any]
    table: pd.DataFrame
    fit: pd.DataFrame | None

    @property
    def parameters(self) -> list[str]:
        return list(((self.record.get("config") or {}).get("calibrate") or {}).get("parameters") or {})

    @property
    def keys(self) -> list[str]:
        return list((self.record.get("target") or {}).get("keys") or [])

    @property
    def observe(self) -> str:
        return str((self.record.get("target") or {}).get("observe"))


def load_calibration(outdir: str | Path) -> CalibrationData:
    """Read a calibration folder; ``StoreError`` naming the file if something is missing."""
    root = Path(outdir)
    path = root / RECORD
    if not path.is_file():
        raise store.StoreError(f"{path}: not found; is {root} made by `drumsweep calibrate CONFIG -o OUTDIR`?")
    try:
        record = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
        raise store.StoreError(f"{path}: unreadable ({err})") from None
    if not isinstance(record, dict):
        raise store.StoreError(f"{path}: not a mapping")
    table_path = root / TABLE
    if not table_path.is_file():
        raise store.StoreError(f"{table_path}: not found; the calibration has not finished an evaluation yet")
    table = pd.DataFrame(read_table(table_path, list(((record.get("config") or {}).get("calibrate") or {})
                                                     .get("parameters") or {})))
    fit = pd.read_csv(root / FIT) if (root / FIT).is_file() else None
    return CalibrationData(root=root, record=record, table=table, fit=fit)


def summary_text(data: CalibrationData, fmt: str = "table", digits: int | None = None) -> str:
    """What ``drumsweep summary`` prints for a calibration: the best parameters with their
    standard errors, the loss, and the residual per target point (fit.csv).  ``csv`` prints
    fit.csv alone; ``markdown`` the same lines with the table in Markdown."""
    from .analysis import format_summary

    if fmt == "csv":
        if data.fit is None:
            raise store.StoreError(f"{data.root / FIT}: not written yet; the calibration has not finished")
        return format_summary(data.fit, "csv", digits)
    record = data.record
    lines = [f"{(record.get('config') or {}).get('name', data.root.name)}: calibration of {data.observe} "
             f"({record.get('status')}, {len(data.table)} evaluations, {record.get('method', 'running')}) "
             f"({data.root})"]
    if record.get("status") != "done":
        searched = data.table[data.table["purpose"] == "search"] if len(data.table) else data.table
        if len(searched):
            best = searched.loc[searched["loss"].idxmin()]
            values = ", ".join(f"{n} = {format_number(best[n], digits)}" for n in data.parameters)
            lines.append(f"best so far: {values}, loss {format_number(best['loss'], digits)} (not finished: rerun "
                         "`drumsweep calibrate` to continue)")
        return "\n".join(lines) + "\n"
    errors = (record.get("uncertainty") or {}).get("standard_error") or {}
    width = max(len(n) for n in data.parameters)
    for name in data.parameters:
        value = record["best"][name]
        error = errors.get(name)
        tail = ""
        if isinstance(error, (int, float)):
            tail = f" +- {format_number(error, digits or 3)}" if math.isfinite(error) else " +- nan"
        lines.append(f"  {name:<{width}}  {format_number(value, digits)}{tail}")
    lines.append(f"  loss (weighted sum of squared residuals): {format_number(record['best_loss'], digits)} over "
                 f"{record['target']['rows']} points ({record.get('points_missing', 0)} missing)")
    uncertainty_notes = (record.get("uncertainty") or {}).get("notes")
    for note in [*(record.get("notes") or []), *([uncertainty_notes] if uncertainty_notes else [])]:
        lines.append(f"  note: {note}")
    if data.fit is not None:
        lines.append("")
        lines.append(format_summary(data.fit, "markdown" if fmt == "markdown" else "table", digits).rstrip("\n"))
    return "\n".join(lines) + "\n"
