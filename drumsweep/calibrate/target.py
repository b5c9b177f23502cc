"""The target of a calibration: the table of observed values, validated against the config.

``load_target(config, config_dir)`` reads the CSV that ``calibrate.target`` names and returns a
``Target``: its key columns (as the target and as the evaluation's sweep name them), one point
per row, the observed values and their weights (1 / sigma^2 from an ``uncertainty`` column, or a
``weight`` column itself, or 1).  Bad input ends with a ``ConfigError`` naming the file, the
row, the column or the key.
"""
from __future__ import annotations

import hashlib
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from pydantic import BaseModel

from ..config import (
    Config,
    ConfigError,
    CriticalNSweep,
    CriticalOmegaSweep,
    ParameterChoices,
    ParameterRange,
    dotted_get,
    scene_with,
    value_list,
)
from ..result import OUTCOME_COLUMNS, TEXT_OUTCOMES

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
_ABSENT = object()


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
        if len(config.sweep.protocols) != 1:
            raise ConfigError(f"sweep.protocols: a calibration fits one threshold per point; give one protocol "
                              f"(the target was measured with one drive), not {', '.join(config.sweep.protocols)}")
        return needed
    if observe not in OUTCOME_COLUMNS or observe in TEXT_OUTCOMES:
        numeric = [c for c in OUTCOME_COLUMNS if c not in TEXT_OUTCOMES]
        raise ConfigError(f"calibrate.observe: {observe!r} is not a numeric outcome; use a results.csv column "
                          f"({', '.join(numeric[:6])}, ...) or omega_c / n_c with a critical sweep block")
    if config.sweep is not None:
        raise ConfigError(f"sweep: calibrating {observe} runs the target's points as a grid of their key "
                          "columns; remove the sweep block (it is only used with omega_c / n_c)")
    return "grid"


def cell_number(value: Any) -> float:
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
    raw, frame = _read_target(path)
    columns = list(frame.columns)
    observe, sigma = calibrate.observe, calibrate.uncertainty
    for name, key in ((observe, "calibrate.observe"), (sigma, "calibrate.uncertainty")):
        if name is not None and name not in columns:
            raise ConfigError(f"{path}: no column {name!r} ({key}); the columns are {', '.join(columns)}")
    keys = [c for c in columns if c not in (observe, sigma)]
    observed = _numbers(frame, observe, path)
    weights, absolute = _weights(frame, sigma, observed, path)
    if kind == "grid":
        sweep_keys = _grid_keys(config, keys, path)
        kind = "grid" if keys else "scene"
    else:
        sweep_keys = _critical_keys(config, kind, keys, path)
    points = _points(config, frame, kind, keys, sweep_keys, path)
    _check_parameters(config, kind, sweep_keys, path)
    return Target(path=path, frame=frame, observe=observe, keys=tuple(keys), sweep_keys=tuple(sweep_keys),
                  points=points, observed=observed, weights=weights, absolute_weights=absolute, kind=kind,
                  sha256=hashlib.sha256(raw).hexdigest())


def _read_target(path: Path) -> tuple[bytes, pd.DataFrame]:
    """The target file's bytes and its table of text cells; refused if missing, unreadable,
    empty, with a repeated column or an empty / NaN cell."""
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
    for column in columns:
        for row, cell in enumerate(frame[column]):
            if pd.isna(cell) or str(cell).strip().lower() in ("nan", "-nan", "+nan"):
                raise ConfigError(f"{path}: row {row + 1}, column {column}: empty or NaN; every target cell "
                                  "needs a value")
    return raw, frame


def _numbers(frame: pd.DataFrame, column: str, path: Path) -> np.ndarray:
    """A column as finite numbers (true / false as 1 / 0), or a ``ConfigError`` naming the cell."""
    try:
        values = np.array([cell_number(v) for v in frame[column]], dtype=float)
    except ValueError:
        bad = next(v for v in frame[column] if not is_number(v))
        raise ConfigError(f"{path}: column {column}: {bad!r} is not a number") from None
    if not np.all(np.isfinite(values)):
        row = int(np.flatnonzero(~np.isfinite(values))[0])
        raise ConfigError(f"{path}: row {row + 1}, column {column}: not a finite number")
    return values


