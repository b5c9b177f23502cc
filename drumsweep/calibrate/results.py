"""A calibration folder read back: its record, the table of evaluations, the fit, and their summary text."""
from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from .. import store
from ..result import format_number
from .target import is_number

#: Files of a calibration folder.
RECORD, TABLE, FIT, TARGET_COPY, BEST = "calibration.yaml", "calibration.csv", "fit.csv", "target.csv", "best.yaml"


def is_calibration_folder(path: str | Path) -> bool:
    """Whether ``path`` is the output folder of ``drumsweep calibrate`` (it holds calibration.yaml)."""
    return (Path(path) / RECORD).is_file()


def evaluation_folder(outdir: str | Path, index: int) -> Path:
    """The sweep folder of evaluation ``index`` of the calibration in ``outdir``."""
    return Path(outdir) / "evaluations" / f"{index:04d}"


def read_table(path: Path, names: Sequence[str]) -> list[dict[str, Any]]:
    """calibration.csv as rows (numbers exactly as written); [] if there is none."""
    if not path.is_file():
        return []
    rows = []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            out: dict[str, Any] = dict(row)
            for key in ("loss", "wall_time_s", *names):
                if key in out and is_number(out[key]):
                    out[key] = float(out[key])
            out["evaluation"] = int(out["evaluation"])
            out["points_missing"] = int(out["points_missing"])
            rows.append(out)
    return rows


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


def calibration_summary_text(data: CalibrationData, fmt: str = "table", digits: int | None = None) -> str:
    """What ``drumsweep summary`` prints for a calibration: the best parameters with their
    standard errors, the loss, and the residual per target point (fit.csv).  ``csv`` prints
    fit.csv alone; ``markdown`` the same lines with the table in Markdown."""
    from ..analysis import format_summary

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
