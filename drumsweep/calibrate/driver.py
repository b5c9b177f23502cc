"""The calibration driver: each candidate an evaluation, a sweep of the target's points; the folder written.

Each evaluation runs the target's points through ``sweep.execute`` (the same workers, pools
and Dask as ``drumsweep run``, one executor for all of them) into ``OUTDIR/evaluations/<NNNN>/``
and reads the simulated values back; ``run_calibration`` drives the search (``optimiser``)
over them, resumes from calibration.csv and writes the folder (``results`` reads it back).
"""
from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import io
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from .. import store
from ..config import (
    Calibrate,
    Config,
    ConfigError,
    ParameterChoices,
    ParameterRange,
    dotted_get,
    parse_config,
    scene_with,
)
from ..progress import Progress
from ..result import format_number, plain
from .optimiser import Bounds, BudgetSpent, gauss_newton, minimise
from .results import BEST, FIT, RECORD, TABLE, TARGET_COPY, evaluation_folder, read_table
from .target import Target, cell_number, load_target

if TYPE_CHECKING:  # executor imports numba: only when calibrating
    from ..executor import SchedulerFile

#: Without a TTY, a progress line per evaluation goes to stderr at most this often [s].
PLAIN_PROGRESS_S = 5.0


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
            number = cell_number(cell)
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


def fingerprint(config: Config, target: Target) -> str:
    """What a resumed calibration must share with the first one: the config (the search
    budget aside) and the target's bytes."""
    data = config.model_dump()
    data["calibrate"].pop("max_evaluations", None)
    text = yaml.safe_dump(plain(data), sort_keys=True) + target.sha256
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _write_table(path: Path, evaluations: Sequence[Evaluation], names: Sequence[str]) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["evaluation", "purpose", *names, "loss", "points_missing", "wall_time_s", "note"])
    for e in evaluations:
        writer.writerow([e.index, e.purpose, *[format_number(e.values[n]) for n in names], repr(float(e.loss)),
                         e.points_missing, f"{e.wall_time_s:.3f}", e.note])
    store.atomic_write_text(path, buffer.getvalue())


def _key(values: dict[str, Any], names: Sequence[str]) -> tuple:
    return tuple(format_number(values[n]) for n in names)


def run_calibration(config: Config, config_dir: str | Path, outdir: str | Path, jobs: int = 2,
                    scheduler: str | SchedulerFile | None = None, progress: bool | None = None,
                    pool: str = "auto") -> CalibrationResult:
    """Run the calibration of ``config`` (its ``calibrate:`` block) into ``outdir``.

    Raises ``ConfigError`` for a bad target or parameter (before anything is written, or
    when ``outdir`` holds a calibration of another config or target), ``store.FolderLocked``
    if another process holds the folder; a KeyboardInterrupt leaves calibration.csv with
    every finished evaluation (a rerun continues).
    """
    from ..executor import open_executor

    began = time.perf_counter()
    outdir = Path(outdir)
    target = load_target(config, config_dir)
    plan = _Plan(config, target)
    print_ = fingerprint(config, target)
    _check_folder(outdir, print_)
    folder = store.OutputFolder(outdir)
    with contextlib.ExitStack() as stack:
        stack.enter_context(folder.lock())
        evaluation_folder(outdir, 0).parent.mkdir(parents=True, exist_ok=True)
        store.atomic_write_bytes(outdir / TARGET_COPY, target.path.read_bytes())
        store.write_yaml(outdir / RECORD, _record(config, target, print_, plan.penalty, status="running"))
        # one pool for every evaluation: an evaluation is a small sweep, and starting workers
        # for each cost more than its runs
        executor = open_executor(jobs, scheduler, pool)
        stack.callback(executor.close)
        bar = Progress(plan.block.max_evaluations * len(plan.combos) + 2 * len(plan.continuous), progress, "eval",
                       "calibrate", PLAIN_PROGRESS_S)
        stack.callback(bar.close)
        run = _Evaluations(plan, outdir, executor, bar)
        for combo in plan.combos:
            run.search(dict(zip(plan.categorical, combo, strict=True)))
        best = min((e for e in run.evaluations if e.purpose == "search"), key=lambda e: (e.loss, e.index))
        uncertainty: dict[str, Any] = {"standard_error": {}, "correlation": [], "notes": ""}
        if plan.continuous and best.simulated is not None:
            def probe(values: list[float]) -> Evaluation:
                return run({**best.values, **dict(zip(plan.continuous, values, strict=True))}, "uncertainty")

            uncertainty = gauss_newton(target, plan.penalty, best, plan.bounds, plan.block.step, probe)
        notes = _notes(plan, best, run.evaluations)
        _finish(outdir, config, target, print_, plan.penalty, best, run.evaluations, uncertainty, notes, plan.names,
                time.perf_counter() - began)
    return CalibrationResult(outdir=outdir, best=dict(best.values), loss=best.loss,
                             standard_error=dict(uncertainty.get("standard_error", {})),
                             evaluations=len(run.evaluations), computed=run.computed, reused=run.reused,
                             wall_time_s=time.perf_counter() - began, notes=notes)


class _Plan:
    """What a calibration fits: its parameters (continuous and categorical), their bounds and
    start, the combinations of choices, the missing-point residual."""

    def __init__(self, config: Config, target: Target):
        self.config, self.target = config, target
        self.block = config.calibrate
        self.penalty = missing_residual(self.block, target)
        parameters = self.block.parameters
        self.names = list(parameters)
        self.continuous = [n for n in self.names if isinstance(parameters[n], ParameterRange)]
        self.categorical = [n for n in self.names if isinstance(parameters[n], ParameterChoices)]
        self.bounds = Bounds(self.continuous, np.array([parameters[n].min for n in self.continuous], dtype=float),
                             np.array([parameters[n].max for n in self.continuous], dtype=float))
        if self.block.method == "bounded" and len(self.continuous) != 1:
            raise ConfigError(f"calibrate.method: bounded fits one continuous parameter, not {len(self.continuous)}; "
                              "use nelder-mead, powell or differential_evolution")
        self.start = [_start_value(config, n, parameters[n]) for n in self.continuous]
        self.combos = list(itertools.product(*[parameters[n].choices for n in self.categorical])) or [()]