def _weights(frame: pd.DataFrame, sigma: str | None, observed: np.ndarray, path: Path) -> tuple[np.ndarray, bool]:
    """The weight per row and whether it is absolute (1 / sigma^2 of a given sigma)."""
    if sigma is None:
        return np.ones_like(observed), False
    if sigma == "weight":
        weights = _numbers(frame, sigma, path)
        if np.any(weights < 0) or not np.any(weights > 0):
            raise ConfigError(f"{path}: column weight: weights must be >= 0 and not all 0")
        return weights, False
    spread = _numbers(frame, sigma, path)
    if np.any(spread <= 0):
        raise ConfigError(f"{path}: column {sigma}: every uncertainty (sigma) must be > 0")
    return 1.0 / spread**2, True


def _grid_keys(config: Config, keys: Sequence[str], path: Path) -> list[str]:
    """The key columns of a grid target: each a scene key, not an outcome."""
    for key in keys:
        if key in OUTCOME_COLUMNS or key in CRITICAL_OBSERVABLES:
            raise ConfigError(f"{path}: column {key} is an outcome, not a scene key; only calibrate.observe "
                              f"({config.calibrate.observe}) is fitted, remove the column or observe it instead")
        if dotted_get(config.scene, key, _ABSENT) is _ABSENT or isinstance(dotted_get(config.scene, key), BaseModel):
            raise ConfigError(f"{path}: column {key} is neither a scene key (scene.{key}) nor "
                              f"calibrate.observe / calibrate.uncertainty")
    return list(keys)


def _critical_keys(config: Config, kind: str, keys: Sequence[str], path: Path) -> list[str]:
    """The key columns of a critical sweep's target, under the summary's names."""
    aliases = CRITICAL_KEYS[kind]
    sweep_keys = []
    for key in keys:
        if key not in aliases:
            raise ConfigError(f"{path}: column {key}: a {kind} target has the columns "
                              f"{' and '.join(sorted(set(aliases.values())))}, {config.calibrate.observe} and "
                              "optionally the uncertainty column")
        sweep_keys.append(aliases[key])
    if len(set(sweep_keys)) != len(sweep_keys):
        raise ConfigError(f"{path}: columns {', '.join(keys)} name the same quantity twice")
    if "wall_friction" not in sweep_keys:
        raise ConfigError(f"{path}: a {kind} target needs a wall_friction column (one row per mu_w)")
    if kind == "critical_n" and "friction" not in sweep_keys and len(value_list(config.sweep.friction)) != 1:
        raise ConfigError(f"{path}: the sweep has several friction values; give a friction column, or one "
                          "value in sweep.friction")
    return sweep_keys


def _points(config: Config, frame: pd.DataFrame, kind: str, keys: Sequence[str], sweep_keys: Sequence[str],
            path: Path) -> list[tuple]:
    """The key values of each row, validated (a grid's as the scene takes them: 3.0 -> 3 for an integer key)."""
    points: list[tuple] = []
    for row in range(len(frame)):
        point = []
        for key, sweep_key in zip(keys, sweep_keys, strict=True):
            cell = frame[key].iloc[row]
            value: Any = float(cell) if is_number(cell) else str(cell).strip()
            if kind == "grid":
                try:
                    changed = scene_with(config.scene, {sweep_key: value})
                except ValueError as err:
                    raise ConfigError(f"{path}: row {row + 1}, column {key}: {err}") from None
                value = dotted_get(changed, sweep_key)
            elif not isinstance(value, float):
                raise ConfigError(f"{path}: row {row + 1}, column {key}: {value!r} is not a number")
            point.append(value)
        points.append(tuple(point))
    return points


def is_number(value: Any) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _check_parameters(config: Config, kind: str, sweep_keys: Sequence[str], path: Path) -> None:
    """Every fitted key is a scene key that takes the bounds or choices, and is not swept."""
    from ..scene import resolve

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
