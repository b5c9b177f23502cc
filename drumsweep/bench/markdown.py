"""Report helpers of the benchmarks: number formatting, Markdown tables, figures without
pyplot, and the small statistics the generated sentences test before they state a finding."""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..result import format_number

#: A quantity "does not depend" on a knob when its values over that knob spread by at most
#: this fraction of their largest magnitude (relative spread, :func:`relative_spread`).
FLAT = 0.1


def fmt(value: Any, spec: str = ".3g") -> str:
    """A benchmark table's cell: ``result.format_number`` with the format spec ``spec``; yes / no for booleans."""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return format_number(value, spec=spec)


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """A Markdown table (and a blank line) as lines."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines + [""]


def met(ok: bool) -> str:
    return "met" if ok else "**NOT met**"


def error_text(value: float) -> str:
    """An error cell; ``inf`` marks a known answer that is not there at all."""
    return "none found" if value == math.inf else fmt(value, ".3g")


def relative_spread(values: Iterable[float]) -> float:
    """(max - min) / max |value| of the finite values; nan without two of them."""
    finite = [float(v) for v in values if math.isfinite(v)]
    if len(finite) < 2:
        return math.nan
    scale = max(abs(v) for v in finite)
    return (max(finite) - min(finite)) / scale if scale > 0 else 0.0


def spread(values: Iterable[float]) -> float:
    """max - min of the finite values; nan without two of them."""
    finite = [float(v) for v in values if math.isfinite(v)]
    return max(finite) - min(finite) if len(finite) >= 2 else math.nan


def percent(fraction: float, spec: str = ".0f") -> str:
    return f"{100 * fraction:{spec}} %"


def new_figure(figsize: tuple[float, float], nrows: int = 1, ncols: int = 1, layout: str = "constrained", **kw):
    """A pyplot-free Figure (Agg canvas) with a grid of Axes: (fig, axes)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    axes = fig.subplots(nrows, ncols, **kw)
    return fig, axes


def save_figure(fig, path: Path, dpi: int) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)


def write_atomically(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def jsonable(value: Any) -> Any:
    """Results as plain JSON types (arrays dropped, non-finite floats as strings)."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return None
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else str(float(value))
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    return value