def _check_folder(outdir: Path, print_: str) -> None:
    """Refuse a folder that holds a calibration of another config or target."""
    record_path = outdir / RECORD
    if not record_path.is_file():
        return
    try:
        previous = yaml.safe_load(record_path.read_text()) or {}
    except (OSError, yaml.YAMLError):
        previous = {}
    if previous.get("fingerprint") != print_:
        raise ConfigError(f"{outdir}: holds a calibration of another config or target; choose another -o "
                          "or remove the folder")


class _Evaluations:
    """The evaluations of one calibration, in order: each candidate once, reused from
    calibration.csv where a resumed search meets it again at the same index."""

    def __init__(self, plan: _Plan, outdir: Path, executor, bar: Progress):
        self.plan, self.outdir, self.executor, self.bar = plan, outdir, executor, bar
        self.stored = {(row["purpose"], _key(row, plan.names)): row
                       for row in read_table(outdir / TABLE, plan.names)}
        self.evaluations: list[Evaluation] = []
        self.seen: dict[tuple, Evaluation] = {}
        self.computed = self.reused = 0

    def __call__(self, values: dict[str, Any], purpose: str) -> Evaluation:
        names = self.plan.names
        key = _key(values, names)
        if key in self.seen:
            return self.seen[key]
        index = len(self.evaluations)
        row = self.stored.get((purpose, key))
        if row is not None and int(row["evaluation"]) == index:
            evaluation = Evaluation(index, values, float(row["loss"]), int(row["points_missing"]), purpose,
                                    float(row["wall_time_s"]), note=row.get("note", ""))
            evaluation.simulated = _stored_simulated(self.plan.target, evaluation_folder(self.outdir, index))
            self.reused += 1
        else:
            evaluation = self._compute(index, values, purpose)
            self.computed += 1
        self.evaluations.append(evaluation)
        self.seen[key] = evaluation
        _write_table(self.outdir / TABLE, self.evaluations, names)
        best = min(e.loss for e in self.evaluations)
        shown = ", ".join(f"{k} = {format_number(v, 6)}" for k, v in evaluation.values.items())
        self.bar.update(status=f"best loss {best:.6g}",
                        line=f"evaluation {evaluation.index} ({evaluation.purpose}): {shown}: loss "
                             f"{evaluation.loss:.6g}; best loss {best:.6g}")
        return evaluation

    def _compute(self, index: int, values: dict[str, Any], purpose: str) -> Evaluation:
        from ..sweep import execute

        plan, sub = self.plan, evaluation_folder(self.outdir, index)
        began = time.perf_counter()
        note = ""
        try:
            execute(evaluation_config(plan.config, plan.target, values), sub, progress=False, resume=True,
                    executor=self.executor)
            simulated = simulated_values(plan.target, sub)
        except (ConfigError, ValueError) as err:  # SceneError: a candidate the scene cannot run
            simulated = np.full(plan.target.size, np.nan)
            note = str(err).splitlines()[0]
        loss, missing = loss_of(simulated, plan.target, plan.penalty)
        return Evaluation(index, values, loss, missing, purpose, time.perf_counter() - began, simulated, note)

    def search(self, fixed: dict[str, Any]) -> None:
        """Search the continuous parameters with the categorical ones at ``fixed`` (all of them
        at once when there are no continuous ones), within ``max_evaluations`` new candidates."""
        plan = self.plan
        used = 0

        def objective(values: list[float]) -> float:
            nonlocal used
            candidate = {**fixed, **dict(zip(plan.continuous, values, strict=True))}
            candidate = {n: candidate[n] for n in plan.names}
            if _key(candidate, plan.names) not in self.seen:
                if used >= plan.block.max_evaluations:
                    raise BudgetSpent
                used += 1
            return self(candidate, "search").loss

        if plan.continuous:
            minimise(objective, plan.bounds, plan.start, plan.block.method, plan.block.max_evaluations,
                     plan.block.tolerance, plan.block.seed)
        else:
            objective([])


def _notes(plan: _Plan, best: Evaluation, evaluations: Sequence[Evaluation]) -> list[str]:
    """What the record should say about the fit: a lower uncertainty probe, missing points, a
    parameter at a bound, a spent budget."""
    notes = []
    lower = [e for e in evaluations if e.purpose == "uncertainty" and e.loss < best.loss]
    if lower:
        notes.append(f"an uncertainty probe (evaluation {lower[0].index}) has a lower loss than the best "
                     "search point: the search stopped before the optimum")
    if best.points_missing:
        notes.append(f"{best.points_missing} target points missing at the best fit (counted with residual "
                     f"{plan.penalty:g})")
    for i, name in enumerate(plan.continuous):
        if math.isclose(best.values[name], plan.bounds.low[i]) or math.isclose(best.values[name], plan.bounds.high[i]):
            notes.append(f"{name} is at a bound of its range: widen it")
    searched = sum(e.purpose == "search" for e in evaluations)
    if searched >= plan.block.max_evaluations * len(plan.combos):
        notes.append(f"the search used all max_evaluations ({plan.block.max_evaluations}"
                     + (" per choice" if plan.categorical else "") + ")")
    return notes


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
